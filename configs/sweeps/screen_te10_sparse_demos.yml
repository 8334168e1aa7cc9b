# Issue 12 screen: sparse reward + HER, 10 planner episodes in the replay buffer before
# learning, clip + entropy target -10 as the dense screen, seed 1, 15 minutes.
envs: [Arm6RBallGraspViaPoint-v0]
algos: [sac]
seeds: [1]
timesteps: 60000
max_minutes: 15
hp: {target_entropy: -10.0, demos: 10}

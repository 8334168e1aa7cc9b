# Issue 12 screen: clip (now the default) + a lower SAC entropy target (-10 for 5 action
# dimensions, SB3's default is -5), ViaPoint dense, the worst pilot seed, 15 minutes.
envs: [Arm6RBallGraspViaPointDense-v0]
algos: [sac]
seeds: [1]
timesteps: 60000
max_minutes: 15
hp: {target_entropy: -10.0}

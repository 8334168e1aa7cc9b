# Issue 12, reliable baselines with 300 planner episodes in the replay buffer (the ViaPoint
# entries of configs/train/sac.yml; pinned here so the sweep reproduces whatever that file
# says later): ViaPoint with the dense reward and with the sparse reward + HER, seeds 1-5,
# 20 minutes of wall time per run on one core (the issue allows 30). The same runs with 20
# planner episodes are configs/sweeps/viapoint_reliable.yml (results/sweeps/viapoint_reliable).
#   scripts/train_viapoint_reliable.sh      (trains, evaluates, tables, publishes the models)
envs: [Arm6RBallGraspViaPointDense-v0, Arm6RBallGraspViaPoint-v0]
algos: [sac]
seeds: [1, 2, 3, 4, 5]
timesteps: 60000
max_minutes: 20
hp: {demos: 300}

# Issue 12, reliable baselines: the README's SAC configs (configs/train/sac.yml, unchanged by
# this file) for ViaPoint with the dense reward and with the sparse reward + HER, seeds 1-5,
# 20 minutes of wall time per run on one core (the issue allows 30).
envs: [Arm6RBallGraspViaPointDense-v0, Arm6RBallGraspViaPoint-v0]
algos: [sac]
seeds: [1, 2, 3, 4, 5]
timesteps: 60000
max_minutes: 20

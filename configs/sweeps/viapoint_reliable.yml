# Issue 12, reliable baselines, first round: the SAC configs of configs/train/sac.yml for
# ViaPoint with 20 planner episodes in the replay buffer (pinned below: that file now says
# 300, configs/sweeps/viapoint_demos300.yml), the dense reward and the sparse reward + HER,
# seeds 1-5, 20 minutes of wall time per run on one core (the issue allows 30). These runs
# are also the ViaPoint runs of the action-space study (configs/sweeps/study.yml).
envs: [Arm6RBallGraspViaPointDense-v0, Arm6RBallGraspViaPoint-v0]
algos: [sac]
seeds: [1, 2, 3, 4, 5]
timesteps: 60000
max_minutes: 20
hp: {demos: 20}

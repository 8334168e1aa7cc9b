# Issue 12, step 1: the pilot's command and seeds (1, 5) with one change, unreachable
# via-points clipped to the last reachable pose on the way (ViaPoint unreachable="clip").
envs: [Arm6RBallGraspViaPointDense-v0]
algos: [sac]
seeds: [1, 5]
timesteps: 60000
max_minutes: 20

# Pilot for the action-space study (issue 12): the README baseline's command on the servo-rate
# physics, the seed it was developed on (1) and the one that failed before (5), 25 minutes each.
envs: [Arm6RBallGraspViaPointDense-v0]
algos: [sac]
seeds: [1, 5]
timesteps: 60000
max_minutes: 25

# The new tasks' study (the tasks issue, item 5): SAC with the configs/train/sac.yml entries of
# each id (the grasp's hyperparameters of the same mode and reward), the same rules for every
# mode: 300 planner episodes in the replay buffer, 30 minutes of wall time per run on one core
# (the timestep cap is set so that the time binds), 3 seeds, 100 unseen episodes per final
# model; ViaPoint and EEDelta, the dense reward and the sparse reward + HER, on each new task.
# Its ViaPoint dense runs are those of configs/sweeps/tasks_viapoint_dense.yml (same command,
# same seeds): copy that sweep's run folders into this one's runs/ and --resume skips them.
#   arm6r sweep configs/sweeps/tasks_study.yml --out runs/sweeps/tasks_study [--resume]
# Its seed 3 outside ViaPoint dense ran on a slower machine at a decision budget instead (the
# mean decisions of seeds 1 and 2): scripts/tasks_study_seed3.sh, docs/results.md.
envs: [Arm6RBallInterceptViaPointDense-v0, Arm6RBallOverWallViaPointDense-v0, Arm6RBallPlaceViaPointDense-v0,
       Arm6RBallInterceptViaPoint-v0, Arm6RBallOverWallViaPoint-v0, Arm6RBallPlaceViaPoint-v0,
       Arm6RBallInterceptEEDeltaDense-v0, Arm6RBallOverWallEEDeltaDense-v0, Arm6RBallPlaceEEDeltaDense-v0,
       Arm6RBallInterceptEEDelta-v0, Arm6RBallOverWallEEDelta-v0, Arm6RBallPlaceEEDelta-v0]
algos: [sac]
seeds: [1, 2, 3]
timesteps: 150000
max_minutes: 30
hp: {demos: 300}

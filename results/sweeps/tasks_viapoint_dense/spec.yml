# The new tasks' bar (the tasks issue, item 5): SAC on ViaPoint with the dense reward, the
# configs/train/sac.yml entries (the grasp's hyperparameters of the same mode and reward: 300
# planner episodes in the buffer, entropy target -10), 3 seeds per task, 30 minutes of wall
# time per run on one core (the timestep cap is set so that the time binds), 100 unseen
# episodes per final model. These runs are also the ViaPoint dense rows of the tasks' study
# (configs/sweeps/tasks_study.yml): copy their run folders into its runs/ and --resume
# skips them.
#   arm6r sweep configs/sweeps/tasks_viapoint_dense.yml --out runs/sweeps/tasks_viapoint_dense
envs: [Arm6RBallInterceptViaPointDense-v0, Arm6RBallOverWallViaPointDense-v0,
       Arm6RBallPlaceViaPointDense-v0]
algos: [sac]
seeds: [1, 2, 3]
timesteps: 150000
max_minutes: 30
hp: {demos: 300}

# The action-space study (issue 12, README "Results"): one algorithm (SAC with the
# configs/train/sac.yml entries, entropy target -2 per action dimension, 20 planner
# episodes in the buffer for every mode, pinned below: sac.yml now gives ViaPoint 300),
# every mode with the dense reward and with the sparse reward + HER, the
# same budget per run (20 minutes of wall time on one core, at most 60,000 decisions),
# 5 seeds for ViaPoint, 3 for the others. Its ViaPoint runs are those of
# configs/sweeps/viapoint_reliable.yml (same command, same seeds): copy that sweep's run
# folders into this one's runs/ and --resume skips them.
#   arm6r sweep configs/sweeps/study.yml --out runs/sweeps/study [--resume]
envs: [Arm6RBallGraspViaPointDense-v0, Arm6RBallGraspViaPoint-v0,
       Arm6RBallGraspViaSequenceDense-v0, Arm6RBallGraspViaSequence-v0,
       Arm6RBallGraspEEDeltaDense-v0, Arm6RBallGraspEEDelta-v0,
       Arm6RBallGraspJointDeltaDense-v0, Arm6RBallGraspJointDelta-v0]
algos: [sac]
seeds: [1, 2, 3]
seeds_per_env:
  Arm6RBallGraspViaPointDense-v0: [1, 2, 3, 4, 5]
  Arm6RBallGraspViaPoint-v0: [1, 2, 3, 4, 5]
timesteps: 60000
max_minutes: 20
hp: {demos: 20}

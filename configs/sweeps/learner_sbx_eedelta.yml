# The learner's speed: SBX's SAC (JAX) with 128x128 networks, everything else configs/train/
# sac.yml's (SBX's SAC takes SAC's entries), on EEDelta dense, seeds 1-3, 8 minutes per run on one core.
# Beside results/sweeps/study's EEDelta dense runs (SB3's SAC, 256x256, the same entry):
# docs/results.md#the-learners-speed.   scripts/learner_study.sh
envs: [Arm6RBallGraspEEDeltaDense-v0]
algos: [sbx_sac]
seeds: [1, 2, 3]
timesteps: 100000
max_minutes: 8
hp: {policy_kwargs: {net_arch: [128, 128]}}

env: Arm6RBallGraspViaPointDense-v0
algo: sbx_sac
out: /work/main/runs/sweeps/learner_sbx_viapoint/runs/sbx_sac_Arm6RBallGraspViaPointDense-v0_s1
timesteps: 100000
seed: 1
n_envs: null
hp:
- 'policy_kwargs={"net_arch": [128, 128]}'
interpolation: quintic
max_minutes: 6
force: false
resume: false
allow_empty_buffer: false
progress: false
checkpoint_freq: 10000
log_every: 0
config: null
device: cpu
threads: 1
resume_or_start: false

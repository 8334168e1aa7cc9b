env: Arm6RBallGraspEEDeltaDense-v0
algo: sbx_sac
out: /work/lev/q_sbx128_eed_s1
timesteps: 100000
seed: 1
n_envs: null
hp:
- 'policy_kwargs={net_arch: [128, 128]}'
interpolation: quintic
max_minutes: 8.0
force: false
resume: false
allow_empty_buffer: false
progress: false
checkpoint_freq: 10000
log_every: 5000
config: null
device: cpu
threads: 1
resume_or_start: false

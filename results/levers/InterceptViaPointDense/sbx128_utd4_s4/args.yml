env: Arm6RBallInterceptViaPointDense-v0
algo: sbx_sac
out: runs/levers/InterceptViaPointDense/sbx128_utd4_s4
timesteps: 40000
seed: 4
n_envs: null
hp:
- eval_freq=1000
- eval_episodes=30
- 'policy_kwargs={"net_arch": [128, 128]}'
- gradient_steps=4
interpolation: quintic
max_minutes: null
force: false
resume: false
allow_empty_buffer: false
progress: false
checkpoint_freq: 1000
log_every: 0
config: null
device: cpu
threads: 1
resume_or_start: true
robot: null

- env: Arm6RBallGraspViaPoint-v0
  algo: sac
  out: runs/extend30/sac_Arm6RBallGraspViaPoint-v0_s3
  timesteps: 60000
  seed: 3
  n_envs: null
  hp: []
  interpolation: quintic
  max_minutes: 30.0
  force: false
  resume: true
  allow_empty_buffer: false
  progress: false
  checkpoint_freq: 10000
  log_every: 5000
  config: null
  device: cpu
  threads: 1

# PPO hyperparameters keyed by env id (rl-baselines3-zoo style).
defaults: &defaults
  policy: MultiInputPolicy
  n_timesteps: 200000
  n_envs: 2
  vec_env: subproc
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.95
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 5000
  eval_episodes: 30

Arm6RBallGraspViaPoint-v0: *defaults
Arm6RBallGraspViaPointDense-v0: *defaults
Arm6RBallGraspViaSequence-v0:
  <<: *defaults
  gamma: 0.0
Arm6RBallGraspViaSequenceDense-v0:
  <<: *defaults
  gamma: 0.0
Arm6RBallGraspEEDelta-v0: *defaults
Arm6RBallGraspEEDeltaDense-v0: *defaults
Arm6RBallGraspJointDelta-v0: *defaults
Arm6RBallGraspJointDeltaDense-v0: *defaults

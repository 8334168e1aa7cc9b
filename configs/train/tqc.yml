# TQC (needs the optional extra: pip install "arm6r-gym[contrib]"), keyed by env id.
defaults: &defaults
  policy: MultiInputPolicy
  n_timesteps: 50000
  n_envs: 1
  vec_env: dummy
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.9
  tau: 0.02
  learning_starts: 500
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: {net_arch: [256, 256], n_critics: 2}
  eval_freq: 2000
  eval_episodes: 30

her: &her
  her: {n_sampled_goal: 4, goal_selection_strategy: future}

Arm6RBallGraspViaPoint-v0:
  <<: [*defaults, *her]
Arm6RBallGraspViaPointDense-v0: *defaults
Arm6RBallGraspViaSequence-v0:
  <<: *defaults
  gamma: 0.0
Arm6RBallGraspViaSequenceDense-v0:
  <<: *defaults
  gamma: 0.0
Arm6RBallGraspEEDelta-v0:
  <<: [*defaults, *her]
  gamma: 0.95
  n_timesteps: 300000
Arm6RBallGraspEEDeltaDense-v0:
  <<: *defaults
  gamma: 0.95
  n_timesteps: 300000
Arm6RBallGraspJointDelta-v0:
  <<: [*defaults, *her]
  gamma: 0.95
  n_timesteps: 300000
Arm6RBallGraspJointDeltaDense-v0:
  <<: *defaults
  gamma: 0.95
  n_timesteps: 300000

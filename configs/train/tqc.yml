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

Arm6RBallGraspViaPoint-v0: &grasp_viapoint
  <<: [*defaults, *her]
Arm6RBallGraspViaPointDense-v0: &grasp_viapointdense
  <<: *defaults
Arm6RBallGraspViaSequence-v0: &grasp_viasequence
  <<: *defaults
  gamma: 0.0
Arm6RBallGraspViaSequenceDense-v0: &grasp_viasequencedense
  <<: *defaults
  gamma: 0.0
Arm6RBallGraspEEDelta-v0: &grasp_eedelta
  <<: [*defaults, *her]
  gamma: 0.95
  n_timesteps: 300000
Arm6RBallGraspEEDeltaDense-v0: &grasp_eedeltadense
  <<: *defaults
  gamma: 0.95
  n_timesteps: 300000
Arm6RBallGraspJointDelta-v0: &grasp_jointdelta
  <<: [*defaults, *her]
  gamma: 0.95
  n_timesteps: 300000
Arm6RBallGraspJointDeltaDense-v0: &grasp_jointdeltadense
  <<: *defaults
  gamma: 0.95
  n_timesteps: 300000

# The other tasks start from the grasp's hyperparameters of the same mode and reward.
Arm6RBallPlaceViaPoint-v0: *grasp_viapoint
Arm6RBallPlaceViaPointDense-v0: *grasp_viapointdense
Arm6RBallPlaceViaSequence-v0: *grasp_viasequence
Arm6RBallPlaceViaSequenceDense-v0: *grasp_viasequencedense
Arm6RBallPlaceEEDelta-v0: *grasp_eedelta
Arm6RBallPlaceEEDeltaDense-v0: *grasp_eedeltadense
Arm6RBallPlaceJointDelta-v0: *grasp_jointdelta
Arm6RBallPlaceJointDeltaDense-v0: *grasp_jointdeltadense
Arm6RBallOverWallViaPoint-v0: *grasp_viapoint
Arm6RBallOverWallViaPointDense-v0: *grasp_viapointdense
Arm6RBallOverWallViaSequence-v0: *grasp_viasequence
Arm6RBallOverWallViaSequenceDense-v0: *grasp_viasequencedense
Arm6RBallOverWallEEDelta-v0: *grasp_eedelta
Arm6RBallOverWallEEDeltaDense-v0: *grasp_eedeltadense
Arm6RBallOverWallJointDelta-v0: *grasp_jointdelta
Arm6RBallOverWallJointDeltaDense-v0: *grasp_jointdeltadense
Arm6RBallInterceptViaPoint-v0: *grasp_viapoint
Arm6RBallInterceptViaPointDense-v0: *grasp_viapointdense
Arm6RBallInterceptViaSequence-v0: *grasp_viasequence
Arm6RBallInterceptViaSequenceDense-v0: *grasp_viasequencedense
Arm6RBallInterceptEEDelta-v0: *grasp_eedelta
Arm6RBallInterceptEEDeltaDense-v0: *grasp_eedeltadense
Arm6RBallInterceptJointDelta-v0: *grasp_jointdelta
Arm6RBallInterceptJointDeltaDense-v0: *grasp_jointdeltadense

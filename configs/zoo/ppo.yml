# RL Baselines3 Zoo hyperparameters for ppo, one entry per env id. GENERATED from
# configs/train/ppo.yml by `python -m arm6r_gym.agents.zoo`: edit that file, not this one.
#   python -m rl_zoo3.train --algo ppo --env ENV_ID --gym-packages arm6r_gym \
#       -conf configs/zoo/ppo.yml
Arm6RBallGraspViaPoint-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspViaPointDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspViaSequence-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspViaSequenceDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspEEDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspEEDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspJointDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallGraspJointDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallViaPoint-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallViaPointDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallViaSequence-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallViaSequenceDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallEEDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallEEDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallJointDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallOverWallJointDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceViaPoint-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceViaPointDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceViaSequence-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceViaSequenceDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceEEDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceEEDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceJointDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallPlaceJointDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptViaPoint-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptViaPointDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptViaSequence-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptViaSequenceDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.0
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptEEDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptEEDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptJointDelta-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]
Arm6RBallInterceptJointDeltaDense-v0:
  batch_size: 128
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.95
  learning_rate: 0.0003
  n_envs: 2
  n_epochs: 10
  n_steps: 512
  n_timesteps: 200000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [128, 128]

# RL Baselines3 Zoo hyperparameters for sac, one entry per env id. GENERATED from
# configs/train/sac.yml by `python -m arm6r_gym.agents.zoo`: edit that file, not this one.
#   python -m rl_zoo3.train --algo sac --env ENV_ID --gym-packages arm6r_gym \
#       -conf configs/zoo/sac.yml
Arm6RBallGraspViaPoint-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspViaPointDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspViaSequence-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspViaSequenceDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspEEDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspEEDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspJointDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallGraspJointDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallViaPoint-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallViaPointDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallViaSequence-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallViaSequenceDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallEEDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallEEDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallJointDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallOverWallJointDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceViaPoint-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceViaPointDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceViaSequence-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceViaSequenceDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceEEDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceEEDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceJointDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallPlaceJointDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptViaPoint-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptViaPointDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.9
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptViaSequence-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptViaSequenceDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.0
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 50000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -30.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptEEDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptEEDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptJointDelta-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1
Arm6RBallInterceptJointDeltaDense-v0:
  batch_size: 256
  buffer_size: 200000
  ent_coef: auto
  gamma: 0.95
  gradient_steps: 1
  learning_rate: 0.001
  learning_starts: 500
  n_envs: 1
  n_timesteps: 300000
  policy: MultiInputPolicy
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -14.0
  tau: 0.02
  train_freq: 1

# RL Baselines3 Zoo hyperparameters for sac, one entry per env id. GENERATED from
# configs/train/sac.yml by `python -m arm6r_gym.agents.zoo`: edit that file, not this one.
#   python -m rl_zoo3.train --algo sac --env ENV_ID --gym-packages arm6r_gym \
#       -conf configs/zoo/sac.yml
Arm6RBallGraspViaPoint-v0:
  policy: MultiInputPolicy
  n_timesteps: 50000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.9
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
Arm6RBallGraspViaPointDense-v0:
  policy: MultiInputPolicy
  n_timesteps: 50000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.9
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
Arm6RBallGraspViaSequence-v0:
  policy: MultiInputPolicy
  n_timesteps: 50000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.0
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -30.0
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
Arm6RBallGraspViaSequenceDense-v0:
  policy: MultiInputPolicy
  n_timesteps: 50000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.0
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -30.0
Arm6RBallGraspEEDelta-v0:
  policy: MultiInputPolicy
  n_timesteps: 300000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.95
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
Arm6RBallGraspEEDeltaDense-v0:
  policy: MultiInputPolicy
  n_timesteps: 300000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.95
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -10.0
Arm6RBallGraspJointDelta-v0:
  policy: MultiInputPolicy
  n_timesteps: 300000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.95
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -14.0
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
Arm6RBallGraspJointDeltaDense-v0:
  policy: MultiInputPolicy
  n_timesteps: 300000
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.95
  tau: 0.02
  learning_starts: 500
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
  target_entropy: -14.0

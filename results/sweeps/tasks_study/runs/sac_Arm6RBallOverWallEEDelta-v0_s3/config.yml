env_id: Arm6RBallOverWallEEDelta-v0
algo: sac
demos: 300
target_entropy: -10.0
her:
  n_sampled_goal: 4
  goal_selection_strategy: future
policy: MultiInputPolicy
n_timesteps: 94628
n_envs: 1
vec_env: dummy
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
  net_arch:
  - 256
  - 256
eval_freq: 10000
eval_episodes: 30
max_minutes: 600.0

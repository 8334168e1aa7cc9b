env_id: Arm6RBallInterceptViaPointDense-v0
algo: sbx_sac
demos: 300
target_entropy: -10.0
policy: MultiInputPolicy
n_timesteps: 40000
n_envs: 1
vec_env: dummy
learning_rate: 0.001
buffer_size: 200000
batch_size: 256
gamma: 0.9
tau: 0.02
learning_starts: 500
train_freq: 1
gradient_steps: 4
ent_coef: auto
policy_kwargs:
  net_arch:
  - 128
  - 128
eval_freq: 1000
eval_episodes: 30

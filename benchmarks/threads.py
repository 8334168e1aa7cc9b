"""Training speed of SAC + HER on EEDelta by thread setting (the table of
docs/results.md#training-speed-and-threads).

    python benchmarks/threads.py                                   # PyTorch's default threads
    OMP_NUM_THREADS=1 python benchmarks/threads.py                 # one thread
    OMP_NUM_THREADS=1 python benchmarks/threads.py & OMP_NUM_THREADS=1 python benchmarks/threads.py; wait
"""

import os
import time

import gymnasium as gym
import torch
from stable_baselines3 import SAC, HerReplayBuffer

import arm6r_gym  # noqa: F401

env = gym.make("Arm6RBallGraspEEDelta-v0")
model = SAC("MultiInputPolicy", env, learning_starts=200, replay_buffer_class=HerReplayBuffer, seed=0)
model.learn(300)                                        # warm-up: past learning_starts
t0 = time.perf_counter()
model.learn(1500, reset_num_timesteps=False)
fps = 1500 / (time.perf_counter() - t0)
print(f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}, torch threads {torch.get_num_threads()}: "
      f"{fps:.0f} fps")

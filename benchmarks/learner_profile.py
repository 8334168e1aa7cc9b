"""Where a training's time goes (docs/results.md#the-learners-speed): SB3's SAC with
configs/train/sac.yml's settings on EEDelta dense, one torch thread, 1,000 decisions after
600 of warm-up under Python's profiler (the share inside ``train()``, inside the env, and
the costliest functions); then the published ViaPoint dense model's decisions: simulated
seconds and wall milliseconds inside stepSimulation per decision.

    python benchmarks/learner_profile.py
"""

import cProfile
import io
import pstats
import time

import gymnasium as gym
import torch

import arm6r_gym  # noqa: F401
from arm6r_gym.agents.evaluate import load_policy
from arm6r_gym.agents.hyperparams import algo_class, algo_kwargs, load_hyperparams

torch.set_num_threads(1)
env_id = "Arm6RBallGraspEEDeltaDense-v0"
env = gym.make(env_id)
model = algo_class("sac")(env=env, seed=0, verbose=0, device="cpu",
                          **algo_kwargs(load_hyperparams("sac", env_id), env, "sac"))
model.learn(600)
profile = cProfile.Profile()
t0 = time.perf_counter()
profile.enable()
model.learn(1000, reset_num_timesteps=False)
profile.disable()
wall = time.perf_counter() - t0
stats = pstats.Stats(profile)
inside: dict[str, float] = {}                                      # cumulative s, the largest of a name
for (_, _, name), (_, _, _, cumulative, _) in stats.stats.items():
    inside[name] = max(inside.get(name, 0.0), cumulative)
train, step = inside.get("train", 0.0), inside.get("step", 0.0)
print(f"{env_id}: {1e3 * wall / 1000:.1f} ms per decision under the profiler; train() "
      f"{train / wall:.0%}, env step {step / wall:.0%}")
out = io.StringIO()
pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(8)
print(out.getvalue())
env.close()

env = gym.make("Arm6RBallGraspViaPointDense-v0")
policy = load_policy("models/sac_viapoint_dense.zip", env)
sim = env.unwrapped.sim
obs, _ = env.reset(seed=100_000)
decisions, sim_time, sim.physics_wall = 0, 0.0, 0.0
for _ in range(150):
    obs, _, term, trunc, info = env.step(policy.predict(obs, deterministic=True)[0])
    decisions, sim_time = decisions + 1, sim_time + info["sim_time"]
    if term or trunc:
        obs, _ = env.reset()
print(f"published ViaPoint dense model: {sim_time / decisions:.2f} simulated s and "
      f"{1e3 * sim.physics_wall / decisions:.1f} ms inside stepSimulation per decision")

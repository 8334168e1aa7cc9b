"""Time an env spends outside stepSimulation per step: ``python benchmarks/step_overhead.py
[ENV_ID]`` prints the minimum and median over five runs of 400 random-action steps.

For an A/B of two versions of the code, run it in each checkout alternately (an older one
laid out as it installs, e.g. ``PYTHONPATH=OLD python benchmarks/step_overhead.py``) and
compare the minima; this machine's speed wanders, so alternate several times."""

from __future__ import annotations

import sys
import time

import gymnasium as gym
import numpy as np

import arm6r_gym  # noqa: F401  (registers the ids)


def main(env_id: str = "Arm6RBallGraspEEDelta-v0", steps: int = 400, runs: int = 5) -> None:
    env = gym.make(env_id)
    sim = env.unwrapped.sim
    actions = np.random.default_rng(0).uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
    env.reset(seed=0)
    outside = []
    for _ in range(runs):
        physics0, t0 = sim.physics_wall, time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        outside.append((time.perf_counter() - t0 - (sim.physics_wall - physics0)) / steps * 1e6)
    env.close()
    print(f"{env_id}: outside stepSimulation per step (µs) min {min(outside):.0f} med {sorted(outside)[runs // 2]:.0f}")


if __name__ == "__main__":
    main(*sys.argv[1:2])

"""The soak test: every action mode for many random-action steps, watching memory and the
observations."""

from __future__ import annotations

import sys
import time

import numpy as np

from arm6r_gym.apps.bench.report import machine_description

__all__ = ["soak"]


def soak(steps: dict[str, int] | None = None, seed: int = 0, progress: bool = True) -> str:
    """Run each action mode for a fixed number of random-action steps and report RSS at
    start and end (MB), steps per second and the number of non-finite observations.

    Goals: no non-finite observation; RSS growth under 5 MB over 100,000 EEDelta steps."""
    import gymnasium as gym
    import psutil

    import arm6r_gym  # noqa: F401

    steps = steps or {"EEDelta": 100_000, "JointDelta": 20_000, "ViaPoint": 2_000, "ViaSequence": 300}
    proc = psutil.Process()
    lines = [f"Soak: random actions, one env per mode ({machine_description()})", "",
             "| mode | steps | episodes | RSS start (MB) | RSS end (MB) | growth (MB) | steps/s | non-finite obs |",
             "|---|---|---|---|---|---|---|---|"]
    for mode, n in steps.items():
        env = gym.make(f"Arm6RBallGrasp{mode}-v0")
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        for _ in range(min(n, 200)):                      # warm-up: caches, lazy imports
            obs, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                obs, _ = env.reset()
        rss0 = proc.memory_info().rss / 2**20
        bad = episodes = 0
        t0 = time.perf_counter()
        for i in range(n):
            obs, reward, term, trunc, _ = env.step(env.action_space.sample())
            bad += int(not (np.isfinite(obs["observation"]).all() and np.isfinite(reward)))
            if term or trunc:
                episodes += 1
                obs, _ = env.reset()
            if progress and i % 10_000 == 0:
                print(f"soak {mode}: {i}/{n}", file=sys.stderr, flush=True)
        rate = n / (time.perf_counter() - t0)
        rss1 = proc.memory_info().rss / 2**20
        env.close()
        lines.append(f"| {mode} | {n:,} | {episodes:,} | {rss0:.1f} | {rss1:.1f} | {rss1 - rss0:+.1f} | "
                     f"{rate:,.0f} | {bad} |")
    return "\n".join(lines)

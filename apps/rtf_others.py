"""Real-time factor of other manipulation environments under random actions, as JSON on
stdout: panda-gym's PandaPickAndPlace-v3 (PyBullet) and Gymnasium-Robotics'
FetchPickAndPlace-v4 (MuJoCo). Self-contained (it imports nothing of arm6r_gym), so it runs
in any interpreter that has those packages, e.g. the optional extra ``compare`` or a venv of
its own: ``arm6r bench --only compare --others-python PATH``.
"""

from __future__ import annotations

import json
import sys
import time

import gymnasium as gym
import numpy as np


def rtf(env_id: str, steps: int, module: str) -> dict:
    __import__(module)
    if module == "gymnasium_robotics":
        gym.register_envs(sys.modules[module])
    env = gym.make(env_id)
    base = env.unwrapped
    # simulated seconds per env step: the env's own control period
    dt = getattr(base, "dt", None) or base.sim.timestep * base.sim.n_substeps
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    wall = 0.0
    for a in actions:
        t0 = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        wall += time.perf_counter() - t0
        if term or trunc:
            env.reset(seed=int(rng.integers(1 << 30)))
    env.close()
    return {"env_id": env_id, "steps": steps, "control_period_s": float(dt), "steps_per_s": steps / wall,
            "real_time_factor": steps * float(dt) / wall}


if __name__ == "__main__":
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    out = []
    for env_id, module in (("PandaPickAndPlace-v3", "panda_gym"), ("FetchPickAndPlace-v4", "gymnasium_robotics")):
        try:
            out.append(rtf(env_id, steps, module))
        except Exception as err:  # noqa: BLE001 - report what is missing, measure the rest
            out.append({"env_id": env_id, "error": f"{type(err).__name__}: {err}"})
    print(json.dumps(out))

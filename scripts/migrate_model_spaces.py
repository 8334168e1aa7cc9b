"""Re-save a published SB3 model with the current env's observation and action spaces, so
``ALGO.load(path, env=gym.make(env_id))`` accepts it.

Only Box *bounds* may differ (shapes, dtypes and keys must match): SB3 feeds Box values to
the network as they are, so the policy acts exactly as before; this script checks that on
20 observations before it writes anything.

    python scripts/migrate_model_spaces.py models/sac_viapoint_dense.zip Arm6RBallGraspViaPointDense-v0
"""

import sys

import gymnasium as gym
import numpy as np

import arm6r_gym  # noqa: F401
from arm6r_gym.agents.evaluate import load_policy
from arm6r_gym.files import atomic_path


def main(path: str, env_id: str) -> None:
    env = gym.make(env_id)
    try:
        model = load_policy(path, env)            # refuses spaces that differ beyond Box bounds
    except ValueError as err:
        raise SystemExit(f"{err}; only Box bounds may differ: retrain instead") from None
    observations = [env.reset(seed=s)[0] for s in range(20)]
    before = [model.predict(o, deterministic=True)[0] for o in observations]
    for part in [model, model.policy, *(getattr(model, n) for n in ("actor", "critic", "critic_target")
                                        if getattr(model, n, None) is not None)]:
        part.observation_space = env.observation_space
        part.action_space = env.action_space
    after = [model.predict(o, deterministic=True)[0] for o in observations]
    assert all(np.array_equal(a, b) for a, b in zip(before, after)), "the policy changed"
    with atomic_path(path, suffix=".zip") as tmp:
        model.save(tmp, exclude=["replay_buffer"])
    type(model).load(path, env=env)                   # the standard SB3 way now works
    print(f"{path}: saved with {env_id}'s spaces; actions unchanged on 20 observations")


if __name__ == "__main__":
    main(*sys.argv[1:3])

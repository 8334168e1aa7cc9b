"""Bring a published SB3 model up to date with the env it is published for, so that
``ALGO.load(path, env=gym.make(env_id))`` accepts it and ``arm6r eval``/``arm6r dataset``
refuse it on any other env:

1. where its saved observation or action space differs from the env's, re-save it with the
   env's (only Box *bounds* may differ: shapes, dtypes and keys must match; SB3 feeds Box
   values to the network as they are, so the policy acts exactly as before);
2. record what it was trained on in its ``data`` entry: the env id, the arm and the options
   that change its spaces (:mod:`arm6r_gym.agents.trained_on`), copying every other entry of
   the zip byte for byte.

It checks on 20 observations that the actions are unchanged before it keeps anything, and
that the standard ``ALGO.load(path, env=...)`` works afterwards. ``--env-kwargs`` gives the
``gym.make`` keywords the model was trained with where they are not the id's defaults.

    python scripts/migrate_model_spaces.py models/sac_viapoint_dense.zip Arm6RBallGraspViaPointDense-v0
"""

import argparse
import json
import shutil
import tempfile
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

import arm6r_gym  # noqa: F401
from arm6r_gym.agents.evaluate import load_policy
from arm6r_gym.agents.trained_on import describe, write_record
from arm6r_gym.files import atomic_path


def _entries(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as archive:
        return {info.filename: archive.read(info) for info in archive.infolist()}


def _spaces_differ(path: Path, env) -> bool:
    from stable_baselines3.common.save_util import load_from_zip_file

    data, _, _ = load_from_zip_file(path, device="cpu", load_data=True)
    return data["observation_space"] != env.observation_space or data["action_space"] != env.action_space


def main(path: str, env_id: str, env_kwargs: dict | None = None) -> None:
    path = Path(path)
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        model = load_policy(str(path), env)      # refuses spaces that differ beyond Box bounds
    except ValueError as err:
        raise SystemExit(f"{err}; only Box bounds may differ: retrain instead") from None
    observations = [env.reset(seed=s)[0] for s in range(20)]
    before = [model.predict(o, deterministic=True)[0] for o in observations]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / path.name
        shutil.copyfile(path, work)
        if _spaces_differ(work, env):
            for part in [model, model.policy, *(getattr(model, n) for n in ("actor", "critic", "critic_target")
                                                if getattr(model, n, None) is not None)]:
                part.observation_space = env.observation_space
                part.action_space = env.action_space
            model.save(work, exclude=["replay_buffer"])
            print(f"{path}: re-saved with {env_id}'s spaces")
        weights = {k: v for k, v in _entries(work).items() if k != "data"}
        record = describe(env, env_id)
        write_record(work, record)
        assert {k: v for k, v in _entries(work).items() if k != "data"} == weights, "only the data entry changed"
        loaded = type(model).load(work, env=env)           # the standard SB3 way
        after = [loaded.predict(o, deterministic=True)[0] for o in observations]
        assert all(np.array_equal(a, b) for a, b in zip(before, after)), "the policy changed"
        assert all(getattr(loaded, k) == record[k] for k in record), "the record loads back"
        with atomic_path(path, suffix=".zip") as out:
            shutil.copyfile(work, out)
    env.close()
    print(f"{path}: records {json.dumps(record)}; actions unchanged on 20 observations")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", help="the model zip (rewritten in place)")
    parser.add_argument("env_id", help="the env id it was trained on")
    parser.add_argument("--env-kwargs", default=None, metavar="YAML", help="its gym.make keywords, if not the id's")
    args = parser.parse_args()
    main(args.path, args.env_id, yaml.safe_load(args.env_kwargs) if args.env_kwargs else None)

"""What a model was trained on, in its own zip: the env id, the arm and the options that change
the meaning of its spaces, so that a model run on another env is refused instead of failing
silently (a ViaPoint policy and an EEDelta one both act in ``Box(-1, 1, (5,))``).

Stable-Baselines3 keeps a model's plain attributes in the zip's ``data`` entry (JSON) and sets
them again on ``ALGO.load``; a model :func:`record` was called on carries, there:

* ``env_id``: the registered id (task, action mode, reward);
* ``robot``: the robot preset it was made with (``robot=``, ``--robot``; ``"source"`` for
  the source's arm);
* ``arm``: the arm's name, its link lengths (m) and its joint limits (degrees), which the
  joint readings of the observation and every IK solution depend on;
* ``space_options``: the options that decide what each entry of the observation or the
  action is (:data:`SPACE_OPTIONS`: ``obs_mode`` and, for images, ``image_size``; the action
  mode's ``frame``, ``orientation``, ``variable_duration``, ``n_points``, ``place_points``
  where it has them).

``arm6r train`` records them in every zip it writes (final, best, checkpoints); the published
``models/*.zip`` carry them too (``scripts/migrate_model_spaces.py`` wrote them, changing no
other byte of the zip, :func:`write_record`). :func:`mismatch` is what ``arm6r eval`` and
``arm6r dataset`` check before any episode runs (``--allow-env-mismatch`` overrides it).
"""

from __future__ import annotations

import json
import math
import zipfile
from pathlib import Path

__all__ = ["KEYS", "SPACE_OPTIONS", "describe", "describe_vec", "mismatch", "record", "write_record"]

#: The keys a model's ``data`` gets.
KEYS = ("env_id", "robot", "arm", "space_options")
#: The action mode options that change what an action's entries mean (a mode records those it has).
MODE_OPTIONS = ("frame", "orientation", "variable_duration", "n_points", "place_points")
#: Every option recorded under ``space_options``.
SPACE_OPTIONS = ("obs_mode", "image_size", *MODE_OPTIONS)


def describe(env, env_id: str | None = None) -> dict:
    """``{"env_id", "robot", "arm", "space_options"}`` of an arm6r-gym env (any wrapper of one);
    ``env_id`` defaults to the env's spec id."""
    base = env.unwrapped
    if env_id is None:
        env_id = getattr(getattr(env, "spec", None), "id", None) or getattr(getattr(base, "spec", None), "id", None)
    arm = base.arm
    options: dict = {"obs_mode": base.obs_mode}
    if base.obs_mode != "state":
        options["image_size"] = [int(v) for v in base.image_size]
    for name in MODE_OPTIONS:
        if hasattr(base.action_mode, name):
            value = getattr(base.action_mode, name)
            options[name] = value.item() if hasattr(value, "item") else value
    return {"env_id": env_id, "robot": getattr(base, "robot_name", "source"),
            "arm": {"name": arm.name, "lengths_m": [round(float(v), 9) for v in arm.lengths],
                    "joint_limits_deg": [[round(math.degrees(float(v)), 6) for v in row] for row in arm.limits]},
            "space_options": options}


def describe_vec(venv, env_id: str, env_kwargs: dict | None = None) -> dict:
    """:func:`describe` of a VecEnv's envs: its first env where it runs in this process, else
    a fresh one made with ``env_kwargs`` (what the workers made theirs with)."""
    envs = getattr(venv, "envs", None)
    if envs:
        return describe(envs[0], env_id)
    from arm6r_gym.envs.make import make_env

    env = make_env(env_id, **dict(env_kwargs or {}))
    try:
        return describe(env, env_id)
    finally:
        env.close()


def record(model, description: dict) -> None:
    """Set the description's keys on ``model``: every zip it is saved to carries them."""
    for key in KEYS:
        setattr(model, key, description[key])


def mismatch(data: dict, env, env_id: str) -> str | None:
    """Where a model's ``data`` (its zip's) records being trained on something else than
    ``env`` (of id ``env_id``): a phrase after the model's name ("was trained on X, not Y:
    run it with --env X"), else None. A model that records nothing is not refused here (its
    spaces are still checked)."""
    trained_on = data.get("env_id")
    if isinstance(trained_on, str) and trained_on != env_id:
        return f"was trained on {trained_on}, not {env_id}: run it with --env {trained_on}"
    arm, options = data.get("arm"), data.get("space_options")
    if (not isinstance(arm, dict) and not isinstance(options, dict)) or not hasattr(env.unwrapped, "arm"):
        return None
    here = describe(env, env_id)
    if isinstance(arm, dict) and arm != here["arm"]:
        from arm6r_gym.robot import PRESETS

        robot = data.get("robot")
        hint = f"--robot {robot}" if robot in PRESETS else "the robot config it was trained with"
        return f"was trained on the arm {_arm(arm)}, not this env's {_arm(here['arm'])}: run it with {hint}"
    for key in SPACE_OPTIONS:
        if isinstance(options, dict) and options.get(key) != here["space_options"].get(key):
            was, now = options.get(key), here["space_options"].get(key)
            return (f"was trained with {key} {was!r}, not {now!r}: run it on an env made with {key} {was!r}"
                    if was is not None else f"was trained without {key}, which this env has ({now!r})")
    return None


def _arm(arm: dict) -> str:
    lengths = ", ".join(f"{v:g}" for v in arm.get("lengths_m", []))
    return f"{arm.get('name')!r} (links {lengths} m)"


def write_record(path: str | Path, description: dict) -> None:
    """Add ``description`` (:func:`describe`) to the ``data`` entry of the model zip ``path``,
    atomically; every other entry (the weights, the optimizers) is copied byte for byte, so
    the model acts exactly as before."""
    from arm6r_gym.files import atomic_path

    path = Path(path)
    with zipfile.ZipFile(path) as archive:
        entries = [(info, archive.read(info)) for info in archive.infolist()]
    names = [info.filename for info, _ in entries]
    if "data" not in names:
        raise ValueError(f"{path}: not a Stable-Baselines3 model (no 'data' entry in the zip)")
    with atomic_path(path, suffix=".zip") as tmp:
        with zipfile.ZipFile(tmp, "w") as out:
            for info, content in entries:
                if info.filename == "data":
                    data = json.loads(content)
                    data.update({key: description[key] for key in KEYS})
                    content = json.dumps(data, indent=4).encode()
                out.writestr(info, content)

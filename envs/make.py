"""The env factory the layers above use: check an id against the table, make an env by id.

:func:`make_env` is a module-level function so that it pickles by reference: a
``SubprocVecEnv`` worker started with ``spawn`` imports this module, which imports
``arm6r_gym`` and so registers the ids, before it calls the factory. Nothing here imports
Gymnasium until an env is made.
"""

from __future__ import annotations

import difflib

from arm6r_gym.envs.registry import ENV_IDS

__all__ = ["check_env_id", "make_env"]


def check_env_id(env_id: str) -> str:
    """Return ``env_id`` if registered, else raise ValueError suggesting the nearest id."""
    if env_id in ENV_IDS:
        return env_id
    near = difflib.get_close_matches(env_id, ENV_IDS, n=1, cutoff=0.0)
    raise ValueError(f"unknown env id {env_id!r}; did you mean {near[0]!r}?")


def make_env(env_id: str, **kwargs):
    """``gym.make(env_id, **kwargs)`` with the ids registered (SubprocVecEnv workers import
    arm6r_gym through this module, which registers them)."""
    import gymnasium as gym

    import arm6r_gym  # noqa: F401

    return gym.make(env_id, **kwargs)

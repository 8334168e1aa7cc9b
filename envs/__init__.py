"""Gymnasium environments of the 6R arm and a ball (``arm6r_gym.envs``).

An env composes a simulator, a robot, a task and an action mode (:mod:`.core`); the ids come
from one table (:mod:`.registry`). Importing this package loads neither Gymnasium's env code
nor PyBullet: the ids are registered with string entry points.
"""

from __future__ import annotations

from arm6r_gym.envs.registry import ENV_IDS, MAX_EPISODE_STEPS, register_envs

__all__ = ["ENV_IDS", "MAX_EPISODE_STEPS", "register_envs"]

"""Gymnasium environments of the 6R arm grasping a ball (``arm6r_gym.envs``).

Ids ``Arm6RBallGrasp{Mode}{Reward}-v0``, Mode in ViaPoint, ViaSequence, EEDelta, JointDelta
and Reward "" (sparse) or "Dense", registered in a loop with string entry points, so the
PyBullet code loads only when an environment is made.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

__all__ = ["ENV_IDS", "MAX_EPISODE_STEPS", "register_envs"]

#: Time limit of each action mode, in agent decisions.
MAX_EPISODE_STEPS = {"ViaPoint": 10, "ViaSequence": 1, "EEDelta": 100, "JointDelta": 100}

ENV_IDS: list[str] = [
    f"Arm6RBallGrasp{mode}{suffix}-v0"
    for mode in MAX_EPISODE_STEPS
    for suffix in ("", "Dense")
]


def register_envs() -> None:
    """Register every id in ENV_IDS with Gymnasium (idempotent)."""
    for mode, steps in MAX_EPISODE_STEPS.items():
        for suffix, reward in (("", "sparse"), ("Dense", "dense")):
            env_id = f"Arm6RBallGrasp{mode}{suffix}-v0"
            if env_id in registry:
                continue
            register(id=env_id, entry_point="arm6r_gym.envs.core:Arm6RBallGraspEnv",
                     kwargs={"action_mode": mode, "reward_type": reward},
                     max_episode_steps=steps)

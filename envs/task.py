"""The ball-grasp task: it owns the ball (places it in ``reset``, reads it for the
observation), the goal above it, reward and success (panda-gym's ``tasks/pick_and_place``
is the model).

The task knows the ball and the goal, never the robot: what it needs of the hand (its
distance to the ball, whether the fingers hold it) arrives in ``info``, so the reward stays a
function of (achieved goal, desired goal, info) that HER can recompute.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["BallGraspTask", "SpawnRegion"]


@dataclass(frozen=True)
class SpawnRegion:
    """An annular sector on the floor, in the base frame: radius (m) and azimuth (rad) ranges.

    The default (0.45-0.55 m, ±45°) lies inside the band where the reference policy's
    top-down pre-grasp, grasp and lift poses all have IK solutions within the joint limits
    of the default arm (proved densely in ``tests/test_envs.py``).
    """

    r_min: float = 0.45
    r_max: float = 0.55
    azimuth_min: float = -np.pi / 4
    azimuth_max: float = np.pi / 4

    def sample(self, rng: np.random.Generator, z: float) -> np.ndarray:
        """A point uniform in area over the sector, at height z (m)."""
        r = np.sqrt(rng.uniform(self.r_min**2, self.r_max**2))
        phi = rng.uniform(self.azimuth_min, self.azimuth_max)
        return np.array([r * np.cos(phi), r * np.sin(phi), z])

    def sample_many(self, rng: np.random.Generator, n: int, z: float) -> np.ndarray:
        """(n, 3) points drawn as :meth:`sample` draws one."""
        r = np.sqrt(rng.uniform(self.r_min**2, self.r_max**2, n))
        phi = rng.uniform(self.azimuth_min, self.azimuth_max, n)
        return np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(n, z)])

    def grid(self, n_r: int, n_phi: int, z: float) -> np.ndarray:
        """(n_r·n_phi, 3) points covering the sector, its edges included."""
        r, phi = np.meshgrid(np.linspace(self.r_min, self.r_max, n_r),
                             np.linspace(self.azimuth_min, self.azimuth_max, n_phi))
        return np.stack([r.ravel() * np.cos(phi.ravel()), r.ravel() * np.sin(phi.ravel()),
                         np.full(r.size, z)], axis=1)


class BallGraspTask:
    """Lift the ball ``lift_height`` m above where it spawned.

    Success: the ball within ``distance_threshold`` m of the goal. Rewards (vectorised
    :meth:`compute_reward`, so HER can relabel):

    * sparse: ``−1`` if ``d > threshold`` else ``0``, with ``d = ‖ball − goal‖``;
    * dense: ``−d − hand_weight · ‖hand − ball‖ − hold_weight · (1 − held)``, ``held`` = both
      finger pads touch the ball, which lies between them (the gap wider than its radius).
      The hand and hold terms are read from ``info`` (``hand_ball_distance``, ``ball_held``,
      recorded at the step), so they do not depend on
      the goal and HER relabels correctly. Every term is ≤ 0, so ending the episode on success
      is never worse than staying in it;
    * both subtract ``ik_penalty`` when ``info["ik_failed"]``.
    """

    def __init__(self, reward_type: str = "sparse", sim=None,
                 ball_radius: float = 0.025, lift_height: float = 0.10,
                 distance_threshold: float = 0.03, ik_penalty: float = 0.1,
                 hand_weight: float = 0.5, hold_weight: float = 0.25, spawn: SpawnRegion | None = None):
        if reward_type not in ("sparse", "dense"):
            raise ValueError(f"reward_type must be 'sparse' or 'dense', got {reward_type!r}")
        for name, value in (("ball_radius", ball_radius), ("lift_height", lift_height),
                            ("distance_threshold", distance_threshold)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if not (np.isfinite(ik_penalty) and ik_penalty >= 0):
            raise ValueError(f"ik_penalty must be >= 0, got {ik_penalty!r}")
        self.reward_type = reward_type
        self.sim = sim
        self.ball_radius = sim.ball_radius if sim is not None else ball_radius
        self.lift_height = lift_height
        self.distance_threshold = distance_threshold
        self.ik_penalty = ik_penalty
        self.hand_weight = hand_weight
        self.hold_weight = hold_weight
        self.spawn = spawn or SpawnRegion()
        self.goal = np.zeros(3)
        self.ball_start = np.zeros(3)

    def reset(self, rng: np.random.Generator) -> np.ndarray:
        """Draw a ball position on the floor, place the ball there at rest (in the simulator,
        if the task has one) and set the goal above it; returns the ball position."""
        self.ball_start = self.spawn.sample(rng, self.ball_radius)
        self.goal = self.ball_start + np.array([0.0, 0.0, self.lift_height])
        if self.sim is not None:
            self.sim.place_ball(self.ball_start)
        return self.ball_start

    def ball_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The ball's position (3,) m and velocity (3,) m/s, read from the simulator."""
        return self.sim.ball_state()

    def ball_held(self) -> bool:
        """Both finger pads touch the ball, and it lies between them."""
        return bool(self.sim.ball_touches_fingers())

    def step_success(self, achieved_goal, desired_goal) -> bool:
        """:meth:`is_success` of one transition, in plain floats (the per-step path)."""
        return math.dist(achieved_goal, desired_goal) <= self.distance_threshold

    def is_success(self, achieved_goal, desired_goal) -> np.ndarray:
        """(...,) bool: ball within the threshold of the goal."""
        d = np.linalg.norm(np.asarray(achieved_goal) - np.asarray(desired_goal), axis=-1)
        return d <= self.distance_threshold

    def step_reward(self, achieved_goal, desired_goal, info: dict) -> float:
        """:meth:`compute_reward` of one transition, in plain floats (the per-step path)."""
        d = math.dist(achieved_goal, desired_goal)
        if self.reward_type == "sparse":
            reward = -1.0 if d > self.distance_threshold else 0.0
        else:
            reward = (-d - self.hand_weight * float(info.get("hand_ball_distance", 0.0))
                      - self.hold_weight * (1.0 - float(info.get("ball_held", 0.0))))
        return reward - self.ik_penalty * float(info.get("ik_failed", 0.0))

    def compute_reward(self, achieved_goal, desired_goal, info) -> np.ndarray:
        """Reward for a batch (or one) of transitions; ``info`` a dict or an array of dicts."""
        achieved_goal = np.asarray(achieved_goal, dtype=float)
        d = np.linalg.norm(achieved_goal - np.asarray(desired_goal, dtype=float), axis=-1)
        if self.reward_type == "sparse":
            reward = -(d > self.distance_threshold).astype(np.float64)
        else:
            reward = (-d - self.hand_weight * _info_field(info, "hand_ball_distance", d.shape)
                      - self.hold_weight * (1.0 - _info_field(info, "ball_held", d.shape)))
        return reward - self.ik_penalty * _info_field(info, "ik_failed", d.shape)


def _info_field(info, key: str, shape) -> np.ndarray:
    """A numeric field of one info dict or of an array/list of them, as an array of ``shape``."""
    if info is None:
        return np.zeros(shape)
    if isinstance(info, dict):
        return np.broadcast_to(np.asarray(float(info.get(key, 0.0))), shape)
    infos = np.asarray(info, dtype=object).ravel()
    if infos.size != int(np.prod(shape)):
        raise ValueError(f"info holds {infos.size} dicts for {int(np.prod(shape))} transitions "
                         f"(goals of shape {shape})")
    values = np.array([float(i.get(key, 0.0)) if isinstance(i, dict) else 0.0 for i in infos])
    return values.reshape(shape)

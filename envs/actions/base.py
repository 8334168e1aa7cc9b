"""What every action mode shares: the base class, the workspace box, the duration encoding and
the plan-and-execute helpers of the via-point modes."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from arm6r_gym import checks
from arm6r_gym.envs.robot import Motion, Robot
from arm6r_gym.kinematics import UnreachablePose

__all__ = ["ActionMode", "DurationRange", "Workspace"]


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned box for via-point positions, base frame, m."""

    low: tuple[float, float, float] = (0.25, -0.45, 0.0)
    high: tuple[float, float, float] = (0.65, 0.45, 0.30)

    def to_world(self, u: np.ndarray) -> np.ndarray:
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        return lo + (np.asarray(u) + 1.0) * 0.5 * (hi - lo)

    def to_action(self, p: np.ndarray) -> np.ndarray:
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        return 2.0 * (np.asarray(p) - lo) / (hi - lo) - 1.0

    def clip(self, p: np.ndarray) -> np.ndarray:
        return np.clip(p, self.low, self.high)


@dataclass(frozen=True)
class DurationRange:
    """How an action entry in [-1, 1] encodes a segment duration: linearly onto [low, high] s."""

    low: float
    high: float

    def decode(self, a):
        """Seconds from action entries in [-1, 1] (a float or an array)."""
        return self.low + (self.high - self.low) / 2 * (a + 1.0)

    def encode(self, seconds):
        """The action entries that :meth:`decode` to ``seconds`` (clip them to [-1, 1] to use)."""
        return 2.0 * (seconds - self.low) / (self.high - self.low) - 1.0


def _positive(**values) -> None:
    """Each value a finite positive number (at most 60, seconds or metres or radians)."""
    for name, value in values.items():
        checks.number(name, value, low=0, high=60, low_open=True)


def _failed(err: UnreachablePose, planning_time: float = 0.0) -> dict:
    return {"ik_failed": True, "ik_reason": err.reason, "ik_branch": -1, "planning_time": planning_time,
            "sim_time": 0.0, "peak_joint_velocity": 0.0, "peak_joint_acceleration": 0.0,
            "peak_joint_jerk": 0.0, "tracking_error": 0.0}


def _plan(robot: Robot, poses, durations, via_rule: str, q_start=None):
    """(Motion, None) or (None, info of the failure): IK + planning, nothing moves."""
    t0 = time.perf_counter()
    try:
        return robot.plan_through(poses, durations, via_rule=via_rule, q_start=q_start), None
    except UnreachablePose as err:
        return None, _failed(err, time.perf_counter() - t0)


def _executed(robot: Robot, motion: Motion, settle: float) -> dict:
    stats = robot.execute(motion, settle=settle)
    return {"ik_failed": False, "ik_reason": "", "ik_branch": motion.branches[-1],
            "planning_time": motion.planning_time, "sim_time": stats.sim_time,
            **motion.peaks(), "tracking_error": stats.rms_tracking_error}


class ActionMode:
    """Base class: ``space``, ``apply``; ``one_shot`` modes end the episode after one step."""

    name = ""
    one_shot = False
    TABLE = ""
    space: spaces.Box

    def apply(self, action: np.ndarray, robot: Robot) -> dict:
        raise NotImplementedError

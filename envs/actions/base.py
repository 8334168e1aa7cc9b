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

__all__ = ["NOISE_FACTORS", "ActionMode", "DurationRange", "NoiseTerm", "Workspace", "noise_table"]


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

    @property
    def per_unit(self) -> np.ndarray:
        """Metres of position per action unit on each axis (the box's half-widths)."""
        return 0.5 * (np.asarray(self.high, dtype=float) - np.asarray(self.low, dtype=float))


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

    @property
    def per_unit(self) -> float:
        """Seconds per action unit."""
        return (self.high - self.low) / 2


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


#: The action-noise factors of domain randomization (:mod:`arm6r_gym.envs.randomize`), each a
#: standard deviation in physical units that every mode maps onto its own action entries.
NOISE_FACTORS: dict[str, str] = {
    "action_position_noise": "m of hand position",
    "action_rotation_noise": "rad of hand rotation",
    "action_joint_noise": "rad of joint angle",
    "action_duration_noise": "s of a segment's duration",
}


@dataclass(frozen=True)
class NoiseTerm:
    """Action noise on some entries of a mode's action: ``factor`` (of :data:`NOISE_FACTORS`)
    is a standard deviation in physical units, ``per_unit`` the physical change one action unit
    makes on each entry (so the entries' noise, in action units, is ``std / per_unit``)."""

    entries: tuple[int, ...]
    factor: str
    per_unit: tuple[float, ...]
    what: str


class ActionMode:
    """Base class: ``space``, ``apply``; ``one_shot`` modes end the episode after one step.

    Action noise (domain randomization) is given in physical units and mapped by each mode
    onto its own entries (:meth:`noise_terms`), so one preset is the same disturbance in every
    mode; the env applies it with :meth:`disturb` before :meth:`apply`."""

    name = ""
    one_shot = False
    TABLE = ""
    space: spaces.Box

    def apply(self, action: np.ndarray, robot: Robot) -> dict:
        raise NotImplementedError

    def noise_terms(self) -> list[NoiseTerm]:
        """Which action entries each action-noise factor disturbs, and how much one action
        unit of each is in physical units; entries in no term (the gripper's, a release) are
        left exact."""
        return []

    def noise_std(self, drawn: dict) -> np.ndarray | None:
        """Per-entry standard deviation, in action units, of the noise that the factors in
        ``drawn`` (``{factor: physical std}``) make; None when they make none."""
        std = np.zeros(self.space.shape)
        for term in self.noise_terms():
            if drawn.get(term.factor):
                std[list(term.entries)] = drawn[term.factor] / np.asarray(term.per_unit, dtype=float)
        return std if std.any() else None

    def disturb(self, action: np.ndarray, drawn: dict, rng: np.random.Generator) -> np.ndarray:
        """``action`` with this episode's action noise (``drawn``: the randomization's values),
        Gaussian, drawn from ``rng``; not clipped back into the box (a command at the box's edge
        is disturbed both ways; the mode's own limits, the workspace and the joint limits,
        still hold). ``action`` itself when ``drawn`` has no action noise for this mode."""
        std = self.noise_std(drawn)
        if std is None:
            return action
        return action + rng.normal(0.0, std)


def _repeat(entries, factor: str, per_unit, what: str) -> NoiseTerm:
    """A :class:`NoiseTerm` with one ``per_unit`` for every entry (a number) or one each (a sequence)."""
    entries = tuple(int(i) for i in entries)
    scale = tuple(float(s) for s in np.broadcast_to(np.asarray(per_unit, dtype=float), (len(entries),)))
    return NoiseTerm(entries, factor, scale, what)


def noise_table(modes: dict[str, ActionMode]) -> str:
    """| mode | entries | factor | one action unit is | rows for the docs, from each mode's
    :meth:`~ActionMode.noise_terms` (``modes``: a label and an instance each)."""
    rows = ["| mode | action entries disturbed | factor | one action unit is |", "|---|---|---|---|"]
    for label, mode in modes.items():
        for term in mode.noise_terms():
            unit = NOISE_FACTORS[term.factor].split()[0]
            per = ", ".join(_number(s) for s in dict.fromkeys(term.per_unit))
            rows.append(f"| {label} | {term.what} | `{term.factor}` | {per} {unit} |")
    return "\n".join(rows)


def _number(x: float) -> str:
    """``x`` as the docs write it: π and π/2 by name, else 4 significant digits."""
    for text, value in (("π", np.pi), ("π/2", np.pi / 2)):
        if abs(x - value) < 1e-12:
            return text
    return f"{x:.4g}"

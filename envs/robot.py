"""The robot as the environment sees it: the arm's kinematics joined to the simulated joints
and gripper. It knows nothing of the ball or the reward (the task owns those).

Motion is planned, then executed: :meth:`Robot.plan_through` is pure (closed-form IK chained
pose by pose, then :func:`arm6r_gym.trajectory.plan`) and returns a :class:`Motion`, or
raises :class:`~arm6r_gym.kinematics.UnreachablePose`; :meth:`Robot.execute` runs a motion
in the simulator, which feeds it to the joint motors at the servo rate.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from arm6r_gym.robot import Arm6R
from arm6r_gym.sim import ExecutionStats, Simulator
from arm6r_gym.trajectory import METHODS, Trajectory, plan

__all__ = ["Motion", "Robot", "chain_ik", "top_down_pose"]


def top_down_pose(position, yaw: float) -> np.ndarray:
    """Hand at ``position`` (m) pointing down, turned ``yaw`` rad about the vertical:
    ``Rot_z(yaw) · Rot_x(π)`` (roll = π, pitch = 0 in SPEC §1's RPY), written out."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s, 0.0, position[0]], [s, -c, 0.0, position[1]],
                     [0.0, 0.0, -1.0, position[2]], [0.0, 0.0, 0.0, 1.0]])


def chain_ik(arm: Arm6R, poses, q_start) -> tuple[np.ndarray, tuple[int, ...]]:
    """Closed-form IK chained point by point (SPEC §3): each pose's reference is the previous
    pose's chosen solution. Returns (Q (len, 6) rad, branches) or raises UnreachablePose."""
    Q, branches = [], []
    q_ref = np.asarray(q_start, dtype=float)
    for T in poses:
        q, b = arm.ik_closest(T, q_ref, return_branch=True)
        Q.append(q)
        branches.append(b)
        q_ref = q
    return np.array(Q).reshape(-1, 6), tuple(branches)


@dataclass(frozen=True)
class Motion:
    """A planned joint motion: q_via (K, 6) rad from the start joints through every pose's
    solution, their branches (K-1,), the trajectory, and the wall seconds planning took."""

    q_via: np.ndarray
    branches: tuple[int, ...]
    trajectory: Trajectory
    planning_time: float = 0.0

    def peaks(self) -> dict:
        """Largest planned |q̇|, |q̈| and |q⃛| over the samples (rad/s, rad/s², rad/s³)."""
        tr = self.trajectory
        return {"peak_joint_velocity": float(np.abs(tr.qd).max()),
                "peak_joint_acceleration": float(np.abs(tr.qdd).max()),
                "peak_joint_jerk": float(np.abs(tr.qddd).max())}


class Robot:
    """Arm6R kinematics joined to the simulated arm and gripper."""

    def __init__(self, arm: Arm6R, sim: Simulator, interpolation: str = "quintic"):
        if interpolation not in METHODS:
            raise ValueError(f"interpolation must be one of {METHODS}, got {interpolation!r}")
        self.arm = arm
        self.sim = sim
        self.interpolation = interpolation
        self.q_cmd = np.zeros(6)

    # -------------------------------------------------------------- reading
    def joints(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured joints (6,) rad and velocities (6,) rad/s."""
        return self.sim.joint_state()

    def hand_pose(self) -> np.ndarray:
        """The simulated hand frame H, 4×4 (m)."""
        return self.sim.hand_pose()

    def gripper_opening(self) -> float:
        return self.sim.gripper_opening()

    @property
    def gripper_closed(self) -> bool:
        """The fingers are being driven shut."""
        return self.sim.gripper_target < 1e-6

    def torque_meter(self):
        """The simulator's running peak torque, torque step and work (see TorqueMeter)."""
        return self.sim.meter

    # -------------------------------------------------------------- acting
    def reset(self, q: np.ndarray) -> None:
        """Teleport the arm to joints q (rad), gripper open, at rest."""
        self.q_cmd = np.asarray(q, dtype=float).copy()
        self.sim.reset(self.q_cmd, opening=None)

    def plan_through(self, poses, durations, via_rule: str = "source", q_start=None,
                     method: str | None = None) -> Motion:
        """Plan (pure: nothing moves) a joint trajectory from ``q_start`` (default: the measured
        joints) through the hand poses: IK chained pose by pose, then the cubic, quintic or
        spline planner (``method``, default the robot's interpolation) with the poses reached
        at the cumulative ``durations`` (s). Raises UnreachablePose if a pose has no solution."""
        t0 = time.perf_counter()
        q0 = self.joints()[0] if q_start is None else np.asarray(q_start, dtype=float)
        Q, branches = chain_ik(self.arm, poses, q0)
        q_via = np.vstack([q0, Q])
        times = np.concatenate([[0.0], np.cumsum(durations)])
        method = method or self.interpolation
        rule = "source" if method == "spline" and len(times) > 2 else via_rule
        traj = plan(q_via, times, method=method, via_rule=rule, dt=self.sim.control_period)
        return Motion(q_via, branches, traj, time.perf_counter() - t0)

    def execute(self, motion: Motion, settle: float = 0.1) -> ExecutionStats:
        """Run a planned motion in the simulator (setpoints at the servo rate), then hold its
        last setpoint for ``settle`` s."""
        stats = self.sim.execute(motion.trajectory, settle=settle)
        self.q_cmd = motion.q_via[-1].copy()
        return stats

    def servo(self, q_target: np.ndarray) -> float:
        """One control period towards joint target q (rad); returns the simulated time."""
        self.q_cmd = np.asarray(q_target, dtype=float).copy()
        return self.sim.servo(self.q_cmd)

    def hold(self, duration: float) -> float:
        return self.sim.hold(duration)

    def set_gripper(self, close: bool) -> None:
        self.sim.set_gripper(0.0 if close else self.arm.gripper.max_opening)

    top_down_pose = staticmethod(top_down_pose)

"""The robot as the environment sees it: the arm's kinematics plus the simulated joints and
gripper. It knows nothing of the ball or the reward."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from arm6r_gym.kinematics import UnreachablePose
from arm6r_gym.robot import Arm6R
from arm6r_gym.sim import Simulator
from arm6r_gym.trajectory import plan

__all__ = ["MoveResult", "Robot"]



@dataclass
class MoveResult:
    """Outcome of one planned motion (see :meth:`Robot.move_through`)."""

    ik_failed: bool = False
    ik_reason: str = ""
    branches: tuple[int, ...] = ()
    planning_time: float = 0.0
    sim_time: float = 0.0
    peak_velocity: float = 0.0
    peak_acceleration: float = 0.0
    peak_jerk: float = 0.0
    tracking_error: float = 0.0


class Robot:
    """Arm6R kinematics joined to the simulated arm."""

    def __init__(self, arm: Arm6R, sim: Simulator, interpolation: str = "quintic"):
        if interpolation not in ("cubic", "quintic"):
            raise ValueError(f"interpolation must be 'cubic' or 'quintic', got {interpolation!r}")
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

    # -------------------------------------------------------------- acting
    def reset(self, q: np.ndarray, ball_position) -> None:
        self.q_cmd = np.asarray(q, dtype=float).copy()
        self.sim.reset(self.q_cmd, opening=None, ball_position=ball_position)

    def solve(self, poses: list[np.ndarray], q_start: np.ndarray):
        """Closed-form IK chained point by point (SPEC §3): each pose's reference is the
        previous pose's chosen solution. Returns (Q (len, 6), branches) or raises
        UnreachablePose."""
        Q, branches = [], []
        q_ref = q_start
        for T in poses:
            q, b = self.arm.ik_closest(T, q_ref, return_branch=True)
            Q.append(q)
            branches.append(b)
            q_ref = q
        return np.array(Q), tuple(branches)

    def move_through(self, poses: list[np.ndarray], durations: list[float],
                     via_rule: str = "source", settle: float = 0.1) -> MoveResult:
        """Plan a joint trajectory from the current joints through the hand poses (IK, then
        the cubic/quintic planner) and execute it. If any pose has no IK solution, nothing
        moves and the result says why."""
        t0 = time.perf_counter()
        q_now, _ = self.joints()
        try:
            Q, branches = self.solve(poses, q_now)
        except UnreachablePose as err:
            return MoveResult(ik_failed=True, ik_reason=err.reason,
                              planning_time=time.perf_counter() - t0)
        times = np.concatenate([[0.0], np.cumsum(durations)])
        traj = plan(np.vstack([q_now, Q]), times, method=self.interpolation, via_rule=via_rule,
                    dt=self.sim.control_period)
        planning_time = time.perf_counter() - t0
        stats = self.sim.execute(traj, settle=settle)
        self.q_cmd = Q[-1].copy()
        return MoveResult(
            branches=branches, planning_time=planning_time, sim_time=stats.sim_time,
            peak_velocity=float(np.abs(traj.qd).max()), peak_acceleration=float(np.abs(traj.qdd).max()),
            peak_jerk=float(np.abs(traj.qddd).max()), tracking_error=stats.rms_tracking_error)

    def servo(self, q_target: np.ndarray) -> float:
        """One control period towards joint target q (rad); returns the simulated time."""
        self.q_cmd = np.asarray(q_target, dtype=float).copy()
        return self.sim.servo(self.q_cmd)

    def hold(self, duration: float) -> float:
        return self.sim.hold(duration)

    def set_gripper(self, close: bool) -> None:
        self.sim.set_gripper(0.0 if close else self.arm.gripper.max_opening)

    @staticmethod
    def top_down_pose(position, yaw: float) -> np.ndarray:
        """Hand at ``position`` (m) pointing down, turned ``yaw`` rad about the vertical:
        ``Rot_z(yaw) · Rot_x(π)`` (roll = π, pitch = 0 in SPEC §1's RPY), written out."""
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, s, 0.0, position[0]], [s, -c, 0.0, position[1]],
                         [0.0, 0.0, -1.0, position[2]], [0.0, 0.0, 0.0, 1.0]])

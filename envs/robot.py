"""The robot as the environment sees it: the arm's kinematics joined to the simulated joints
and gripper. It knows nothing of the ball or the reward (the task owns those).

Motion is planned, then executed: :meth:`Robot.plan_through` is pure (closed-form IK chained
pose by pose, then :func:`arm6r_gym.trajectory.plan`) and returns a :class:`Motion`, or
raises :class:`~arm6r_gym.kinematics.UnreachablePose`; :meth:`Robot.execute` runs a motion
in the simulator, which feeds it to the joint motors at the servo rate.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass

import numpy as np

from arm6r_gym.kinematics import UnreachablePose
from arm6r_gym.robot import Arm6R
from arm6r_gym.sim import ExecutionStats, Simulator
from arm6r_gym.trajectory import METHODS, Trajectory, plan

__all__ = ["EMPTY_GAP", "HOME_HAND_POSITION", "SETTLE_TIME", "Motion", "Robot", "chain_ik", "home_joints",
           "last_reachable_on_the_way", "top_down_pose"]

#: Where the hand waits, pointing down, at the start of every episode (m).
HOME_HAND_POSITION = (0.48, 0.0, 0.22)
#: Simulated seconds the arm settles at home under its motors before an env's first episode.
SETTLE_TIME = 1.5
#: Fingers closed to a gap below this fraction of their full opening hold nothing.
EMPTY_GAP = 0.25


def top_down_pose(position, yaw: float) -> np.ndarray:
    """Hand at ``position`` (m) pointing down, turned ``yaw`` rad about the vertical:
    ``Rot_z(yaw) · Rot_x(π)`` (roll = π, pitch = 0 in the RPY of
    docs/mathematics.md#the-arm-and-its-dh-model), written out."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s, 0.0, position[0]], [s, -c, 0.0, position[1]],
                     [0.0, 0.0, -1.0, position[2]], [0.0, 0.0, 0.0, 1.0]])


def home_joints(arm: Arm6R) -> np.ndarray:
    """The joints (6,) rad of the start pose: the hand at :data:`HOME_HAND_POSITION` pointing
    down, the solution closest to q = 0."""
    return arm.ik_closest(top_down_pose(HOME_HAND_POSITION, 0.0), np.zeros(6))


def chain_ik(arm: Arm6R, poses, q_start) -> tuple[np.ndarray, tuple[int, ...]]:
    """Closed-form IK chained point by point (docs/mathematics.md#the-least-joint-change-rule):
    each pose's reference is the previous pose's chosen solution. Returns (Q (len, 6) rad,
    branches) or raises UnreachablePose."""
    Q, branches = [], []
    q_ref = np.asarray(q_start, dtype=float)
    for T in poses:
        q, b = arm.ik_closest(T, q_ref, return_branch=True)
        Q.append(q)
        branches.append(b)
        q_ref = q
    return np.array(Q).reshape(-1, 6), tuple(branches)


def last_reachable_on_the_way(arm, T_from: np.ndarray, T_to: np.ndarray, q_ref: np.ndarray,
                              iterations: int = 10) -> np.ndarray | None:
    """The pose farthest along the way from ``T_from`` (reachable) towards ``T_to``
    (unreachable) that has an in-limit IK solution, found by bisection on the fraction s of
    the way (position on the straight segment, orientation slerped), to 2^-iterations.
    None if no pose past s = 0 is reachable (the arm would not move)."""
    from scipy.spatial.transform import Rotation, Slerp

    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([T_from[:3, :3], T_to[:3, :3]])))

    def pose(s: float) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = slerp(s).as_matrix()
        T[:3, 3] = (1.0 - s) * T_from[:3, 3] + s * T_to[:3, 3]
        return T

    lo, hi = 0.0, 1.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        try:
            arm.ik_closest(pose(mid), q_ref)
            lo = mid
        except UnreachablePose:
            hi = mid
    return pose(lo) if lo > 0.0 else None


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
    """Arm6R kinematics joined to the simulated arm and gripper: the one path from an action
    mode to the simulator."""

    def __init__(self, arm: Arm6R, sim: Simulator, interpolation: str = "quintic"):
        if interpolation not in METHODS:
            raise ValueError(f"interpolation must be one of {METHODS}, got {interpolation!r}")
        self.arm = arm
        self.sim = sim
        self.interpolation = interpolation
        #: the joints (6,) rad last commanded: the reference of the least-change rule
        self.q_cmd = np.zeros(6)
        #: None, or a list that :meth:`execute` appends (simulated start time s, Motion) to
        #: (the export of an episode's plans, arm6r_gym.agents.export)
        self.motion_log: list | None = None

    # -------------------------------------------------------------- reading
    def joints(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured joints (6,) rad and velocities (6,) rad/s."""
        return self.sim.scene.joint_state()

    def hand_pose(self) -> np.ndarray:
        """The simulated hand frame H, 4×4 (m)."""
        return self.sim.scene.hand_pose()

    def pose_of(self, q: np.ndarray) -> np.ndarray:
        """The hand pose (4×4, m) of joints ``q`` (6,) rad, by the arm's kinematics."""
        return self.arm.fk(q)

    def commanded_pose(self) -> np.ndarray:
        """The hand pose (4×4, m) of the commanded joints (where the arm is being driven)."""
        return self.pose_of(self.q_cmd)

    def gripper_opening(self) -> float:
        return self.sim.scene.gripper_opening()

    @property
    def gripper_closed(self) -> bool:
        """The fingers are being driven shut."""
        return self.sim.gripper_target < 1e-6

    @property
    def gripper_empty(self) -> bool:
        """The fingers are driven shut and have closed on nothing."""
        return self.gripper_closed and self.gripper_opening() < EMPTY_GAP * self.arm.gripper.max_opening

    @contextlib.contextmanager
    def metered(self):
        """Measure the motors inside the block: yields a dict that then holds the peak torque,
        the peak torque step and the work (see :class:`~arm6r_gym.sim.TorqueMeter`)."""
        meter = self.sim.meter
        meter.reset()
        out: dict = {}
        try:
            yield out
        finally:
            out.update(meter.read())

    # -------------------------------------------------------------- planning (pure)
    def solve(self, T: np.ndarray) -> tuple[np.ndarray, int]:
        """The IK solution of hand pose ``T`` closest to the commanded joints, and its branch;
        raises UnreachablePose."""
        return self.arm.ik_closest(T, self.q_cmd, return_branch=True)

    def clip_to_limits(self, q: np.ndarray) -> np.ndarray:
        """Joints ``q`` (6,) rad clipped into the arm's limits."""
        lim = self.arm.limits
        return np.clip(q, lim[:, 0], lim[:, 1])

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

    def replan_from_here(self, motion: Motion) -> Motion:
        """The same joint goal as ``motion``, planned from where the joints are now (a grasp
        leaves them a little off a plan's end): same branch, same duration, no new IK."""
        q_now = self.joints()[0]
        tr = motion.trajectory
        q_via = np.vstack([q_now, motion.q_via[-1]])
        traj = plan(q_via, tr.times, method=tr.method, via_rule=tr.via_rule, dt=tr.dt)
        return Motion(q_via, motion.branches, traj, motion.planning_time)

    def last_reachable_toward(self, T: np.ndarray, iterations: int = 10) -> np.ndarray | None:
        """The pose farthest along the straight way from the commanded pose towards ``T`` that
        has an in-limit IK solution (:func:`~arm6r_gym.envs.actions.last_reachable_on_the_way`),
        or None if the arm could not move towards it at all."""
        from arm6r_gym.envs.actions import last_reachable_on_the_way

        return last_reachable_on_the_way(self.arm, self.commanded_pose(), T, self.q_cmd, iterations)

    # -------------------------------------------------------------- acting
    def reset(self, q: np.ndarray) -> None:
        """Teleport the arm to joints q (rad), gripper open, at rest."""
        self.q_cmd = np.asarray(q, dtype=float).copy()
        self.sim.reset(self.q_cmd, opening=None)

    def snapshot(self) -> tuple:
        """The simulator's :meth:`~arm6r_gym.sim.Simulator.snapshot` and the commanded joints."""
        return self.sim.snapshot(), self.q_cmd.copy()

    def restore(self, snap: tuple) -> None:
        """Return to a :meth:`snapshot`: the world, the motors' state and the commanded joints."""
        state, q_cmd = snap
        self.sim.restore(state)
        self.q_cmd = q_cmd.copy()

    def execute(self, motion: Motion, settle: float = 0.1) -> ExecutionStats:
        """Run a planned motion in the simulator (setpoints at the servo rate), then hold its
        last setpoint for ``settle`` s."""
        if self.motion_log is not None:
            self.motion_log.append((self.sim.time, motion))
        stats = self.sim.execute(motion.trajectory, settle=settle)
        self.q_cmd = motion.q_via[-1].copy()
        return stats

    def servo(self, q_target: np.ndarray) -> float:
        """One control period towards joint target q (rad); returns the simulated time."""
        self.q_cmd = np.asarray(q_target, dtype=float).copy()
        return self.sim.servo(self.q_cmd)

    def hold(self, duration: float) -> float:
        """Hold the commanded joints for ``duration`` s; returns the simulated time."""
        return self.sim.hold(duration)

    def set_gripper_closed(self, closed: bool) -> None:
        """Drive the fingers shut (``closed``) or fully open."""
        self.sim.set_gripper_opening(0.0 if closed else self.arm.gripper.max_opening)

    top_down_pose = staticmethod(top_down_pose)

"""ViaSequence: the source's ball-grasp path in one decision."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from arm6r_gym import checks
from arm6r_gym.envs.actions.base import (
    ActionMode,
    DurationRange,
    NoiseTerm,
    Workspace,
    _executed,
    _plan,
    _positive,
    _repeat,
)
from arm6r_gym.envs.robot import Motion, Robot, top_down_pose
from arm6r_gym.kinematics import UnreachablePose

__all__ = ["ViaSequence"]


class ViaSequence(ActionMode):
    """The source's ball-grasp path in one decision: K via-points with their times, planned
    through all points at once (the source's via-point rule, docs/mathematics.md#the-via-point-velocity-rule), then close, lift, done.

    With ``place_points`` M > 0 the decision goes on after the lift: M more via-points with
    their times, planned through at once from the lift pose with the ball in the hand, then,
    if the action's release entry asks it, the gripper opens and the hand retreats
    ``lift_height`` upwards. M = 0 (the default) is the grasp alone, its action unchanged."""

    name = "ViaSequence"
    #: each segment duration's encoding
    DURATIONS = DurationRange(0.5, 1.5)
    one_shot = True
    TABLE = """\
| index | meaning (K via-points, default 3: via-point 1, via-point 2, grasp pose) | maps [-1, 1] to |
|---|---|---|
| 4k+0 … 4k+2 | position of via-point k | the workspace box (as ViaPoint, `frame="world"`) |
| 4k+3 | yaw of via-point k (hand pointing down) | ±π rad |
| 4K+k | duration of segment k (arrival time of via-point k minus the previous one) | 0.5-1.5 s |
| then | the gripper closes (0.4 s), the hand lifts `lift_height` (1 s); with `place_points=0` (the default) the episode ends | |
| 5K+4m+0 … 5K+4m+2 (`place_points=M` > 0) | position of place via-point m, through which the hand carries the ball after the lift | the workspace box |
| 5K+4m+3 | yaw of place via-point m (hand pointing down) | ±π rad |
| 5K+4M+m | duration of place segment m (the first from the lift pose) | 0.5-1.5 s |
| 5K+5M | release | > 0: the gripper opens (0.4 s) and the hand retreats `lift_height` upwards (1 s); ≤ 0: the hand keeps the ball; the episode ends |

The action has 5K entries, or 5K + 5M + 1 with place via-points. If any via-point, the lift
pose or (with `place_points`) a place via-point or the retreat pose has no IK solution,
nothing moves (`ik_failed`)."""

    def __init__(self, n_points: int = 3, workspace: Workspace | None = None,
                 lift_height: float = 0.10, gripper_time: float = 0.4, lift_time: float = 1.0,
                 place_points: int = 0):
        checks.integer("n_points", n_points, 1, 100)
        checks.integer("place_points", place_points, 0, 100)
        _positive(lift_height=lift_height, gripper_time=gripper_time, lift_time=lift_time)
        self.n_points, self.place_points = n_points, place_points
        self.workspace = workspace or Workspace()
        self.lift_height, self.gripper_time, self.lift_time = lift_height, gripper_time, lift_time
        n = 5 * n_points + (5 * place_points + 1 if place_points else 0)
        self.space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)

    def _points(self, a: np.ndarray, K: int):
        """(K top-down hand poses, K durations s) from 5K entries: 4K positions and yaws, then K durations."""
        pts = a[: 4 * K].reshape(K, 4)
        poses = [top_down_pose(self.workspace.to_world(p[:3]), np.pi * p[3]) for p in pts]
        return poses, self.DURATIONS.decode(a[4 * K: 5 * K])

    def decode(self, action, robot: Robot | None = None):
        """(K top-down hand poses, K segment durations s) from an action (the grasp part)."""
        return self._points(np.asarray(action, dtype=float), self.n_points)

    def decode_place(self, action):
        """(M place poses, M durations s, release?) from an action with ``place_points`` M > 0."""
        if not self.place_points:
            raise ValueError("decode_place needs place_points > 0")
        a = np.asarray(action, dtype=float)
        poses, durations = self._points(a[5 * self.n_points:], self.place_points)
        return poses, durations, bool(a[-1] > 0)

    def encode(self, positions, yaws, durations, place_positions=None, place_yaws=None, place_durations=None,
               release: bool = False) -> np.ndarray:
        """The action of K grasp via-points and, with ``place_points`` M > 0, M place via-points
        and the release (positions m, yaws rad, durations s)."""
        parts = [self._encode_points(positions, yaws, durations, self.n_points)]
        if self.place_points:
            if place_positions is None:
                raise ValueError(f"place_points={self.place_points}: give place_positions, place_yaws, place_durations")
            parts += [self._encode_points(place_positions, place_yaws, place_durations, self.place_points),
                      np.array([1.0 if release else -1.0])]
        return np.clip(np.concatenate(parts), -1, 1).astype(np.float32)

    def _encode_points(self, positions, yaws, durations, K: int) -> np.ndarray:
        pos = np.asarray(positions, dtype=float).reshape(K, 3)
        yaws = (np.asarray(yaws, dtype=float) + np.pi) % (2 * np.pi) - np.pi
        pts = np.column_stack([self.workspace.to_action(pos), yaws / np.pi])
        return np.concatenate([pts.ravel(), self.DURATIONS.encode(np.asarray(durations, dtype=float))])

    def noise_terms(self) -> list[NoiseTerm]:
        """Position noise on every via-point's x, y, z (one action unit: the workspace box's
        half-width on that axis), rotation noise on every via-point's yaw, duration noise on
        every segment's duration (0.5 s an action unit), the place via-points' alike; the
        release entry stays exact."""
        terms = []
        for start, K, kind, at, k, n in ((0, self.n_points, "grasp", "", "k", "K"),
                                         (5 * self.n_points, self.place_points, "place", "5K+", "m", "M")):
            if not K:
                continue
            terms += [
                _repeat([start + 4 * j + i for j in range(K) for i in range(3)], "action_position_noise",
                        np.tile(self.workspace.per_unit, K), f"{at}4{k}+0 … {at}4{k}+2: {kind} via-point {k}'s x, y, z"),
                _repeat([start + 4 * j + 3 for j in range(K)], "action_rotation_noise", np.pi,
                        f"{at}4{k}+3: {kind} via-point {k}'s yaw"),
                _repeat(range(start + 4 * K, start + 5 * K), "action_duration_noise", self.DURATIONS.per_unit,
                        f"{at}4{n}+{k}: {kind} segment {k}'s duration"),
            ]
        return terms

    def apply(self, action, robot):
        poses, durations = self.decode(action)
        lift = poses[-1].copy()
        lift[2, 3] += self.lift_height
        motion, failure = _plan(robot, poses, list(durations), via_rule="source")
        if failure:
            return failure
        # the lift (and the place leg) is planned from the grasp's joints before anything moves:
        # an unreachable pose fails the decision without a half-executed grasp
        lift_motion, failure = _plan(robot, [lift], [self.lift_time], "rest", q_start=motion.q_via[-1])
        if failure:
            failure["planning_time"] += motion.planning_time
            return failure
        planned = [motion, lift_motion]
        if self.place_points:
            place, failure = self._plan_place(action, robot, lift_motion, planned)
            if failure:
                return failure
        robot.set_gripper_closed(False)
        info = _executed(robot, motion, settle=0.1)
        robot.set_gripper_closed(True)
        info["sim_time"] += robot.hold(self.gripper_time)
        lifted = _executed(robot, robot.replan_from_here(lift_motion), settle=0.3)
        self._merge(info, lifted, lift_motion)
        if self.place_points:
            self._execute_place(robot, info, *place)
        return info

    def _plan_place(self, action, robot, lift_motion, planned):
        """((place motion, poses, durations, retreat motion or None), None) or (None, info of
        the failure): the place leg planned from the lift's joints, nothing moves."""
        poses, durations, release = self.decode_place(action)
        place_motion, failure = _plan(robot, poses, list(durations), "source", q_start=lift_motion.q_via[-1])
        retreat_motion = None
        if not failure and release:
            up = poses[-1].copy()
            up[2, 3] += self.lift_height
            retreat_motion, failure = _plan(robot, [up], [self.lift_time], "rest", q_start=place_motion.q_via[-1])
            planned.append(place_motion)
        if failure:
            failure["planning_time"] += sum(m.planning_time for m in planned)
            return None, failure
        return (place_motion, poses, durations, retreat_motion), None

    def _execute_place(self, robot, info, place_motion, poses, durations, retreat_motion) -> None:
        """Carry the ball through the place via-points (planned again from the joints the lift
        left, the same poses), then release and retreat if asked."""
        try:
            here = robot.plan_through(poses, list(durations), via_rule="source")
        except UnreachablePose:
            here = place_motion
        self._merge(info, _executed(robot, here, settle=0.3), here)
        if retreat_motion is not None:
            robot.set_gripper_closed(False)
            info["sim_time"] += robot.hold(self.gripper_time)
            self._merge(info, _executed(robot, robot.replan_from_here(retreat_motion), settle=0.3), retreat_motion)

    @staticmethod
    def _merge(info: dict, more: dict, motion: Motion) -> None:
        """Add a later motion's execution to the decision's info: times summed, peaks the largest."""
        info["sim_time"] += more["sim_time"]
        info["planning_time"] += motion.planning_time
        info["tracking_error"] = max(info["tracking_error"], more["tracking_error"])
        for key in ("peak_joint_velocity", "peak_joint_acceleration", "peak_joint_jerk"):
            info[key] = max(info[key], more[key])

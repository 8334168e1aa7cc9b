"""The reference policy of the ball-over-wall task: the ball grasp's planner
(:class:`~arm6r_gym.agents.planner.PlannerPolicy`: the same closed-form IK and trajectory
planner, no learning) with via-points added above the wall until the planned path is clear.

A path is checked as the env will run it: the joint trajectory that
:meth:`~arm6r_gym.envs.robot.Robot.plan_through` plans for the action (same IK chain, same
interpolation, same via-point rule), sampled every :data:`CHECK_DT` s, each sample's arm (the
capsules and gripper box of :class:`~arm6r_gym.envs.geometry.ArmShape`) at least ``margin`` m
from the wall read from the observation.

* ViaPoint: the grasp's next via-point if its segment is clear; else, lowest height first,
  the same point raised over the wall, a rise straight up from the hand, or the point above
  the wall's middle on the way; the first clear one.
* ViaSequence: the path home → up → over the wall → above the ball → pre-grasp → ball
  (``n_points`` via-points, 5 in the registered ids), at the lowest height over the wall that
  leaves the whole planned trajectory clear.
* EEDelta / JointDelta: a closed loop that first rises above the wall's top (finger tips
  ``margin`` over it), crosses at that height to above the ball, then runs the grasp's phases.

The phase is read from the observation alone, as the grasp planner's, so the policy runs on
batched observations and recovers when a grasp misses.
"""

from __future__ import annotations

import numpy as np

from arm6r_gym.agents.planner import PRE_GRASP_HEIGHT, PlannerPolicy
from arm6r_gym.envs.actions import EEDelta, JointDelta, ViaPoint, ViaSequence, Workspace
from arm6r_gym.envs.geometry import FINGER_TIP_BEYOND_H, ArmShape, Box
from arm6r_gym.envs.observation import ROBOT_FIELDS, SLICES, ObservationTable
from arm6r_gym.envs.robot import Robot, top_down_pose
from arm6r_gym.envs.tasks.wall import BallOverWallTask
from arm6r_gym.kinematics import UnreachablePose

__all__ = ["CHECK_DT", "OverWallPlanner", "PlanOnly"]

#: Seconds between the samples of a planned trajectory that are checked against the wall.
CHECK_DT = 0.01
#: Steps (m) between the heights over the wall that are tried, lowest first.
HEIGHT_STEP = 0.01
#: The Cartesian step (m, per axis) the grasp planner's JointDelta takes towards a target.
JOINT_STEP_REACH = 0.02
_HAND, _BALL = SLICES["hand"], SLICES["ball"]


class PlanOnly:
    """What :meth:`Robot.plan_through` reads of a simulator when it is given the start joints:
    the control period (the trajectory's sampling period). A :class:`Robot` over it plans and
    never moves."""

    def __init__(self, control_period: float):
        self.control_period = float(control_period)


def _settings(env) -> tuple[str, float, ObservationTable]:
    """(interpolation, control period s, observation table) of a gym env, wrapped or a VecEnv."""
    if hasattr(env, "get_attr"):
        robot, table = env.get_attr("robot", [0])[0], env.get_attr("obs_table", [0])[0]
    else:
        robot, table = env.unwrapped.robot, env.unwrapped.obs_table
    return robot.interpolation, robot.sim.control_period, table


class OverWallPlanner(PlannerPolicy):
    """Scripted reference policy of :class:`~arm6r_gym.envs.tasks.wall.BallOverWallTask`
    (module docstring); SB3's ``predict`` signature. ``margin``: the clearance (m) every
    checked sample keeps from the wall."""

    def __init__(self, env=None, *, action_mode=None, arm=None, ball_radius: float = 0.025,
                 interpolation: str = "quintic", control_period: float = 0.05, margin: float = 0.02):
        super().__init__(env, action_mode=action_mode, arm=arm, ball_radius=ball_radius)
        table = ObservationTable(ROBOT_FIELDS + BallOverWallTask.obs_fields)
        if env is not None:
            interpolation, control_period, table = _settings(env)
        self.margin = float(margin)
        self.shape = ArmShape(self.arm)
        #: plans exactly as the env's robot does, without a world
        self.planner = Robot(self.arm, PlanOnly(control_period), interpolation=interpolation)
        self.slices = table.slices
        self.tip = FINGER_TIP_BEYOND_H * self.arm.gripper.finger_length
        # JointDelta has no workspace: it keeps to the other modes' box
        workspace = getattr(self.mode, "workspace", None) or Workspace()
        #: the highest hand position the policy asks for, m
        self.z_top = float(workspace.high[2])

    # ------------------------------------------------------------------ the wall
    def wall(self, o: np.ndarray) -> Box:
        """The wall read from an observation vector."""
        s = self.slices
        return Box(tuple(o[s["wall"]].astype(float)), tuple(o[s["wall_half_extents"]].astype(float)),
                   float(o[s["wall_yaw"]][0]))

    def heights(self, box: Box) -> np.ndarray:
        """Hand heights (m) over the wall to try, lowest first: from the finger tips ``margin``
        over its top up to the mode's highest reachable height."""
        top = box.centre[2] + box.half_extents[2]
        low = top + self.tip + self.margin + 0.005
        if low >= self.z_top:
            return np.array([self.z_top])
        return np.append(np.arange(low, self.z_top, HEIGHT_STEP), self.z_top)

    def clearance(self, trajectory, box: Box) -> float:
        """The least distance (m) from the arm to the wall over a planned trajectory."""
        t = np.arange(trajectory.times[0], trajectory.times[-1] + 1e-9, CHECK_DT)
        q = trajectory.at(np.append(t, trajectory.times[-1]))[0]
        return float(self.shape.clearance(q, box).min())

    def planned(self, q, positions, durations, via_rule: str):
        """The trajectory the env would plan from joints ``q`` through top-down (yaw 0) hand
        positions, or None if one has no IK solution."""
        poses = [top_down_pose(p, 0.0) for p in positions]
        try:
            return self.planner.plan_through(poses, durations, via_rule=via_rule, q_start=q).trajectory
        except UnreachablePose:
            return None

    # ------------------------------------------------------------------ the next target
    def _target(self, o: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, bool]:
        target, close = super()._target(o, goal)
        if self._phase(o) != "approach":
            if isinstance(self.mode, JointDelta):
                target = self._within_joint_step(o, target)
            return target, close                  # at the ball or lifting it: the wall is behind
        if isinstance(self.mode, ViaPoint):
            return self._clear_via_point(o, target), close
        if isinstance(self.mode, EEDelta):
            return self._closed_loop(o, target), close
        if isinstance(self.mode, JointDelta):
            return self._within_joint_step(o, self._closed_loop(o, target)), close
        return target, close

    # ------------------------------------------------------------------ ViaPoint
    def _executed(self, o: np.ndarray, target: np.ndarray) -> np.ndarray:
        """The position the ViaPoint mode will go to when the grasp planner asks for ``target``."""
        mode: ViaPoint = self.mode
        if mode.frame == "world":
            return mode.workspace.clip(target)
        a = self._via_point(o, target, False)[:3].astype(float)
        return o[_HAND] + mode.max_delta * a

    def _clear_via_point(self, o: np.ndarray, target: np.ndarray) -> np.ndarray:
        box, q, hand = self.wall(o), o[:6].astype(float), o[_HAND].astype(float)
        duration = [self.mode.duration]
        best, best_clearance = target, -np.inf

        def clear(p) -> bool:
            nonlocal best, best_clearance
            tr = self.planned(q, [self._executed(o, p)], duration, "rest")
            if tr is None:
                return False
            c = self.clearance(tr, box)
            if c > best_clearance:
                best, best_clearance = p, c
            return c >= self.margin

        if clear(target):
            return target
        centre = np.asarray(box.centre)
        for z in self.heights(box):
            above = np.array([target[0], target[1], z])
            rise = np.array([hand[0], hand[1], z])
            # over the wall's middle, where the way from the hand to the target crosses it
            way = target[:2] - hand[:2]
            s = np.clip(np.dot(centre[:2] - hand[:2], way) / max(np.dot(way, way), 1e-12), 0.0, 1.0)
            middle = np.array([*(hand[:2] + s * way), z])
            for p in (above, rise, middle):
                if p is rise and hand[2] > z - 0.005:
                    continue                       # already this high: no progress
                if clear(p):
                    return p
        return best

    # ------------------------------------------------------------------ ViaSequence
    def _via_sequence(self, o: np.ndarray) -> np.ndarray:
        mode: ViaSequence = self.mode
        box, q, hand, ball = self.wall(o), o[:6].astype(float), o[_HAND].astype(float), o[_BALL].astype(float)
        K = mode.n_points
        pre = ball + np.array([0.0, 0.0, PRE_GRASP_HEIGHT])
        best, best_clearance = None, -np.inf
        for z in self.heights(box):
            for path in self._layouts(hand, ball, pre, box, z, K):
                positions = mode.workspace.clip(np.array(path))
                durations = np.ones(K)
                tr = self.planned(q, positions, list(durations), "source")
                if tr is None:
                    continue
                c = self.clearance(tr, box)
                if c > best_clearance:
                    best, best_clearance = (positions, durations), c
                if c >= self.margin:
                    return mode.encode(positions, np.zeros(K), durations)
        if best is None:
            return super()._via_sequence(o)
        return mode.encode(best[0], np.zeros(K), best[1])

    @staticmethod
    def _layouts(hand, ball, pre, box: Box, z: float, K: int):
        """Candidate via-point lists (K positions each) over the wall at height z, the most
        direct first: up from the hand, over the wall's middle, above the ball, the pre-grasp,
        the ball; fewer points drop some, more repeat the pre-grasp."""
        up = np.array([hand[0], hand[1], z])
        over_ball = np.array([ball[0], ball[1], z])
        centre = np.asarray(box.centre)
        way = ball[:2] - hand[:2]
        s = np.clip(np.dot(centre[:2] - hand[:2], way) / max(np.dot(way, way), 1e-12), 0.0, 1.0)
        middle = np.array([*(hand[:2] + s * way), z])
        if K >= 5:
            pad = [pre] * (K - 4)
            return [[up, middle, over_ball, *pad, ball], [up, over_ball, *pad, pre, ball]]
        return {4: [[up, over_ball, pre, ball], [up, middle, over_ball, ball]],
                3: [[up, over_ball, ball], [middle, over_ball, ball]],
                2: [[over_ball, ball]]}.get(K, [[ball]])

    # ------------------------------------------------------------------ EEDelta / JointDelta
    def _closed_loop(self, o: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Rise above the wall, cross at that height to above the ball, then the grasp's target."""
        box, hand, ball = self.wall(o), o[_HAND].astype(float), o[_BALL].astype(float)
        z_over = self.heights(box)[0]
        across = self.shape.gripper_half[1] + self.margin        # the hand's reach across, and the margin
        u = box.rotation[:2, 0]                                  # the wall's thickness axis
        if np.dot(ball[:2] - np.asarray(box.centre[:2]), u) < 0:
            u = -u                                               # pointing to the ball's side
        beyond = np.dot(hand[:2] - np.asarray(box.centre[:2]), u) - box.half_extents[0]
        if beyond >= across:
            return target                                        # past the wall: the grasp's approach
        if hand[2] < z_over - 0.005:
            return np.array([hand[0], hand[1], z_over + 0.005])  # up first
        return np.array([ball[0], ball[1], z_over + 0.005])      # over, at that height

    def _within_joint_step(self, o: np.ndarray, target: np.ndarray) -> np.ndarray:
        """A target that the grasp planner's JointDelta step reaches with every joint inside its
        step: the grasp planner clips each joint's change on its own, which turns the hand off
        its way where one joint needs more than a step (down from high over the wall); this
        shortens the Cartesian step instead, so the hand keeps its line."""
        mode: JointDelta = self.mode
        hand, q = o[_HAND].astype(float), o[:6].astype(float)
        d = target - hand
        n = float(np.abs(d).max())
        if n < 1e-9:
            return target
        step = d * min(1.0, JOINT_STEP_REACH / n)
        try:
            q_t = self.arm.ik_closest(top_down_pose(hand + step, 0.0), q)
        except UnreachablePose:
            return target
        ratio = float(np.abs(q_t - q).max()) / mode.max_step
        return target if ratio <= 1.0 else hand + step / ratio


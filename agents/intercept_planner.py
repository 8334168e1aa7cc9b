"""The reference planner of the ball intercept (no learning): the same IK and trajectory
planner as the grasp's, with the ball's path predicted by the task's roll model and the grasp
timed to it.

The hand waits for the ball: it stands over the ball's path, fingers open on either side of
it (the closing axis across the path, so the ball rolls into the gap between the pads and
under the palm), and closes when the ball will be between the pads.

* ViaPoint: pre-grasp over the catch point; then down to it and close, the segment's duration
  chosen so that the fingers close when the ball gets there (``variable_duration``); then up
  to the goal.
* ViaSequence: the one decision at reset: via-point 1, the pre-grasp and the catch point with
  segment durations that sum to the ball's arrival; the mode closes and lifts.
* EEDelta / JointDelta: a closed loop of small steps: over the path, down across it ahead of
  the ball, close when the ball is a closing time away, lift to the goal.

Like the grasp's planner it reads the observation alone (no memory), so it runs on the batched
observations of a VecEnv. :class:`MotionIgnoringPlanner` is the grasp's planner unchanged: it
goes to where the ball is at each decision.
"""

from __future__ import annotations

import math

import numpy as np

from arm6r_gym.agents.planner import (
    APPROACH_GAIN,
    JOINT_REACH,
    PRE_GRASP_HEIGHT,
    PlannerPolicy,
    _cylindrical_step,
)
from arm6r_gym.envs.actions import EEDelta, JointDelta, ViaPoint, ViaSequence
from arm6r_gym.envs.observation import SLICES
from arm6r_gym.envs.robot import top_down_pose
from arm6r_gym.envs.tasks.intercept import ROLL, RollModel
from arm6r_gym.kinematics import UnreachablePose

__all__ = ["APPROACH_TIME", "CATCH_RISE", "CLOSE_LEAD", "SEQUENCE_EARLY", "InterceptPlanner", "MotionIgnoringPlanner"]

_HAND, _BALL, _VEL, _REL = SLICES["hand"], SLICES["ball"], SLICES["ball_velocity"], SLICES["ball_from_hand"]
_HAND_X = SLICES["hand_x"]
_OPENING = SLICES["opening"].start
#: How long before the ball is between the pads the fingers are told to close (s): the time
#: they take to close from fully open onto the ball.
CLOSE_LEAD = 0.07
#: How much earlier (s) the one-shot ViaSequence plan closes the fingers than the roll model's
#: arrival says. Its decision comes at reset, some 2 s before the catch, so a rolling friction
#: other than the model's moves the ball's arrival by tens of milliseconds, and the catch is
#: lopsided: a late ball rolls into the closing fingers (caught up to ~150 ms late), an early
#: one has gone through the pads before they close (~65 ms early). Closing this much earlier
#: tolerates the same relative error of the rolling friction either way (x0.5 and x1.5 equally
#: often caught; scripts/intercept_friction.py has the window).
SEQUENCE_EARLY = 0.035
#: The ViaPoint move from wherever the hand is to the pre-grasp over the catch point (s).
APPROACH_TIME = 0.8
#: ViaPoint's hold after a motion, before the gripper acts (s): ViaPoint's default ``settle``.
_SETTLE = 0.1
#: How far (rad) the wrist joint q6 should stay from its stops at the catch.
_Q6_MARGIN = 0.35
#: How far (rad) the hand may still have to turn when it goes down across the path.
_DESCENT_TURN = 0.3
#: Room (m) kept beyond the fingers' reach when the hand goes down still turning.
_REACH_MARGIN = 0.03
#: Below this speed (m/s) the ball counts as still.
_STILL = 0.01
#: Nearer than this (m) to the goal's foot the ball's heading is its velocity's.
_ON_PATH = 0.01
#: How far above the ball's centre (m) the closed loops hold H while the ball rolls in. The palm
#: clears the top of a ball caught at its centre by 2 mm; under actuation latency the loop's
#: hand, which has come down fast, stands some millimetres low (the integral loop has wound
#: against the late commands) and its palm would stop the ball short of the pads.
CATCH_RISE = 0.006


class MotionIgnoringPlanner(PlannerPolicy):
    """The grasp's reference planner, which plans to where the ball is at each decision: the
    baseline that shows what ignoring the ball's motion costs."""


class InterceptPlanner(PlannerPolicy):
    """Predicts the rolling ball's path and times the grasp to it (see the module docstring)."""

    def __init__(self, env=None, *, action_mode=None, arm=None, ball_radius: float = 0.025,
                 roll: RollModel = ROLL, close_lead: float = CLOSE_LEAD, translation_first: bool | None = None):
        super().__init__(env, action_mode=action_mode, arm=arm, ball_radius=ball_radius)
        self.roll = getattr(self.task, "roll", roll) if self.task is not None else roll
        self.close_lead = close_lead
        #: JointDelta: the hand's step first, the turn from what the wrist's q6 step leaves
        #: (:meth:`_joint_step`); None: on for a family arm (a UR preset), off on the source's
        #: arm, whose published intercept figures and rollout fingerprint are the whole step's
        self.translation_first = (getattr(self.arm, "dh", None) is not None if translation_first is None
                                  else bool(translation_first))

    # ------------------------------------------------------------------ the path
    def _heading(self, o: np.ndarray, goal: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """The ball's unit heading on the floor (3,) and its speed along it (m/s). The task puts
        the goal above a point of the ball's straight path: a ball still short of it (ahead
        within 60° of the velocity, more than ``_ON_PATH`` away) heads for the goal's foot,
        which a noisy velocity reading (``obs_velocity_noise``) does not turn; past it, or
        without a goal, the velocity's own direction."""
        v = np.array([o[_VEL][0], o[_VEL][1], 0.0])
        speed = float(np.linalg.norm(v))
        if speed <= 1e-9:
            return np.zeros(3), 0.0
        heading = v / speed
        if goal is not None:
            to_goal = np.array([goal[0] - o[_BALL][0], goal[1] - o[_BALL][1], 0.0])
            d = float(np.linalg.norm(to_goal))
            if d > _ON_PATH and float(np.dot(to_goal, heading)) > 0.5 * d:
                heading = to_goal / d
                speed = max(float(np.dot(v, heading)), 0.0)
        return heading, speed

    def _velocity(self, o: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The ball's velocity on the floor (3,), along :meth:`_heading`'s heading."""
        heading, speed = self._heading(o, goal)
        return heading * speed

    def _yaw(self, o: np.ndarray, catch: np.ndarray, heading: np.ndarray) -> tuple[float, float]:
        """The hand's yaw at the catch point that puts the closing axis across the path (x_H
        along it), and the turn (rad) from the hand's yaw now that gets there with the wrist
        joint q6 moving inside its limits. Of the two yaws that do (the gripper is
        symmetric), the one that leaves q6 at least ``_Q6_MARGIN`` from its stops and turns
        less."""
        q = o[:6]
        lo, hi = self.arm.limits[5]
        best = None
        for yaw in (math.atan2(heading[1], heading[0]), math.atan2(-heading[1], -heading[0])):
            try:
                q_t = self.arm.ik_closest(top_down_pose(catch, yaw), q)
            except UnreachablePose:
                continue
            # yaw = q1 - q6 + const for a hand pointing down: the turn that q6 makes without a wrap
            turn = float((q_t[0] - q[0]) - (q_t[5] - q[5]))
            margin = min(q_t[5] - lo, hi - q_t[5])
            key = (margin < _Q6_MARGIN, abs(turn))
            if best is None or key < best[0]:
                best = (key, yaw, turn)
        if best is None:
            yaw = math.atan2(heading[1], heading[0])
            return yaw, 0.0
        return best[1], best[2]

    def _foot(self, o: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The catch point: the foot of the goal on the ball's path, on the floor."""
        heading, _ = self._heading(o, goal)
        ball = o[_BALL]
        ahead = float(np.dot(goal[:2] - ball[:2], heading[:2]))
        return np.array([*(ball[:2] + ahead * heading[:2]), self.ball_radius])

    # ------------------------------------------------------------------ acting
    def _act(self, o: np.ndarray, goal: np.ndarray) -> np.ndarray:
        heading, speed = self._heading(o, goal)
        lift = self._phase(o) == "lift"
        if lift and isinstance(self.mode, JointDelta):
            return self._joint_step(o, goal, 0.0, True)      # held: up to the goal, the hand's yaw kept
        if speed < _STILL or lift:
            return super()._act(o, goal)                     # held, or a ball at rest: the grasp's plan
        mode = self.mode
        if isinstance(mode, ViaSequence):
            return self._intercept_sequence(o, goal, heading)
        if isinstance(mode, ViaPoint):
            return self._intercept_via_point(o, goal, heading)
        if isinstance(mode, (EEDelta, JointDelta)):
            return self._intercept_steps(o, goal, heading)
        raise TypeError(f"no reference policy for action mode {type(mode).__name__}")

    def _via_point_action(self, target, yaw: float, close: bool, duration: float) -> np.ndarray:
        mode: ViaPoint = self.mode
        if mode.frame != "world" or mode.orientation != "top_down":
            raise ValueError("the intercept planner needs ViaPoint frame='world', orientation='top_down'")
        return mode.encode(target, yaw, close, duration)

    def _segment(self, seconds: float) -> float:
        """The ViaPoint duration for a segment of ``seconds``: clipped to the mode's range (its
        fixed duration without ``variable_duration``, which cannot time a grasp)."""
        mode: ViaPoint = self.mode
        if not mode.variable_duration:
            return mode.duration
        return float(np.clip(seconds, mode.DURATIONS.low, mode.DURATIONS.high))

    def _intercept_via_point(self, o, goal, heading) -> np.ndarray:
        mode: ViaPoint = self.mode
        ball, hand = o[_BALL], o[_HAND]
        catch = self._foot(o, goal)
        yaw, _ = self._yaw(o, catch, heading)
        pre = catch + np.array([0.0, 0.0, PRE_GRASP_HEIGHT])
        settle = getattr(mode, "settle", _SETTLE)
        hovering = (np.linalg.norm(hand[:2] - catch[:2]) < 0.015 and abs(hand[2] - pre[2]) < 0.02
                    and o[_OPENING] > 2 * self.ball_radius + 0.01)
        if hovering:
            arrival = self.roll.arrival(ball, self._velocity(o, goal), catch)
            down = arrival - self.close_lead - settle
            if down >= mode.DURATIONS.low or not mode.variable_duration:
                if down > mode.DURATIONS.high:                 # early: wait over the path
                    wait = min(mode.DURATIONS.high, down - settle - mode.DURATIONS.low)
                    return self._via_point_action(pre, yaw, False, max(wait, mode.DURATIONS.low))
                return self._via_point_action(catch, yaw, True, self._segment(down))
        return self._via_point_action(pre, yaw, False, self._segment(APPROACH_TIME))

    def _intercept_sequence(self, o, goal, heading) -> np.ndarray:
        mode: ViaSequence = self.mode
        ball, hand = o[_BALL], o[_HAND]
        catch = self._foot(o, goal)
        yaw, _ = self._yaw(o, catch, heading)
        # the one decision comes at reset, where the ball has just been set off (it slides first)
        arrival = self.roll.arrival(ball, self._velocity(o, goal), catch, placed=True)
        total = arrival - self.close_lead - SEQUENCE_EARLY - _SETTLE
        k = mode.n_points
        lo, hi = mode.DURATIONS.low, mode.DURATIONS.high
        pre = catch + np.array([0.0, 0.0, PRE_GRASP_HEIGHT])
        if k == 1:
            points, durations = [catch], [total]
        else:
            mid = 0.5 * (hand + pre)
            mid[2] = max(hand[2], pre[2])
            points = ([mid] + [pre] * (k - 2) + [catch])[:k]
            last = lo
            durations = [(total - last) / (k - 1)] * (k - 1) + [last]
        durations = np.clip(durations, lo, hi)
        return mode.encode(np.array(points), np.full(k, yaw), durations)

    def _intercept_steps(self, o, goal, heading) -> np.ndarray:
        """One control period of the closed loop: over the path, down across it, close when
        the ball is the closing time away from the pads, hold the hand on the catch point."""
        mode = self.mode
        ball, hand = o[_BALL], o[_HAND]
        catch = self._foot(o, goal) + np.array([0.0, 0.0, CATCH_RISE if isinstance(mode, EEDelta) else 0.0])
        _, turn = self._yaw(o, catch, heading)
        # down across the path once over the catch point: with the hand turned up to
        # _DESCENT_TURN off the path's normal the fingers clear the ball, and a ball farther
        # than the fingers reach cannot be touched however the hand is turned (so the hand may
        # go down while it still turns, and stays down once there)
        aligned = abs(turn) < _DESCENT_TURN
        far = np.linalg.norm(ball[:2] - hand[:2]) > self._finger_reach() + _REACH_MARGIN
        down = hand[2] < catch[2] + PRE_GRASP_HEIGHT - 0.02
        over = np.linalg.norm(hand[:2] - catch[:2]) < 0.01
        target = catch + np.array([0.0, 0.0, PRE_GRASP_HEIGHT])
        if over and (aligned or far or down):
            target = catch
        arrival = self.roll.arrival(ball, self._velocity(o, goal), hand)
        low = hand[2] < catch[2] + 0.01
        close = low and arrival <= self.close_lead + 0.5 * self._period()
        if isinstance(mode, EEDelta):
            step = np.clip(_cylindrical_step(hand, target, mode.max_step, APPROACH_GAIN) / mode.max_step, -1, 1)
            return np.array([*step, np.clip(turn / mode.max_yaw_step, -1, 1), 1.0 if close else -1.0],
                            dtype=np.float32)
        return self._joint_step(o, target, turn, close)

    def _finger_reach(self) -> float:
        """How far (m) from H, horizontally, an open finger reaches turned any way, plus the
        ball's radius: a ball centre farther away cannot touch a finger."""
        g = self.arm.gripper
        return math.hypot(g.max_opening / 2 + g.finger_thickness, g.finger_width / 2) + self.ball_radius

    def _period(self) -> float:
        """The control period (s): the task's simulator's, where the planner was built from an
        env, else the default 0.05 s."""
        sim = getattr(self.task, "sim", None)
        return float(getattr(sim, "control_period", 0.05))

    def _joint_step(self, o, target, turn: float, close: bool) -> np.ndarray:
        mode: JointDelta = self.mode
        q, hand = o[:6], o[_HAND]
        yaw_now = math.atan2(o[_HAND_X][1], o[_HAND_X][0])
        # half the way left, as EEDelta's loop: the catch point is a moving target met on time,
        # where JointDelta's slower-settling 0.35 of the grasp costs the timing (95.4% of 500
        # episodes instead of 98.7% of 150 in the fixed world)
        step = _cylindrical_step(hand, target, JOINT_REACH, APPROACH_GAIN)
        dq = np.zeros(6)
        turn = float(np.clip(turn, -0.1, 0.1))
        try:
            if self.translation_first and turn != 0.0:
                turn = self._turn_left_by_the_step(q, hand + step, yaw_now, turn, mode.max_step)
            q_t = self.arm.ik_closest(top_down_pose(hand + step, yaw_now + turn), q)
            dq = (q_t - q) / mode.max_step
            dq /= max(1.0, np.abs(dq).max())               # scaled as a whole: the direction kept
        except UnreachablePose:
            pass
        return np.array([*dq, 1.0 if close else -1.0], dtype=np.float32)

    def _turn_left_by_the_step(self, q, position, yaw_now: float, turn: float, max_step: float) -> float:
        """The part of ``turn`` (rad) the wrist's q6 can make inside its step beside the hand's
        step to ``position``. Pointing down, yaw = q1 − q6 + const (on the source's arm and a UR
        arm alike), so at a fixed hand position a turn moves q6 alone: the step that keeps the
        yaw needs some q6 change, and the turn gets what is left of q6's ``max_step``. Without
        this the step is scaled as a whole, so a hand that must turn by a right angle to put
        its closing axis across the ball's path crawls at the wrist's pace (a quarter of its
        reach per step) and comes over the catch point after a fast or near ball has passed
        it (seed 300050 of Arm6RBallInterceptJointDelta-v0, on either arm)."""
        q_keep = self.arm.ik_closest(top_down_pose(position, yaw_now), q)
        keep = float(q_keep[5] - q[5])                     # q6's change for the hand's step alone
        if abs(keep) >= max_step:
            return 0.0                                     # the step alone fills q6's budget
        # q6 then changes by keep − turn: keep it inside ±max_step
        return float(np.clip(turn, keep - max_step, keep + max_step))

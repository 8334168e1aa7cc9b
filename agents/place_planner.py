"""The reference planner of the ball-place task: the same IK and trajectory planner as the
environment, no learning. It grasps as :class:`~arm6r_gym.agents.planner.PlannerPolicy`
does, then lifts the ball to the carry height, carries it over the goal, and on the floor
lowers it and lets go (the hand then retreats upwards); an air goal is met holding the ball.

* ViaPoint: one phase per decision (pre-grasp, grasp, lift, carry, lower and open).
* ViaSequence (``place_points`` ≥ 2): the grasp's via-points, then over the goal at the carry
  height, the goal, and the release for a floor goal, in one decision.
* EEDelta / JointDelta: the same phases as a closed loop of small steps.

The phase is read from the observation and the goal alone (no memory), as the grasp's is: the
policy runs on batched observations and grasps again when the ball slips.
"""

from __future__ import annotations

import numpy as np

from arm6r_gym.agents.planner import PlannerPolicy, reference_via_points
from arm6r_gym.envs.actions import ViaPoint, ViaSequence
from arm6r_gym.envs.observation import SLICES
from arm6r_gym.envs.tasks.place import CARRY_HEIGHT, FLOOR_BAND

__all__ = ["PlacePlanner", "place_via_points"]

_HAND, _BALL, _REL = SLICES["hand"], SLICES["ball"], SLICES["ball_from_hand"]
_OPENING = SLICES["opening"].start
#: The ball is over its goal when this close to it horizontally (m).
OVER_GOAL = 0.01
#: Within this horizontal distance of a floor goal (m) the ball is put right without rising.
NEAR_GOAL = 0.03
#: Below this height above its resting height (m) a just-grasped ball rises straight up
#: before it moves sideways, so it does not drag over the floor.
LIFT_FIRST = 0.04
#: The ball is let go this far above the floor (m): it settles without a bounce.
RELEASE_CLEARANCE = 0.002
#: A ball released this close to its floor goal (m) is left there: the hand retreats.
PLACED = 0.015


def place_via_points(goal, ball_radius: float, n_points: int = 2):
    """The place leg of ViaSequence from the lift pose: over the goal at the carry height (or
    the goal's height, if higher), then the goal (a floor goal ``RELEASE_CLEARANCE`` above the
    floor), the extra points of ``n_points`` > 2 at the goal. Returns positions (M, 3) m,
    yaws (M,) rad, segment durations (M,) s and the release (True for a floor goal)."""
    goal = np.asarray(goal, dtype=float)
    floor = goal[2] <= ball_radius + FLOOR_BAND
    end = goal + [0.0, 0.0, RELEASE_CLEARANCE] if floor else goal
    over = np.array([goal[0], goal[1], max(ball_radius + CARRY_HEIGHT, goal[2])])
    pts = ([over] + [end] * (n_points - 1))[:n_points] if n_points > 1 else [end]
    durations = np.ones(len(pts))
    durations[0] = 1.5                                   # the long way over
    return np.array(pts), np.zeros(len(pts)), durations, bool(floor)


class PlacePlanner(PlannerPolicy):
    """Scripted reference policy of :class:`~arm6r_gym.envs.tasks.place.BallPlaceTask` in every
    action mode; SB3's ``predict`` signature (``PlannerPolicy(env)`` builds it)."""

    #: the goal of the observation being acted on (the grasp planner's hooks take none)
    goal: np.ndarray | None = None

    # ------------------------------------------------------------------ phases
    def place_phase(self, o: np.ndarray, goal: np.ndarray) -> str:
        """approach, descend, close (the grasp's), lift, carry, lower, release or retreat."""
        r = self.ball_radius
        ball, hand = o[_BALL], o[_HAND]
        floor = goal[2] <= r + FLOOR_BAND
        over = np.linalg.norm(ball[:2] - goal[:2])
        if self.holding(o):
            if floor and over < OVER_GOAL:
                low = ball[2] <= r + RELEASE_CLEARANCE + 0.004 or hand[2] <= r + 0.002
                return "release" if low else "lower"
            if ball[2] < r + LIFT_FIRST and over > 2 * OVER_GOAL:
                return "lift"
            return "carry"
        if floor and over < PLACED and ball[2] < r + 0.01:
            return "retreat"
        return super()._phase(o)

    def _place_target(self, o: np.ndarray, goal: np.ndarray, phase: str) -> tuple[np.ndarray, bool]:
        """The hand's target (m) and the gripper (close?) of a phase."""
        r = self.ball_radius
        ball, rel, hand = o[_BALL], o[_REL], o[_HAND]
        carry_z = r + CARRY_HEIGHT - rel[2]              # the hand's height with the ball at the carry height
        if phase == "lift":
            return np.array([hand[0], hand[1], carry_z]), True
        if phase == "carry":
            if goal[2] > r + FLOOR_BAND:
                return goal - rel, True
            # near the goal (the ball swung off it on the way down) the hand keeps its height
            z = carry_z if np.linalg.norm(ball[:2] - goal[:2]) > NEAR_GOAL else max(hand[2], r)
            return np.array([goal[0] - rel[0], goal[1] - rel[1], z]), True
        if phase in ("lower", "release"):
            z = max(goal[2] + RELEASE_CLEARANCE - rel[2], r)
            return np.array([goal[0] - rel[0], goal[1] - rel[1], z]), phase == "lower"
        if phase == "retreat":
            return np.array([hand[0], hand[1], r + CARRY_HEIGHT]), False
        return super()._target(o, goal)

    def _act(self, o: np.ndarray, goal: np.ndarray) -> np.ndarray:
        mode = self.mode
        if isinstance(mode, ViaSequence):
            return self._place_sequence(o, goal)
        self.goal = np.asarray(goal, dtype=float)
        if isinstance(mode, ViaPoint):
            phase = self.place_phase(o, goal)
            target, close = self._place_target(o, goal, phase)
            if phase == "descend":
                close = True                             # close as soon as the hand is at the ball
            elif phase in ("lower", "release"):
                close = False                            # the gripper opens once the ball is down
            return self._via_point(o, target, close)
        # EEDelta and JointDelta: the grasp's closed loops, on this class's phases and targets
        return super()._act(o, goal)

    # The grasp planner's hooks, which its closed loops call: the phase ("close" is the one in
    # which the hand stands still, as it must while the fingers open too) and the target.
    def _phase(self, o: np.ndarray) -> str:
        phase = self.place_phase(o, self.goal)
        return "close" if phase == "release" else phase

    def _target(self, o: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, bool]:
        return self._place_target(o, goal, self.place_phase(o, goal))

    def _place_sequence(self, o, goal) -> np.ndarray:
        mode: ViaSequence = self.mode
        if mode.place_points < 1:
            raise ValueError("the place planner needs ViaSequence(place_points >= 1), "
                             "e.g. action_mode_kwargs={'place_points': 2}")
        grasp = reference_via_points(o[_HAND], o[_BALL], mode.n_points)
        *place, release = place_via_points(goal, self.ball_radius, mode.place_points)
        return mode.encode(*grasp, *place, release=release)

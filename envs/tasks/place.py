"""The ball-place task: grasp the ball from the floor and bring it to a goal, on the floor or in
the air (Fetch's ``PickAndPlace`` rule: half the goals in the air). It owns the ball (as the
grasp does, :class:`~arm6r_gym.envs.tasks.grasp.BallSpec`) and a marker at the goal, seen in
renders and never touched by the physics.

Success is a function of (achieved goal, desired goal, info), so HER relabels: a goal whose
height is the ball's resting height is a floor goal, and there the ball must also be
released (no link of the arm touches it) and at rest, both read from ``info``; an air goal is
met by the ball within the threshold, held or not.
"""

from __future__ import annotations

import math

import numpy as np

from arm6r_gym import checks
from arm6r_gym.envs.observation import BALL_FIELDS
from arm6r_gym.envs.tasks import Task, first_unreachable, info_field, unreachable_error
from arm6r_gym.envs.tasks.grasp import BALL, PRE_GRASP_CLEARANCE, BallReadings, BallSpec, SpawnRegion

__all__ = ["CARRY_HEIGHT", "FLOOR_BAND", "MAX_AIR_HEIGHT", "BallPlaceTask"]

#: How high above its resting height the ball is carried between the start and the goal (m):
#: the grasp's lift, which :meth:`BallPlaceTask.check_reachable` proves over both regions.
CARRY_HEIGHT = 0.10
#: A goal at most this far above the ball's resting height (m) is a floor goal. Air goals
#: start higher (``air_height`` is refused below ``distance_threshold``), relabelled goals of
#: a ball in the hand just above the floor count as floor goals: both sides of the rule read
#: only the goal's height, so it holds for any goal HER substitutes.
FLOOR_BAND = 0.02
#: The highest an air goal may lie above the ball's resting height (m): the hand holds the
#: ball at its centre, and the via-point modes' workspace box (and EEDelta's) ends at 0.30 m.
MAX_AIR_HEIGHT = 0.25
#: How many floor goals are drawn at most before one lies far enough from the start; the
#: region is checked at make time to leave a tenth of its area free of every start, so a
#: reset needing more is a bug, not bad luck.
MAX_DRAWS = 200
#: Fraction of the goal region (over a grid) that must lie ``floor_min_distance`` from every
#: spawn point.
MIN_FREE_FRACTION = 0.10
#: The goal marker: smaller than the ball, so a ball at its goal covers it.
MARKER_RADIUS = 0.015
MARKER_COLOR = (0.1, 0.75, 0.25, 1.0)


def _check_region(name: str, region) -> SpawnRegion:
    """A :class:`SpawnRegion` with 0 < r_min ≤ r_max ≤ 2 m and −π ≤ azimuth_min ≤ azimuth_max ≤ π."""
    if not isinstance(region, SpawnRegion):
        raise TypeError(f"{name} must be a SpawnRegion(r_min, r_max, azimuth_min, azimuth_max), "
                        f"got {type(region).__name__}")
    r_min = checks.number(f"{name}.r_min", region.r_min, low=0, high=2.0, low_open=True, unit=" m")
    checks.number(f"{name}.r_max", region.r_max, low=r_min, high=2.0, unit=" m")
    a_min = checks.number(f"{name}.azimuth_min", region.azimuth_min, low=-math.pi, high=math.pi, unit=" rad")
    checks.number(f"{name}.azimuth_max", region.azimuth_max, low=a_min, high=math.pi, unit=" rad")
    return region


class BallPlaceTask(BallReadings, Task):
    """Bring the ball from where it lies to a goal drawn in ``goal_region``.

    Goals: with probability ``goal_in_air_probability`` in the air, the ball's centre
    ``air_height`` (low, high) m above its resting height, uniform; else on the floor (the
    ball resting there), at least ``floor_min_distance`` m from the ball's start (drawn again
    until it is). Both kinds are uniform in area over ``goal_region`` (default: the spawn
    sector, 0.45-0.55 m from the base, ±45°).

    Success (``info["is_success"]``, :meth:`is_success`): the ball within
    ``distance_threshold`` m of the goal; for a floor goal (height at most
    :data:`FLOOR_BAND` above the resting height) also released (``ball_touched`` False: no
    link of the arm touches it) and at rest (``ball_speed`` ≤ ``rest_speed`` m/s). Rewards
    (vectorised :meth:`compute_reward`, so HER can relabel):

    * sparse: ``−1`` until success, ``0`` on it;
    * dense: ``−d`` with ``d = ‖ball − goal‖``, and until success also
      ``− place_weight − hand_weight · ‖hand − ball‖ − hold_weight · (1 − held)``
      (the grasp's shaping, ``held`` as there); on success only ``−d``. Every term is ≤ 0
      and success lifts the reward by at least ``place_weight``;
    * both subtract ``ik_penalty`` when ``info["ik_failed"]``.

    ``sim`` None makes a task without a world (its rewards and success only).
    """

    obs_fields = BALL_FIELDS
    info_keys = ("hand_ball_distance", "ball_held", "ball_touched", "ball_speed")

    def __init__(self, sim=None, reward_type: str = "sparse", ik_penalty: float = 0.1,
                 distance_threshold: float = 0.03, goal_in_air_probability: float = 0.5,
                 air_height: tuple[float, float] = (0.05, 0.25), floor_min_distance: float = 0.10,
                 rest_speed: float = 0.01, hand_weight: float = 0.5, hold_weight: float = 0.25,
                 place_weight: float = 0.25, spawn: SpawnRegion | None = None,
                 goal_region: SpawnRegion | None = None, ball: BallSpec = BALL):
        super().__init__(sim, reward_type=reward_type, ik_penalty=ik_penalty, distance_threshold=distance_threshold)
        thr = self.distance_threshold
        self.goal_in_air_probability = checks.number("goal_in_air_probability", goal_in_air_probability,
                                                     low=0, high=1)
        if not isinstance(air_height, (tuple, list)) or len(air_height) != 2:
            raise TypeError(f"air_height must be (low, high) in m, got {air_height!r}")
        # an air goal lower than the threshold would be met by the ball lying under it; one
        # higher than MAX_AIR_HEIGHT would put the hand above the via-point modes' workspace box
        low = checks.number("air_height[0]", air_height[0], low=max(thr, FLOOR_BAND), high=MAX_AIR_HEIGHT,
                            low_open=True, unit=" m (above distance_threshold and the floor band)")
        high = checks.number("air_height[1]", air_height[1], low=low, high=MAX_AIR_HEIGHT,
                             unit=" m (at least air_height[0])")
        self.air_height = (low, high)
        self.floor_min_distance = checks.number("floor_min_distance", floor_min_distance, low=thr, high=1.0,
                                                low_open=True, unit=" m (above distance_threshold)")
        self.rest_speed = checks.number("rest_speed", rest_speed, low=0, high=1.0, low_open=True, unit=" m/s")
        self.hand_weight = checks.number("hand_weight", hand_weight, low=0)
        self.hold_weight = checks.number("hold_weight", hold_weight, low=0)
        self.place_weight = checks.number("place_weight", place_weight, low=0)
        if not isinstance(ball, BallSpec):
            raise TypeError(f"ball must be a BallSpec, got {type(ball).__name__}")
        self.ball_spec = ball
        self.ball_radius = checks.number("ball.radius", ball.radius, low=0, high=0.2, low_open=True, unit=" m")
        self.spawn = _check_region("spawn", spawn or SpawnRegion())
        self.goal_region = _check_region("goal_region", goal_region or SpawnRegion())
        self._check_floor_goals_possible()
        self.ball_start = np.zeros(3)
        self.goal_in_air = False
        #: the ball's and the goal marker's body ids (None without a world)
        self.ball = ball.build(sim) if sim is not None else None
        self.marker = None if sim is None else sim.scene.add_sphere(
            MARKER_RADIUS, 0.0, (0.5, 0.0, ball.radius), MARKER_COLOR, collision=False)

    # ------------------------------------------------------------------ make time
    def _check_floor_goals_possible(self) -> None:
        """Every spawn point leaves a tenth of the goal region ``floor_min_distance`` away, so
        the floor goal's rejection sampling ends within :data:`MAX_DRAWS` draws."""
        if self.goal_in_air_probability >= 1.0:
            return
        starts = self.spawn.grid(9, 9, 0.0)[:, :2]
        goals = self.goal_region.grid(15, 15, 0.0)[:, :2]
        far = np.linalg.norm(starts[:, None, :] - goals[None, :, :], axis=-1) >= self.floor_min_distance
        worst = int(np.argmin(far.mean(axis=1)))
        if far[worst].mean() < MIN_FREE_FRACTION:
            p = starts[worst]
            raise ValueError(
                f"floor_min_distance {self.floor_min_distance:g} m leaves {100 * far[worst].mean():.0f}% of the "
                f"goal_region free of a ball starting at ({p[0]:.3f}, {p[1]:.3f}) m (at least "
                f"{100 * MIN_FREE_FRACTION:.0f}% needed): give a smaller floor_min_distance or a wider goal_region")

    def check_reachable(self, arm) -> None:
        """Top-down poses (three yaws) with IK solutions within the arm's joint limits over a
        grid of each region: on the spawn region the grasp, pre-grasp and lift poses; on the
        goal region the hand holding the ball at every floor goal, at the lowest, middle and
        highest air goal, and at the carry height above them (the way in and out)."""
        r = self.ball_radius
        lo, hi = self.air_height
        asked = [("spawn region", self.spawn, r, "grasp"),
                   ("spawn region", self.spawn, r + PRE_GRASP_CLEARANCE, "pre-grasp"),
                   ("spawn region", self.spawn, r + CARRY_HEIGHT, "lift")]
        if self.goal_in_air_probability < 1.0:
            asked.append(("goal region", self.goal_region, r, "floor goal"))
        asked.append(("goal region", self.goal_region, r + CARRY_HEIGHT, "carry"))
        if self.goal_in_air_probability > 0.0:
            asked += [("goal region", self.goal_region, r + h, "air goal") for h in (lo, 0.5 * (lo + hi), hi)]
        option = {"spawn region": "spawn", "goal region": "goal_region"}
        for region_name, region, z, what in asked:
            points = region.grid(9, 9, z)
            found = first_unreachable(arm, points, (-np.pi, 0.0, np.pi / 2))
            if found:
                raise unreachable_error(what, region_name, found, len(points), option[region_name],
                                        " (or lower air_height)" if what == "air goal" else "")

    # ------------------------------------------------------------------ episode
    def reset(self, rng: np.random.Generator) -> None:
        """Draw the ball's start on the floor and a goal (air or floor), place both."""
        r = self.ball_radius
        self.ball_start = self.spawn.sample(rng, r)
        self.goal_in_air = bool(rng.uniform() < self.goal_in_air_probability)
        if self.goal_in_air:
            goal = self.goal_region.sample(rng, r)
            goal[2] = r + rng.uniform(*self.air_height)
        else:
            for _ in range(MAX_DRAWS):
                goal = self.goal_region.sample(rng, r)
                if math.dist(goal[:2], self.ball_start[:2]) >= self.floor_min_distance:
                    break
            else:
                raise RuntimeError(f"no floor goal {self.floor_min_distance:g} m from the start in {MAX_DRAWS} draws")
        self.goal = goal
        if self.sim is not None:
            self.sim.scene.place(self.ball, self.ball_start)
            self.sim.scene.place(self.marker, self.goal)

    def ball_touched(self) -> bool:
        """Some link of the arm (a finger or any other) touches the ball."""
        return len(self.sim.scene.arm_contacts(self.ball)) > 0

    def step_info(self, readings: dict[str, np.ndarray], info: dict) -> None:
        info["hand_ball_distance"] = math.hypot(*readings["ball_from_hand"].tolist())
        info["ball_held"] = self.ball_held()
        info["ball_touched"] = self.ball_touched()
        info["ball_speed"] = math.hypot(*readings["ball_velocity"].tolist())
        info["ball_lift"] = float(readings["ball"][2]) - float(self.ball_start[2])

    # ------------------------------------------------------------------ success and reward
    def floor_goal(self, desired_goal) -> np.ndarray:
        """(...,) bool: the goal is on the floor (its height within :data:`FLOOR_BAND` of the
        ball's resting height)."""
        return np.asarray(desired_goal, dtype=float)[..., 2] <= self.ball_radius + FLOOR_BAND

    def goal_distance(self, achieved_goal, desired_goal) -> np.ndarray:
        """(...,) ‖achieved − desired‖ over the last axis, m: :func:`numpy.linalg.norm` for one
        transition as for a batch (the place task's rewards have been NumPy's since v0)."""
        return np.linalg.norm(np.asarray(achieved_goal, dtype=float) - np.asarray(desired_goal, dtype=float), axis=-1)

    def is_success(self, achieved_goal, desired_goal, info=None) -> np.ndarray:
        """(...,) bool: the ball within the threshold of the goal and, for a floor goal,
        released and at rest (read from ``info``: a dict or an array of them; None reads as
        released and at rest)."""
        return self._success(self.goal_distance(achieved_goal, desired_goal), desired_goal, info)

    def _success(self, d, desired_goal, info) -> np.ndarray:
        near = d <= self.distance_threshold
        if info is None:
            return near
        placed = ((info_field(info, "ball_touched", d.shape) == 0.0)
                  & (info_field(info, "ball_speed", d.shape) <= self.rest_speed))
        return near & (~self.floor_goal(desired_goal) | placed)

    def compute_reward(self, achieved_goal, desired_goal, info) -> np.ndarray:
        """Reward for a batch (or one) of transitions; ``info`` a dict or an array of dicts,
        which the floor goals' success and the dense terms read."""
        d = self.goal_distance(achieved_goal, desired_goal)
        success = self._success(d, desired_goal, {} if info is None else info)
        if self.reward_type == "sparse":
            reward = -(~success).astype(np.float64)           # −0.0 on success, as since v0
        else:
            reward = self.dense_terms(d, lambda key: info_field(info, key, d.shape), success)
        return reward - self.ik_penalty * info_field(info, "ik_failed", d.shape)

    def dense_terms(self, d, info_field, success=None):
        """The dense reward before the IK penalty; ``success`` (same shape as ``d``) defaults
        to the distance alone (an air goal's rule)."""
        success = np.asarray(d <= self.distance_threshold if success is None else success, dtype=float)
        shaping = (self.place_weight + self.hand_weight * info_field("hand_ball_distance")
                   + self.hold_weight * (1.0 - info_field("ball_held")))
        return -d - (1.0 - success) * shaping

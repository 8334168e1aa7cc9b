"""The ball-over-wall task: the ball grasp and lift of :class:`~arm6r_gym.envs.tasks.grasp.BallGraspTask`
with a fixed wall between the hand's home and the ball, which the arm must pass over. The task
owns the wall as it owns the ball: it builds it, places it at every reset, reports its pose and
size in the observation and meters the arm's contacts with it after every physics step.

A PyBullet shape keeps the size it was built with, so the wall is built once per thickness
level (``thickness_levels`` boxes from ``thickness[0]`` to ``thickness[1]``, all
``height[1]`` tall) and each reset draws one of them and stands it in the floor so that
``height`` of it shows; the others wait out of reach under the floor. What the observation,
the contacts and the geometry call the wall is the part above the floor.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from arm6r_gym import checks
from arm6r_gym.envs.geometry import FINGER_TIP_BEYOND_H, ArmShape, Box, segment_box_distance
from arm6r_gym.envs.observation import BALL_FIELDS, ObsField
from arm6r_gym.envs.robot import HOME_HAND_POSITION, home_joints, top_down_pose
from arm6r_gym.envs.tasks import info_field
from arm6r_gym.envs.tasks.grasp import BALL, BallGraspTask, BallSpec, SpawnRegion
from arm6r_gym.kinematics import UnreachablePose

__all__ = ["ARM_DRAWS", "ARM_MARGIN", "MAX_WALL_HEIGHT", "OVER_WALL_MARGIN", "WALL_FIELDS", "ArmAtBall",
           "BallOverWallTask", "WallPose"]

#: The tallest wall an option may ask for (m): the via-point and EEDelta modes' workspace
#: ends 0.30 m above the floor, and a hand over the wall keeps its finger tips (which reach
#: below H) and :data:`OVER_WALL_MARGIN` above it.
MAX_WALL_HEIGHT = 0.25
#: Clearance (m) between the finger tips and the wall's top that the make-time check asks a
#: hand over the tallest wall to have, within the joint limits.
OVER_WALL_MARGIN = 0.02
#: How many balls are drawn at most before one leaves room for the wall; make time checks
#: that a tenth of the spawn region does, so a reset needing more is a bug, not bad luck.
MAX_DRAWS = 200
MIN_ROOM_FRACTION = 0.10
#: Wall positions drawn for one ball that come within :data:`ARM_MARGIN` of the arm at the
#: ball before the ball is drawn again (the source's arm meets none; a UR arm's forearm cuts
#: the walls close to a ball on one side of it).
ARM_DRAWS = 20
#: Clearance (m) the arm at the grasp and lift poses keeps from a drawn wall: PyBullet reports
#: a contact a few millimetres before the shapes meet, and the reference policy keeps this
#: margin on its way too (:class:`~arm6r_gym.agents.wall_planner.OverWallPlanner`). The source's
#: arm keeps at least 0.039 m at every wall the default options draw (20,000 draws), so its
#: draws never see this check.
ARM_MARGIN = 0.02
#: Room (m) along the home-to-ball line beyond the two clearances and the thickest wall, so
#: the wall's position along the line is drawn from a range, not forced.
POSITION_RANGE = 0.02
#: Where the wall boxes not drawn this episode wait (m): under the floor, out of every reach.
PARKED = (0.0, 0.0, -5.0)
WALL_COLOR = (0.55, 0.5, 0.45, 1.0)

#: The wall's rows of the observation table, after the ball's.
WALL_FIELDS: tuple[ObsField, ...] = (
    ObsField("wall", 3, 10.0, "wall centre (of its part above the floor), m", noise="position"),
    ObsField("wall_half_extents", 3, 1.0,
             "wall half thickness (along the home-to-ball line), half width, half height, m"),
    ObsField("wall_yaw", 1, np.pi / 2 + 0.01, "angle of the wall's thickness axis from x, rad, in [-π/2, π/2)"),
)


class WallPose:
    """One episode's wall: centre (3,) m, half extents (3,) m along its own axes (thickness,
    width, height), yaw rad, and which of the built boxes it is (``level``)."""

    __slots__ = ("centre", "half_extents", "yaw", "level")

    def __init__(self, centre, half_extents, yaw: float, level: int):
        self.centre = np.asarray(centre, dtype=float)
        self.half_extents = np.asarray(half_extents, dtype=float)
        self.yaw = float(yaw)
        self.level = int(level)

    def box(self) -> Box:
        return Box(tuple(self.centre), tuple(self.half_extents), self.yaw)


class ArmAtBall:
    """An arm's postures at a ball, for the wall's draw: the joints (closest to the home
    joints) of the top-down hand (yaw 0) at the ball and ``lift_height`` m above it, and the
    arm's shape (:class:`~arm6r_gym.envs.geometry.ArmShape`) to measure them against a wall."""

    def __init__(self, arm, lift_height: float):
        self.arm = arm
        self.lift_height = float(lift_height)
        self.shape = ArmShape(arm)
        self.q_home = home_joints(arm)

    def postures(self, ball: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The arm at the grasp and the lift of ``ball`` as :meth:`ArmShape.segments` gives it
        (starts, ends, radii); a pose without an IK solution is left out (the grasp's own
        make-time check covers reachability), None when both are."""
        q = []
        for dz in (0.0, self.lift_height):
            try:
                q.append(self.arm.ik_closest(top_down_pose(ball + [0.0, 0.0, dz], 0.0), self.q_home))
            except UnreachablePose:
                continue
        if not q:
            return None
        a, b, radii = self.shape.segments(np.array(q))
        return a.reshape(-1, 3), b.reshape(-1, 3), np.tile(radii, len(q))

    def clear(self, postures: tuple[np.ndarray, np.ndarray, np.ndarray] | None, box: Box) -> bool:
        """Whether every posture of :meth:`postures` keeps :data:`ARM_MARGIN` m from the box."""
        if postures is None:
            return True
        a, b, radii = postures
        return bool((segment_box_distance(a, b, box) - radii).min() >= ARM_MARGIN)

def _pair(name: str, value, low: float, high: float) -> tuple[float, float]:
    """(a, b) numbers with low ≤ a ≤ b ≤ high (m)."""
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise TypeError(f"{name} must be (low, high) in m, got {value!r}")
    a = checks.number(f"{name}[0]", value[0], low=low, high=high, unit=" m")
    b = checks.number(f"{name}[1]", value[1], low=a, high=high, unit=f" m (at least {name}[0])")
    return a, b


def _wrap_half_turn(angle: float) -> float:
    """An angle in [-π/2, π/2): a box's yaw, which half a turn leaves unchanged."""
    return (angle + math.pi / 2) % math.pi - math.pi / 2


class BallOverWallTask(BallGraspTask):
    """Grasp the ball and lift it ``lift_height`` m (as :class:`BallGraspTask`), past a fixed
    wall that stands between the hand's home position and the ball.

    The wall, at every reset: ``height`` (low, high) m tall, uniform; thickness one of
    ``thickness_levels`` values spread evenly over ``thickness`` (low, high) m; ``width`` m
    wide; its thickness axis along the line from the home hand position to the ball (seen
    from above), its centre on that line (uniform over the stretch that keeps it
    ``home_clearance`` m from the home hand and ``ball_clearance`` m from the ball's centre,
    horizontally) and up to ``lateral_offset`` m beside it, along the wall; drawn again until
    it keeps ``base_clearance`` m from the base's axis and clear of the arm grasping the ball
    and lifting it (below). The ball is drawn as the grasp draws it (``spawn``), again until
    the home hand is far enough from it for the wall to fit, and again when
    :data:`ARM_DRAWS` wall positions for it came too close to the arm.

    The arm's clearance: an env checks the task against its arm at make time
    (:meth:`check_reachable`), and from then on a wall position is drawn again while the arm
    at the top-down grasp or lift pose of the ball (the solution closest to the home joints)
    would come within :data:`ARM_MARGIN` of it: no policy could succeed there. The source's
    arm reaches the ball from above with its wrist high over it and keeps 0.039 m or more
    from every wall the default options draw (its draws are those of a task without the
    check); a UR arm's forearm comes down to its wrist
    0.14-0.16 m above the hand, offset to one side of the ball, and would cut a wall standing
    close to the ball on that side (docs/environments/ball-over-wall.md#on-other-arms).

    Contacts: after every physics step the simulator reads the contact points between the arm
    (any link, the fingers included) and the wall; ``info`` reports, for the step,
    ``wall_contacts`` (physics steps with a contact), ``wall_first_link`` (PyBullet's link
    index of the arm in the first contact, −1 the base, −2 none) and ``wall_impulse`` (Σ normal
    force · Δt, N·s), and ``wall_touched``: any contact since the reset.

    Success: the ball within ``distance_threshold`` m of the goal and the wall never touched in
    the episode (``info["wall_touched"]`` False). Rewards (vectorised :meth:`compute_reward`,
    reading ``wall_touched`` and ``wall_contacts`` from ``info``, so HER relabels):

    * sparse: ``−1`` until success, ``0`` on it;
    * dense: the grasp's ``−d − hand_weight · ‖hand − ball‖ − hold_weight · (1 − held)``, less
      ``contact_weight`` on a step with a wall contact;
    * both subtract ``ik_penalty`` when ``info["ik_failed"]``.

    ``sim`` None makes a task without a world (its rewards and success only).
    """

    obs_fields = BALL_FIELDS + WALL_FIELDS
    info_keys = ("hand_ball_distance", "ball_held", "wall_contacts", "wall_touched")

    def __init__(self, sim=None, reward_type: str = "sparse", ik_penalty: float = 0.1,
                 distance_threshold: float = 0.03, lift_height: float = 0.10, hand_weight: float = 0.5,
                 hold_weight: float = 0.25, spawn: SpawnRegion | None = None, ball: BallSpec = BALL,
                 height: tuple[float, float] = (0.10, 0.25), thickness: tuple[float, float] = (0.02, 0.05),
                 thickness_levels: int = 4, width: float = 0.30, lateral_offset: float = 0.05,
                 home_clearance: float = 0.09, ball_clearance: float = 0.09, base_clearance: float = 0.10,
                 contact_weight: float = 0.5):
        # every option is checked before the world is touched (the grasp's constructor builds the ball)
        self.height = _pair("height", height, 0.01, MAX_WALL_HEIGHT)
        self.thickness = _pair("thickness", thickness, 0.005, 0.10)
        self.thickness_levels = checks.integer("thickness_levels", thickness_levels, 1, 8)
        self.width = checks.number("width", width, low=0.05, high=1.0, unit=" m")
        self.lateral_offset = checks.number("lateral_offset", lateral_offset, low=0.0, high=self.width / 2,
                                            unit=" m (at most half the width)")
        # the open gripper reaches 0.05 m across its closing direction from H: a clearance
        # below 0.06 m would let the wall stand inside the hand at home or at the grasp
        self.home_clearance = checks.number("home_clearance", home_clearance, low=0.06, high=0.30, unit=" m")
        self.ball_clearance = checks.number("ball_clearance", ball_clearance, low=0.06, high=0.30, unit=" m")
        self.base_clearance = checks.number("base_clearance", base_clearance, low=0.05, high=0.40, unit=" m")
        self.contact_weight = checks.number("contact_weight", contact_weight, low=0)
        super().__init__(sim, reward_type=reward_type, ik_penalty=ik_penalty, distance_threshold=distance_threshold,
                         lift_height=lift_height, hand_weight=hand_weight, hold_weight=hold_weight, spawn=spawn,
                         ball=ball)
        #: the thickness of each built wall box, m
        self.levels = np.unique(np.linspace(self.thickness[0], self.thickness[1], self.thickness_levels))
        #: the shortest horizontal distance from the home hand to the ball that leaves room for the wall
        self.min_ball_distance = self.home_clearance + self.ball_clearance + float(self.levels[-1]) + POSITION_RANGE
        self.home = np.asarray(HOME_HAND_POSITION, dtype=float)
        self.wall = WallPose((0.5, 0.0, self.height[1] / 2),
                             (self.levels[0] / 2, self.width / 2, self.height[1] / 2), 0.0, 0)
        self.touched = False
        #: the arm's postures at the ball, set by :meth:`check_reachable` (None: no arm check)
        self.arm_at_ball: ArmAtBall | None = None
        self.walls: list[int] = []
        #: the arm's contacts with this episode's wall (the parked boxes are out of reach)
        self.meter: Any = None
        if sim is not None:
            full = self.height[1]
            for t in self.levels:
                self.walls.append(sim.scene.add_box((t / 2, self.width / 2, full / 2), PARKED, WALL_COLOR))
            self.meter = sim.watch_contacts(self.walls[0])
        self.check_room()

    # ------------------------------------------------------------------ make time
    def check_room(self) -> None:
        """A tenth of the spawn region (over a grid) lies far enough from the home hand for the
        wall to fit between them, so drawing the ball again ends within :data:`MAX_DRAWS`."""
        points = self.spawn.grid(15, 15, self.ball_radius)
        room = np.hypot(*(points[:, :2] - self.home[:2]).T) >= self.min_ball_distance
        if room.mean() < MIN_ROOM_FRACTION:
            raise ValueError(
                f"only {100 * room.mean():.0f}% of the spawn region lies {self.min_ball_distance:.3f} m from the home "
                f"hand at {tuple(self.home)} m (home_clearance + ball_clearance + the thickest wall + "
                f"{POSITION_RANGE} m), at least {100 * MIN_ROOM_FRACTION:.0f}% needed for the wall to fit: give "
                "smaller clearances or thickness, or a spawn region farther from home")

    def check_reachable(self, arm) -> None:
        """The grasp's poses over the spawn region (:meth:`BallGraspTask.check_reachable`), and
        over the balls the wall leaves room for: a top-down hand above the tallest wall (finger
        tips :data:`OVER_WALL_MARGIN` over it) along the way from home to the ball within the
        joint limits; 64 draws of the task that find walls clear of the arm at the grasp and lift
        poses (:class:`ArmAtBall`, kept for every later draw), and the arm at home clear of them."""
        super().check_reachable(arm)
        tip = FINGER_TIP_BEYOND_H * arm.gripper.finger_length
        z_over = self.height[1] + tip + OVER_WALL_MARGIN
        points = self.spawn.grid(9, 9, self.ball_radius)
        points = points[np.hypot(*(points[:, :2] - self.home[:2]).T) >= self.min_ball_distance]
        for s in (0.0, 0.25, 0.5, 0.75, 1.0):
            way = (1.0 - s) * self.home[:2] + s * points[:, :2]
            T = arm.pose(way[:, 0], way[:, 1], np.full(len(way), z_over), np.pi, 0.0, 0.0)
            _, valid = arm.ik_batch(T)
            missing = np.flatnonzero(~valid.any(axis=1))
            if missing.size:
                p = way[missing[0]]
                raise ValueError(
                    f"the hand over the tallest wall, at ({p[0]:.3f}, {p[1]:.3f}, {z_over:.3f}) m pointing down "
                    f"(height[1] {self.height[1]:g} m + the finger tips' reach + {OVER_WALL_MARGIN} m), has no IK "
                    f"solution within the joint limits ({missing.size} of {len(way)} points fail): give a lower "
                    "height or a spawn region nearer home")
        at_ball = ArmAtBall(arm, self.lift_height)
        rng = np.random.default_rng(0)
        walls = []
        for _ in range(64):
            try:
                ball, wall = self.draw(rng, at_ball)
            except RuntimeError as err:
                raise ValueError(f"{err}: give a larger ball_clearance, a narrower width, or a spawn region "
                                 "farther from home") from None
            walls.append(wall)
        for wall in walls:
            box = wall.box()
            if at_ball.shape.clearance(at_ball.q_home, box) <= 0.0:
                raise ValueError(
                    f"a wall at {np.round(wall.centre, 3).tolist()} m (half extents "
                    f"{np.round(wall.half_extents, 3).tolist()} m) touches the arm at home: give a larger "
                    "home_clearance or a narrower width")
        self.arm_at_ball = at_ball

    # ------------------------------------------------------------------ episode
    def draw(self, rng: np.random.Generator, at_ball: ArmAtBall | None = None) -> tuple[np.ndarray, WallPose]:
        """A ball position and a wall (no world touched): the ball as the grasp draws it, again
        until the wall fits; then the wall (class docstring), clear of the arm at the ball
        (``at_ball``, by default :attr:`arm_at_ball`; None: no such check)."""
        at_ball = self.arm_at_ball if at_ball is None else at_ball
        home = self.home[:2]
        for _ in range(MAX_DRAWS):
            for _ in range(MAX_DRAWS):
                ball = self.spawn.sample(rng, self.ball_radius)
                gap = math.dist(ball[:2], home)
                if gap >= self.min_ball_distance:
                    break
            else:
                raise RuntimeError(f"no ball {self.min_ball_distance:.3f} m from the home hand in {MAX_DRAWS} draws")
            along = (ball[:2] - home) / gap
            across = np.array([-along[1], along[0]])
            level = int(rng.integers(len(self.levels)))
            t = float(self.levels[level])
            h = float(rng.uniform(*self.height))
            postures = None if at_ball is None else at_ball.postures(ball)
            met = 0                                # positions that met the arm at the ball
            for _ in range(MAX_DRAWS):
                if met >= ARM_DRAWS:
                    break                          # a ball whose wall would meet the arm: another ball
                s = rng.uniform(self.home_clearance + t / 2, gap - self.ball_clearance - t / 2)
                offset = rng.uniform(-self.lateral_offset, self.lateral_offset)
                centre = home + s * along + offset * across
                # the footprint's nearest point to the base's axis, in the wall's frame
                local = np.array([-centre @ along, -centre @ across])
                outside = np.maximum(np.abs(local) - [t / 2, self.width / 2], 0.0)
                if math.hypot(*outside) < self.base_clearance:
                    continue
                yaw = _wrap_half_turn(math.atan2(along[1], along[0]))
                wall = WallPose((centre[0], centre[1], h / 2), (t / 2, self.width / 2, h / 2), yaw, level)
                if at_ball is None or at_ball.clear(postures, wall.box()):
                    return ball, wall
                met += 1
            if at_ball is None:
                raise RuntimeError(f"no wall position {self.base_clearance:g} m from the base in {MAX_DRAWS} draws")
        raise RuntimeError(f"no wall position clear of the arm grasping the ball in {MAX_DRAWS} balls of "
                           f"{MAX_DRAWS} draws each")

    def reset(self, rng: np.random.Generator) -> None:
        """Draw the ball and the wall (:meth:`draw`), place both, set the goal above the ball and
        start the contact count of the episode."""
        self.ball_start, self.wall = self.draw(rng)
        self.goal = self.ball_start + np.array([0.0, 0.0, self.lift_height])
        self.touched = False
        if self.sim is not None:
            scene = self.sim.scene
            scene.place(self.ball, self.ball_start)
            w = self.wall
            # the box is height[1] tall: it stands in the floor with its top at the wall's height
            sunk = (w.centre[0], w.centre[1], 2.0 * w.half_extents[2] - self.height[1] / 2)
            quaternion = (0.0, 0.0, math.sin(w.yaw / 2), math.cos(w.yaw / 2))
            for i, body in enumerate(self.walls):
                if i == w.level:
                    scene.place(body, sunk, orientation=quaternion)
                else:
                    scene.place(body, PARKED)
            self.meter.body = self.walls[w.level]
            self.meter.reset()

    @property
    def wall_body(self) -> int | None:
        """The body id of this episode's wall (None without a world)."""
        return self.walls[self.wall.level] if self.walls else None

    def observe(self, hand_pose: np.ndarray) -> dict[str, np.ndarray]:
        parts = super().observe(hand_pose)
        w = self.wall
        parts.update(wall=w.centre, wall_half_extents=w.half_extents, wall_yaw=np.array([w.yaw]))
        return parts

    def step_info(self, readings: dict[str, np.ndarray], info: dict) -> None:
        super().step_info(readings, info)
        meter = self.meter
        info["wall_contacts"] = meter.steps
        info["wall_first_link"] = -2 if meter.first_link is None else meter.first_link
        info["wall_impulse"] = meter.impulse
        self.touched = self.touched or meter.steps > 0
        info["wall_touched"] = self.touched
        meter.reset()                               # the next step's window starts now

    # ------------------------------------------------------------------ success and reward
    def is_success(self, achieved_goal, desired_goal, info=None) -> np.ndarray:
        """(...,) bool: the ball within the threshold of the goal and the wall untouched
        (``info["wall_touched"]``, a dict or an array of them; None reads as untouched)."""
        d = self.goal_distance(achieved_goal, desired_goal)
        return (d <= self.distance_threshold) & (info_field(info, "wall_touched", np.shape(d)) == 0.0)

    def compute_reward(self, achieved_goal, desired_goal, info) -> np.ndarray:
        """Reward for a batch (or one) of transitions; ``info`` a dict or an array of dicts."""
        if self.reward_type == "dense":
            return super().compute_reward(achieved_goal, desired_goal, info)
        success = self.is_success(achieved_goal, desired_goal, info)
        return np.where(success, 0.0, -1.0) - self.ik_penalty * info_field(info, "ik_failed", np.shape(success))

    def dense_terms(self, d, info_field):
        touching = info_field("wall_contacts") > 0
        return super().dense_terms(d, info_field) - self.contact_weight * touching

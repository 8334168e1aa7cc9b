"""The ball-intercept task: a ball rolls across the floor in front of the arm, and the arm must
grasp it while it moves and lift it. It is the ball grasp with a moving ball: the same ball
fields in the observation, the same reward and success rule, another start state.

A path is built backwards from where it is caught, so that every episode can be solved: a
catch point C uniform over the catch region (the grasp's spawn sector), a heading along
the sector's arc (either way round, turned up to ``heading_spread`` outwards), the speed the
ball has at C and the time it gets there. The roll model (:class:`RollModel`) then gives
the start, that far back along the heading, and the speed to set the ball off with. Past C
the ball rolls on and comes to rest at least ``rest_radius`` from the base, out of the arm's
reach: it can only be caught while it crosses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from arm6r_gym import checks
from arm6r_gym.envs.tasks.grasp import BallGraspTask, BallSpec, SpawnRegion, check_grasp_poses

__all__ = ["INTERCEPT_BALL", "MIN_CATCH_TIME", "ROLL", "BallInterceptTask", "RollModel"]

#: The rolling ball: the grasp's ball with less rolling friction (still on). With the grasp's
#: a ball slow enough to be caught stops within a few centimetres; with this one it crosses
#: the catch region and rolls on out of reach.
INTERCEPT_BALL = BallSpec(rolling_friction=1e-4)
#: The earliest time (s after reset) a path may reach its catch point: the fastest an action
#: mode brings the open hand down onto the path and closes it (ViaSequence: three segments of
#: at least 0.5 s, the 0.1 s settle, the fingers' travel to the ball).
MIN_CATCH_TIME = 1.7
#: The closest a path may pass the base's axis (m): the column and the ball stay apart.
BASE_CLEARANCE = 0.2
#: The fastest a ball may pass its catch point (m/s), and the latest it may get there (s): the
#: roll model is measured up to the speeds these give at the start.
MAX_CATCH_SPEED = 0.35
MAX_CATCH_TIME = 4.0


@dataclass(frozen=True)
class RollModel:
    """How :data:`INTERCEPT_BALL` moves on the floor in PyBullet (240 Hz, 50 solver
    iterations), measured by rolling it (``tests/test_intercept.py`` measures it again).

    * Set moving without spin (as :meth:`~arm6r_gym.sim.Scene.place` leaves it), the ball first
      slides: kinetic friction decelerates it at ``slide_decel`` (m/s²) and spins it up, until
      it rolls, after ``(1 − f)·v/slide_decel`` s at ``f = roll_fraction`` of its speed.
    * Rolling, it runs straight on and decelerates at ``c0 + c1·v + c2·v²`` (m/s²), until it
      stops: rolling friction gives the constant part, PyBullet's contact and damping the rest.

    Rolling is one ordinary differential equation in the speed, so a table of the time and the
    distance a ball at speed v needs to stop (from the speed table ``0..v_max``) answers every
    question: where it is t s later, when it covers a distance, how fast it must start.
    """

    c0: float = 0.026
    c1: float = 0.067
    c2: float = 0.447
    slide_decel: float = 9.81
    #: the rolling speed over the speed set off with (5/7 for a solid sphere in the limit of
    #: small time steps; what PyBullet's steps give)
    roll_fraction: float = 0.71
    #: the table's top speed, m/s (speeds above it are clipped)
    v_max: float = 2.0

    def deceleration(self, speed):
        """The rolling ball's deceleration (m/s²) at ``speed`` (m/s)."""
        speed = np.asarray(speed, dtype=float)
        return self.c0 + self.c1 * speed + self.c2 * speed * speed

    @cached_property
    def _table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(speeds, time to stop, distance to stop), each (n,), increasing."""
        v = np.linspace(0.0, self.v_max, 4001)
        inv = 1.0 / self.deceleration(v)
        dv = np.diff(v)
        t_stop = np.concatenate([[0.0], np.cumsum(dv * 0.5 * (inv[1:] + inv[:-1]))])
        d_stop = np.concatenate([[0.0], np.cumsum(dv * 0.5 * (v[1:] * inv[1:] + v[:-1] * inv[:-1]))])
        return v, t_stop, d_stop

    def stop_distance(self, speed):
        """How far (m) a ball rolling at ``speed`` (m/s) rolls before it stops."""
        v, _, d = self._table
        return np.interp(speed, v, d)

    def speed_to_stop_in(self, distance):
        """The speed (m/s) at which a rolling ball rolls ``distance`` m before it stops."""
        v, _, d = self._table
        return np.interp(distance, d, v)

    def stop_time(self, speed):
        """How long (s) a ball rolling at ``speed`` (m/s) rolls before it stops."""
        v, t, _ = self._table
        return np.interp(speed, v, t)

    def roll(self, speed, t):
        """(distance m, speed m/s) of a rolling ball ``t`` s after it rolled at ``speed``."""
        v, t_stop, d_stop = self._table
        left = np.maximum(np.interp(speed, v, t_stop) - np.asarray(t, dtype=float), 0.0)
        later = np.interp(left, t_stop, v)
        return np.interp(speed, v, d_stop) - np.interp(later, v, d_stop), later

    def time_to_roll(self, speed, distance):
        """The time (s) a ball rolling at ``speed`` takes to cover ``distance`` m ahead; inf
        where it stops first (0 for a distance behind it)."""
        v, t_stop, d_stop = self._table
        remaining = np.interp(speed, v, d_stop) - np.maximum(np.asarray(distance, dtype=float), 0.0)
        later = np.interp(np.maximum(remaining, 0.0), d_stop, v)
        return np.where(remaining > 0.0, np.interp(speed, v, t_stop) - np.interp(later, v, t_stop), np.inf)

    def slide(self, speed: float) -> tuple[float, float, float]:
        """A ball set off at ``speed`` without spin: (time it slides s, distance it slides m,
        speed it then rolls at m/s)."""
        t = (1.0 - self.roll_fraction) * speed / self.slide_decel
        return t, speed * t - 0.5 * self.slide_decel * t * t, self.roll_fraction * speed

    def from_placed(self, speed: float, t):
        """(distance m, speed m/s) ``t`` s after the ball was set off at ``speed`` without spin."""
        t = np.asarray(t, dtype=float)
        t_slide, d_slide, rolling = self.slide(speed)
        d_roll, v_roll = self.roll(rolling, np.maximum(t - t_slide, 0.0))
        sliding = t < t_slide
        return (np.where(sliding, speed * t - 0.5 * self.slide_decel * t * t, d_slide + d_roll),
                np.where(sliding, speed - self.slide_decel * t, v_roll))

    def placement_for(self, catch_speed: float, catch_time: float) -> tuple[float, float]:
        """The speed (m/s) to set a ball off with, without spin, and the distance (m) before
        a point, so that it passes the point ``catch_time`` s later at ``catch_speed``."""
        v, t_stop, d_stop = self._table
        t_at_catch = float(np.interp(catch_speed, v, t_stop))
        t_slide = 0.0
        for _ in range(4):                                 # the slide's time depends on the speed
            rolling = float(np.interp(t_at_catch + catch_time - t_slide, t_stop, v))
            t_slide = self.slide(rolling / self.roll_fraction)[0]
        placed = rolling / self.roll_fraction
        _, d_slide, _ = self.slide(placed)
        return placed, d_slide + float(np.interp(rolling, v, d_stop) - np.interp(catch_speed, v, d_stop))

    def predict(self, position, velocity, t, placed: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Where the ball is and how fast it moves ``t`` s (a float or an array) after it was
        at ``position`` (3,) moving at ``velocity`` (3,): positions (..., 3) m and velocities
        (..., 3) m/s. ``placed``: it was just set off without spin (it slides first)."""
        position, velocity = np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)
        flat = velocity.copy()
        flat[2] = 0.0
        speed = float(np.linalg.norm(flat))
        t = np.asarray(t, dtype=float)
        if speed < 1e-9:
            return np.broadcast_to(position, (*t.shape, 3)).copy(), np.zeros((*t.shape, 3))
        u = flat / speed
        distance, later = self.from_placed(speed, t) if placed else self.roll(speed, t)
        return position + distance[..., None] * u, later[..., None] * u

    def arrival(self, position, velocity, point, placed: bool = False) -> float:
        """The time (s) until the ball, at ``position`` moving at ``velocity``, passes the
        foot of ``point`` on its path; inf if it stops first, 0 if the foot is behind it."""
        position, velocity = np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)
        flat = np.array([velocity[0], velocity[1], 0.0])
        speed = float(np.linalg.norm(flat))
        if speed < 1e-9:
            return math.inf
        ahead = float(np.dot(np.asarray(point, dtype=float)[:2] - position[:2], flat[:2] / speed))
        if ahead <= 0.0:
            return 0.0
        if not placed:
            return float(self.time_to_roll(speed, ahead))
        t_slide, d_slide, rolling = self.slide(speed)
        if ahead <= d_slide:
            return float((speed - math.sqrt(max(speed * speed - 2.0 * self.slide_decel * ahead, 0.0)))
                         / self.slide_decel)
        return t_slide + float(self.time_to_roll(rolling, ahead - d_slide))


#: The model of :data:`INTERCEPT_BALL`.
ROLL = RollModel()


def _range(name: str, value, low: float, high: float, unit: str) -> tuple[float, float]:
    """(lo, hi) with low ≤ lo ≤ hi ≤ high, the error naming ``name`` and the range."""
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise TypeError(f"{name} must be a pair (low, high) in {unit}, got {value!r}")
    lo = checks.number(f"{name}[0]", value[0], low=low, high=high, low_open=low == 0, unit=f" {unit}")
    hi = checks.number(f"{name}[1]", value[1], low=low, high=high, low_open=low == 0, unit=f" {unit}")
    if lo > hi:
        raise ValueError(f"{name} must be (low, high) with low <= high, got {value!r}")
    return lo, hi


class BallInterceptTask(BallGraspTask):
    """Grasp the rolling ball and lift it ``lift_height`` m above its catch point.

    At reset the ball is set rolling (see the module docstring): it passes the catch point C,
    drawn in ``catch_region``, ``catch_time`` s after reset at ``catch_speed`` m/s, heading
    along the region's arc turned outwards by up to ``heading_spread`` rad, and comes to rest
    beyond ``rest_radius`` m from the base.

    Goal: ``desired_goal`` = C + (0, 0, ``lift_height``), fixed for the episode and known at
    reset; the achieved goal is the ball's position. Success, the sparse and the dense reward
    are the grasp's: the ball within ``distance_threshold`` of the goal. A ball on the floor,
    still or rolling, is at least ``lift_height − distance_threshold`` below the goal, so only a
    held and lifted ball succeeds; and since the rule is a distance between the two goals (the
    dense terms read ``info``), HER's relabelled goals get the reward a step with that goal
    would have had. A ball caught elsewhere on its path succeeds when carried to the goal.

    The options are checked when the env is made, each error naming the option and its range;
    ones that would let a ball pass its catch point before the arm can get there
    (``catch_time`` before :data:`MIN_CATCH_TIME`) or come to rest within reach are refused.
    """

    def __init__(self, sim=None, reward_type: str = "sparse", ik_penalty: float = 0.1,
                 distance_threshold: float = 0.03, lift_height: float = 0.10, hand_weight: float = 0.5,
                 hold_weight: float = 0.25, catch_region: SpawnRegion | None = None,
                 catch_speed: tuple[float, float] = (0.18, 0.28), catch_time: tuple[float, float] = (1.8, 2.4),
                 heading_spread: float = math.pi / 6, rest_radius: float = 0.60):
        region = catch_region or SpawnRegion()
        if not isinstance(region, SpawnRegion):
            raise TypeError(f"catch_region must be a SpawnRegion, got {type(region).__name__}")
        self.catch_speed = _range("catch_speed", catch_speed, 0.0, MAX_CATCH_SPEED, "m/s")
        self.catch_time = _range("catch_time", catch_time, MIN_CATCH_TIME, MAX_CATCH_TIME, "s")
        self.heading_spread = checks.number("heading_spread", heading_spread, low=0, high=math.pi / 3, unit=" rad")
        self.rest_radius = checks.number("rest_radius", rest_radius, low=region.r_max, high=2.0, low_open=True,
                                         unit=" m (beyond catch_region's r_max)")
        self.roll = ROLL
        _check_paths(region, self.catch_speed, self.heading_spread, self.rest_radius, self.roll)
        super().__init__(sim, reward_type=reward_type, ik_penalty=ik_penalty, distance_threshold=distance_threshold,
                         lift_height=lift_height, hand_weight=hand_weight, hold_weight=hold_weight, spawn=region,
                         ball=INTERCEPT_BALL)
        #: the episode's catch point C on the floor (m), its speed there (m/s), the time it
        #: gets there (s after reset), and the ball's velocity at reset (m/s)
        self.catch_point = np.zeros(3)
        self.catch_speed_drawn = 0.0
        self.catch_time_drawn = 0.0
        self.ball_velocity_start = np.zeros(3)

    @property
    def catch_region(self) -> SpawnRegion:
        """The sector the catch points are drawn in."""
        return self.spawn

    def check_reachable(self, arm) -> None:
        """The grasp's check (grasp, pre-grasp and lift poses over a grid of the catch region)
        for every yaw a heading may ask (every 22.5°): the hand turns with the path."""
        check_grasp_poses(self, arm, self.spawn, np.linspace(-np.pi, np.pi, 16, endpoint=False), "catch region",
                          "catch_region")

    def draw_path(self, rng: np.random.Generator) -> dict:
        """One path: catch point, heading (unit (3,)), catch speed and time, start point and
        the speed to set the ball off with (nothing is placed)."""
        catch = self.spawn.sample(rng, self.ball_radius)
        phi = math.atan2(catch[1], catch[0])
        sense = 1.0 if rng.random() < 0.5 else -1.0
        outward = rng.uniform(0.0, self.heading_spread)
        tangent = sense * np.array([-math.sin(phi), math.cos(phi), 0.0])
        radial = np.array([math.cos(phi), math.sin(phi), 0.0])
        heading = math.cos(outward) * tangent + math.sin(outward) * radial
        speed = rng.uniform(*self.catch_speed)
        when = rng.uniform(*self.catch_time)
        placed, back = self.roll.placement_for(speed, when)
        return {"catch": catch, "heading": heading, "catch_speed": speed, "catch_time": when,
                "start": catch - back * heading, "speed": placed}

    def reset(self, rng: np.random.Generator) -> None:
        """Draw a path, set the ball off along it and put the goal above its catch point."""
        path = self.draw_path(rng)
        self.catch_point = path["catch"]
        self.catch_speed_drawn, self.catch_time_drawn = path["catch_speed"], path["catch_time"]
        self.ball_start = path["start"]
        self.ball_velocity_start = path["speed"] * path["heading"]
        self.goal = self.catch_point + np.array([0.0, 0.0, self.lift_height])
        if self.sim is not None:
            self.sim.scene.place(self.ball, self.ball_start, self.ball_velocity_start)


def _check_paths(region: SpawnRegion, catch_speed, spread: float, rest_radius: float, roll: RollModel) -> None:
    """Refuse options under which a drawn path could run into the base or end within reach."""
    closest = region.r_min * math.cos(spread)
    if closest < BASE_CLEARANCE:
        raise ValueError(f"heading_spread {spread:.3f} rad with catch_region r_min {region.r_min:g} m lets a path "
                         f"pass {closest:.3f} m from the base (at least {BASE_CLEARANCE:g} m): heading_spread must be "
                         f"in [0, {math.acos(min(1.0, BASE_CLEARANCE / region.r_min)):.3f}] rad")
    # the nearest a path rests to the base: caught at r_min, heading along the arc, slowest
    rest = math.hypot(region.r_min, float(roll.stop_distance(catch_speed[0])))
    if rest < rest_radius:
        need = math.sqrt(rest_radius**2 - region.r_min**2)
        lowest = float(roll.speed_to_stop_in(need))
        raise ValueError(f"catch_speed {catch_speed[0]:g} m/s: a ball that slow, caught {region.r_min:g} m from the "
                         f"base, comes to rest {rest:.3f} m from it, within rest_radius {rest_radius:g} m (where the "
                         f"arm could pick it up after it stops): catch_speed must be in [{lowest:.3f}, "
                         f"{MAX_CATCH_SPEED:g}] m/s, or rest_radius smaller")

"""The ball-grasp task: grasp the ball from the floor and lift it. It owns the ball (builds it,
places it in ``reset``, reads it for the observation), the goal above it, reward and success
(panda-gym's ``tasks/pick_and_place`` is the model)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from arm6r_gym import checks
from arm6r_gym.envs.observation import BALL_FIELDS
from arm6r_gym.envs.tasks import Task, first_unreachable, unreachable_error

__all__ = ["BALL", "BallGraspTask", "BallReadings", "BallSpec", "SpawnRegion", "check_grasp_poses"]


@dataclass(frozen=True)
class BallSpec:
    """The ball: radius (m), mass (kg), colour and its contact with the world."""

    radius: float = 0.025
    mass: float = 0.05
    color: tuple[float, float, float, float] = (0.85, 0.1, 0.1, 1.0)
    lateral_friction: float = 1.0
    rolling_friction: float = 2e-3
    spinning_friction: float = 1e-3
    restitution: float = 0.0

    def build(self, sim, position=None) -> int:
        """Add the ball to ``sim``'s world, at rest on the floor at ``position`` (default in
        front of the arm); returns its body id."""
        position = (0.5, 0.0, self.radius) if position is None else position
        return sim.scene.add_sphere(self.radius, self.mass, position, self.color,
                                    lateral_friction=self.lateral_friction, rolling_friction=self.rolling_friction,
                                    spinning_friction=self.spinning_friction, restitution=self.restitution)


#: The source's ball.
BALL = BallSpec()
#: How high above the ball a pre-grasp pose may stand (the reference planner's is lower).
PRE_GRASP_CLEARANCE = 0.08


@dataclass(frozen=True)
class SpawnRegion:
    """An annular sector on the floor, in the base frame: radius (m) and azimuth (rad) ranges.

    The default (0.45-0.55 m, ±45°) lies inside the band where the reference policy's
    top-down pre-grasp, grasp and lift poses all have IK solutions within the joint limits
    of the default arm (proved densely in ``tests/test_envs.py``).
    """

    r_min: float = 0.45
    r_max: float = 0.55
    azimuth_min: float = -np.pi / 4
    azimuth_max: float = np.pi / 4

    def sample(self, rng: np.random.Generator, z: float) -> np.ndarray:
        """A point uniform in area over the sector, at height z (m)."""
        r = np.sqrt(rng.uniform(self.r_min**2, self.r_max**2))
        phi = rng.uniform(self.azimuth_min, self.azimuth_max)
        return np.array([r * np.cos(phi), r * np.sin(phi), z])

    def sample_many(self, rng: np.random.Generator, n: int, z: float) -> np.ndarray:
        """(n, 3) points drawn as :meth:`sample` draws one."""
        r = np.sqrt(rng.uniform(self.r_min**2, self.r_max**2, n))
        phi = rng.uniform(self.azimuth_min, self.azimuth_max, n)
        return np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(n, z)])

    def grid(self, n_r: int, n_phi: int, z: float) -> np.ndarray:
        """(n_r·n_phi, 3) points covering the sector, its edges included."""
        r, phi = np.meshgrid(np.linspace(self.r_min, self.r_max, n_r),
                             np.linspace(self.azimuth_min, self.azimuth_max, n_phi))
        return np.stack([r.ravel() * np.cos(phi.ravel()), r.ravel() * np.sin(phi.ravel()),
                         np.full(r.size, z)], axis=1)


class BallReadings:
    """What every ball task reads of its ball (``self.ball``, ``self.ball_radius``,
    ``self.sim``): its state, whether the fingers hold it, the achieved goal and the ball's
    rows of the observation."""

    # set by the task that mixes this in (annotations only, for the type checker)
    ball: Any                # its body id (None without a world)
    ball_radius: float
    ball_spec: BallSpec
    sim: Any
    _sizes: dict[float, int]

    #: The domain-randomization factors a ball task applies (:meth:`randomize`).
    randomizes: tuple[str, ...] = ("ball_radius", "ball_mass_scale", "ball_lateral_friction_scale",
                                   "ball_rolling_friction_scale", "ball_spinning_friction_scale", "ball_restitution")

    def prepare_randomization(self, randomization) -> None:
        """Under ``ball_radius``, a ball of each of the randomization's radius levels
        (:meth:`build_ball_sizes`)."""
        if "ball_radius" in randomization:
            self.build_ball_sizes(randomization.radius_levels())

    def randomize(self, drawn: dict) -> None:
        """The ball of the drawn radius in play (:meth:`use_ball_size`), with the drawn mass and
        frictions (multiples of the task's own ball's, :attr:`ball_spec`) and restitution."""
        if "ball_radius" in drawn:
            self.use_ball_size(drawn["ball_radius"])
        spec = self.ball_spec
        ball = {name: getattr(spec, name) * drawn[f"ball_{name}_scale"]
                for name in ("mass", "lateral_friction", "rolling_friction", "spinning_friction")
                if f"ball_{name}_scale" in drawn}
        if "ball_restitution" in drawn:
            ball["restitution"] = drawn["ball_restitution"]
        if ball:
            self.sim.scene.set_dynamics(self.ball, **ball)

    def build_ball_sizes(self, radii) -> None:
        """Build a ball of each radius in ``radii`` (m) beside the task's own, parked off the
        workspace, for :meth:`use_ball_size` to put one in play per episode (domain
        randomization of the radius: PyBullet cannot resize a body)."""
        self._sizes = {round(float(self.ball_spec.radius), 9): self.ball}
        for r in map(float, radii):
            if round(r, 9) not in self._sizes:
                body = dataclasses.replace(self.ball_spec, radius=r).build(self.sim, self._parking(len(self._sizes), r))
                self._sizes[round(r, 9)] = body

    def use_ball_size(self, radius: float) -> None:
        """Put the ball of ``radius`` (one :meth:`build_ball_sizes` built) in play and park the
        others; the task's next :meth:`reset` places it."""
        key = round(float(radius), 9)
        if key not in self._sizes:
            raise ValueError(f"no ball of radius {radius} m was built (sizes: {sorted(self._sizes)})")
        for i, (r, body) in enumerate(self._sizes.items()):
            if r != key:
                self.sim.scene.place(body, self._parking(i, r))
        self.ball, self.ball_radius = self._sizes[key], float(radius)

    @staticmethod
    def _parking(i: int, radius: float) -> tuple[float, float, float]:
        return (10.0 + 0.5 * i, 10.0, radius)

    def ball_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The ball's position (3,) m and velocity (3,) m/s."""
        return self.sim.scene.body_state(self.ball)

    def ball_held(self) -> bool:
        """Both finger pads touch the ball, and it lies between them (the gap is wider than its
        radius: closed fingertips pressing on its top touch it too, but hold nothing)."""
        scene = self.sim.scene
        return bool(scene.gripper_opening() > self.ball_radius and scene.fingers_touch(self.ball))

    def achieved_goal(self) -> np.ndarray:
        return self.ball_state()[0]

    def observe(self, hand_pose: np.ndarray) -> dict[str, np.ndarray]:
        ball, ball_v = self.ball_state()
        return {"ball": ball, "ball_velocity": ball_v, "ball_from_hand": ball - hand_pose[:3, 3]}


class BallGraspTask(BallReadings, Task):
    """Lift the ball ``lift_height`` m above where it spawned.

    Success: the ball within ``distance_threshold`` m of the goal. Rewards (vectorised
    :meth:`compute_reward`, so HER can relabel):

    * sparse: ``−1`` if ``d > threshold`` else ``0``, with ``d = ‖ball − goal‖``;
    * dense: ``−d − hand_weight · ‖hand − ball‖ − hold_weight · (1 − held)``, ``held`` = both
      finger pads touch the ball, which lies between them (the gap wider than its radius).
      The hand and hold terms are read from ``info`` (``hand_ball_distance``, ``ball_held``,
      recorded at the step), so they do not depend on the goal and HER relabels correctly.
      Every term is ≤ 0, so ending the episode on success is never worse than staying in it;
    * both subtract ``ik_penalty`` when ``info["ik_failed"]``.

    ``sim`` None makes a task without a world (its rewards and success only).
    """

    obs_fields = BALL_FIELDS
    info_keys: tuple[str, ...] = ("hand_ball_distance", "ball_held")

    def __init__(self, sim=None, reward_type: str = "sparse", ik_penalty: float = 0.1,
                 distance_threshold: float = 0.03, lift_height: float = 0.10, hand_weight: float = 0.5,
                 hold_weight: float = 0.25, spawn: SpawnRegion | None = None, ball: BallSpec = BALL):
        super().__init__(sim, reward_type=reward_type, ik_penalty=ik_penalty, distance_threshold=distance_threshold)
        self.lift_height = checks.number("lift_height", lift_height, low=0, low_open=True)
        self.hand_weight, self.hold_weight = hand_weight, hold_weight
        self.ball_spec = ball
        self.ball_radius = ball.radius
        self.spawn = spawn or SpawnRegion()
        self.ball_start = np.zeros(3)
        #: the ball's body id (None without a world)
        self.ball = ball.build(sim) if sim is not None else None

    def check_reachable(self, arm) -> None:
        """Every top-down grasp, pre-grasp and lift pose over a grid of the spawn region (three
        yaws) has an IK solution within the arm's joint limits."""
        check_grasp_poses(self, arm, self.spawn, (-np.pi, 0.0, np.pi / 2), "spawn region", "spawn")

    def reset(self, rng: np.random.Generator) -> None:
        """Draw a ball position on the floor, place the ball there at rest and set the goal
        above it."""
        self.ball_start = self.spawn.sample(rng, self.ball_radius)
        self.goal = self.ball_start + np.array([0.0, 0.0, self.lift_height])
        if self.sim is not None:
            self.sim.scene.place(self.ball, self.ball_start)

    def step_info(self, readings: dict[str, np.ndarray], info: dict) -> None:
        info["hand_ball_distance"] = math.hypot(*readings["ball_from_hand"].tolist())
        info["ball_held"] = self.ball_held()
        info["ball_lift"] = float(readings["ball"][2]) - float(self.ball_start[2])

    def dense_terms(self, d, info_field):
        return (-d - self.hand_weight * info_field("hand_ball_distance")
                - self.hold_weight * (1.0 - info_field("ball_held")))


def check_grasp_poses(task: BallGraspTask, arm, region: SpawnRegion, yaws, region_name: str, option: str) -> None:
    """The grasp, pre-grasp and lift poses of ``task``'s ball over a 9 × 9 grid of ``region``,
    at each of ``yaws``, have in-limit IK solutions; else the make-time error naming the pose."""
    points = region.grid(9, 9, task.ball_radius)
    for yaw in yaws:
        for dz, what in ((0.0, "grasp"), (PRE_GRASP_CLEARANCE, "pre-grasp"), (task.lift_height, "lift")):
            found = first_unreachable(arm, points + [0.0, 0.0, dz], (yaw,))
            if found:
                raise unreachable_error(what, region_name, found, len(points), option)

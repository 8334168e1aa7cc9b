"""Tasks: what the arm must do. A task owns its objects in the world (it builds them and
places them at every reset), its part of the observation table, the goal, the reward and
success (panda-gym's ``Task`` is the model). It knows the world, never the robot: what it
needs of the hand arrives as the hand pose (:meth:`Task.observe`) or in ``info``, so the
reward stays a function of (achieved goal, desired goal, info) that HER can recompute.

A new task is a subclass and a row of :data:`arm6r_gym.envs.registry.TASKS`; the env
(:class:`arm6r_gym.envs.core.Arm6RTaskEnv`) composes it with a robot and an action mode.
"""

from __future__ import annotations

import math

import numpy as np

from arm6r_gym import checks
from arm6r_gym.envs.observation import ObsField

__all__ = ["REWARD_TYPES", "Task", "first_unreachable", "unreachable_error"]

#: The two reward shapes every task offers.
REWARD_TYPES = ("sparse", "dense")


class Task:
    """The base of every task: a goal ``goal`` (3,) reached when the achieved goal is within
    ``distance_threshold`` m of it; the sparse reward (``−1`` until then, ``0`` after) and the
    IK penalty are common to all, the dense reward is the task's (:meth:`dense_terms`).

    Subclasses set :attr:`obs_fields` and implement :meth:`reset`, :meth:`observe`,
    :meth:`achieved_goal` and :meth:`dense_terms`; :meth:`step_info` adds what their reward
    needs to a step's ``info``. The env judges every step by the same vectorised rule HER
    relabels with: :meth:`is_success` and :meth:`compute_reward` (Gymnasium-Robotics'
    ``GoalEnv``), on the step's goals and info.
    """

    #: The task's rows of the observation table, after the robot's.
    obs_fields: tuple[ObsField, ...] = ()
    #: Keys of ``info`` the dense reward reads (HER relabels with them).
    info_keys: tuple[str, ...] = ()

    def __init__(self, sim=None, reward_type: str = "sparse", ik_penalty: float = 0.1,
                 distance_threshold: float = 0.03):
        checks.choice("reward_type", reward_type, REWARD_TYPES)
        self.sim = sim
        self.reward_type = reward_type
        self.ik_penalty = checks.number("ik_penalty", ik_penalty, low=0)
        self.distance_threshold = checks.number("distance_threshold", distance_threshold, low=0, low_open=True)
        self.goal = np.zeros(3)

    # ------------------------------------------------------------------ to implement
    def reset(self, rng: np.random.Generator) -> None:
        """Place the task's objects for a new episode and draw its goal."""
        raise NotImplementedError

    def observe(self, hand_pose: np.ndarray) -> dict[str, np.ndarray]:
        """A value for each of :attr:`obs_fields`, given the hand pose (4×4, m)."""
        raise NotImplementedError

    def achieved_goal(self) -> np.ndarray:
        """(3,) what is compared with the goal (e.g. the ball's position), m."""
        raise NotImplementedError

    def dense_terms(self, d, info_field) -> np.ndarray | float:
        """The dense reward before the IK penalty, from the goal distance ``d`` (a float or an
        array) and ``info_field(key)``: that field of the step's info (same shape as ``d``)."""
        raise NotImplementedError

    def check_reachable(self, arm) -> None:
        """Raise ValueError, naming the pose, if the arm cannot reach what the task will ask of
        it (called when an env is made, so an impossible task fails there, not as 0% success)."""

    def step_info(self, readings: dict[str, np.ndarray], info: dict) -> None:
        """Add to ``info`` what the task reports of a step; ``readings``: the step's observation
        by field name (the robot's and the task's, float32 as the vector holds them, without
        observation noise)."""

    # ------------------------------------------------------------------ randomization
    #: The domain-randomization factors the task applies in :meth:`randomize` (a ball
    #: factor asked of a task without it is refused when the env is made).
    randomizes: tuple[str, ...] = ()

    def prepare_randomization(self, randomization) -> None:
        """Build, when the env is made, what the factors of ``randomization``
        (:class:`~arm6r_gym.envs.randomize.Randomization`) need (e.g. a ball of every radius)."""

    def randomize(self, drawn: dict) -> None:
        """Apply an episode's draws of the task's factors (called before :meth:`reset`)."""

    # ------------------------------------------------------------------ the rule
    def goal_distance(self, achieved_goal, desired_goal) -> np.ndarray:
        """(...,) ‖achieved − desired‖ over the last axis, m, float64: one transition by
        :func:`math.dist`, a batch by :func:`numpy.linalg.norm`. The two differ in the last
        bit in about one transition in twelve; the env's rewards have been ``math.dist``'s
        since v0 (scripts/rollout_fingerprint.py holds them bit for bit)."""
        a, b = np.asarray(achieved_goal, dtype=float), np.asarray(desired_goal, dtype=float)
        if a.ndim == 1 and b.ndim == 1:
            return np.float64(math.dist(a.tolist(), b.tolist()))
        return np.linalg.norm(a - b, axis=-1)

    def is_success(self, achieved_goal, desired_goal, info=None) -> np.ndarray:
        """(...,) bool: the achieved goal within the threshold of the desired one (``info``, a
        dict or an array of them, for tasks whose success reads it)."""
        return self.goal_distance(achieved_goal, desired_goal) <= self.distance_threshold

    def compute_reward(self, achieved_goal, desired_goal, info) -> np.ndarray:
        """Reward for a batch (or one) of transitions; ``info`` a dict or an array of dicts."""
        d = self.goal_distance(achieved_goal, desired_goal)
        reward: np.ndarray | float
        if self.reward_type == "sparse":
            reward = np.where(d > self.distance_threshold, -1.0, 0.0)
        else:
            reward = self.dense_terms(d, lambda key: info_field(info, key, np.shape(d)))
        return reward - self.ik_penalty * info_field(info, "ik_failed", np.shape(d))


def info_field(info, key: str, shape) -> np.ndarray:
    """A numeric field of one info dict or of an array/list of them, as an array of ``shape``."""
    if info is None:
        return np.zeros(shape)
    if isinstance(info, dict):
        return np.broadcast_to(np.asarray(float(info.get(key, 0.0))), shape)
    infos = np.asarray(info, dtype=object).ravel()
    if infos.size != int(np.prod(shape)):
        raise ValueError(f"info holds {infos.size} dicts for {int(np.prod(shape))} transitions "
                         f"(goals of shape {shape})")
    values = np.array([float(i.get(key, 0.0)) if isinstance(i, dict) else 0.0 for i in infos])
    return values.reshape(shape)


def first_unreachable(arm, points: np.ndarray, yaws=(0.0,)):
    """The first top-down hand pose at ``points`` (N, 3) m, for each of ``yaws`` (rad) in turn,
    with no IK solution within the arm's limits: (point, yaw, how many points fail at that
    yaw), or None when the arm reaches them all."""
    for yaw in yaws:
        T = arm.pose(points[:, 0], points[:, 1], points[:, 2], np.pi, 0.0, yaw)
        _, valid = arm.ik_batch(T)
        missing = np.flatnonzero(~valid.any(axis=1))
        if missing.size:
            return points[missing[0]], float(yaw), int(missing.size)
    return None


def unreachable_error(what: str, region: str, found, n_points: int, option: str, hint: str = "") -> ValueError:
    """The make-time error for a :func:`first_unreachable` finding: which pose, over which
    region, and the task option that changes it."""
    p, yaw, n_missing = found
    return ValueError(
        f"the {what} pose over the {region}, hand at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m "
        f"pointing down with yaw {yaw:.2f} rad, has no IK solution within the joint limits "
        f"({n_missing} of {n_points} grid points fail): give the task a {region} the "
        f"arm reaches, task_kwargs={{'{option}': SpawnRegion(...)}}{hint}")

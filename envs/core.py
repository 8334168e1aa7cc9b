"""The Gymnasium environment of the 6R arm grasping a ball in PyBullet."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
from arm6r_gym.envs.actions import ACTION_MODES, EEDelta, JointDelta, ViaPoint, ViaSequence, Workspace
from arm6r_gym.envs.robot import Robot
from arm6r_gym.envs.task import BallGraspTask, SpawnRegion
from gymnasium import spaces

from arm6r_gym.kinematics import BRANCH_NAMES
from arm6r_gym.robot import Arm6R
from arm6r_gym.sim import Simulator

__all__ = ["Arm6RBallGraspEnv", "HOME_HAND_POSITION", "observe"]

#: Where the hand waits, pointing down, at the start of every episode (m).
HOME_HAND_POSITION = (0.48, 0.0, 0.22)

_OBS_LAYOUT = (
    ("joint angles q1..q6, rad", 6), ("joint velocities, rad/s", 6), ("hand position, m", 3),
    ("hand x axis (closing direction normal)", 3), ("hand approach axis z", 3),
    ("gripper opening, m", 1), ("ball position, m", 3), ("ball velocity, m/s", 3),
    ("ball minus hand position, m", 3),
)


class Arm6RBallGraspEnv(gym.Env):
    """## Description

    The six-joint arm of SPEC.md (DH model, closed-form IK with the least-joint-change rule,
    cubic or quintic joint trajectories) stands at the origin of a floor in PyBullet; a ball
    of radius 0.025 m lies on the floor in front of it. Grasp the ball with the parallel
    gripper and lift it 0.10 m. The action mode decides what one action is: a via-point the
    built-in IK and planner execute (``ViaPoint``), the source's whole via-point path
    (``ViaSequence``), or low-level steps (``EEDelta``, ``JointDelta``).

    ## Action Space

    ``Box(-1, 1, (n,), float32)``; entries outside [-1, 1] are clipped to it; NaN or
    infinite entries raise ``ValueError`` and change nothing.

    ViaPoint (default ``frame="world"``, ``orientation="top_down"``, n = 5):

    {ViaPoint}

    ViaSequence (n = 5K, K = 3 by default):

    {ViaSequence}

    EEDelta (n = 5; one control period of 0.05 s per step):

    {EEDelta}

    JointDelta (n = 7; one control period of 0.05 s per step):

    {JointDelta}

    A via-point without an IK solution within the joint limits moves nothing:
    ``info["ik_failed"]`` is True and the reward loses ``ik_penalty``; the episode goes on
    (ViaSequence ends, having had its one decision). In EEDelta the arm holds its last target.

    ## Observation Space

    ``Dict(observation: Box(31,), achieved_goal: Box(3,) ball position,
    desired_goal: Box(3,) target)``, float32. ``observation`` is, in order:
    {obs}

    ## Rewards

    ``reward_type="sparse"``: ``−1`` while the ball is farther than 0.03 m from the goal,
    else ``0``. ``"dense"``: ``−‖ball − goal‖ − 0.5·‖hand − ball‖ − 0.25·(1 − held)``, held =
    both finger pads touch the ball (every term ≤ 0). Both subtract
    ``ik_penalty`` (0.1) on a step whose via-point had no IK solution.
    ``compute_reward(achieved_goal, desired_goal, info)`` is vectorised (HER).

    ## Starting State

    The hand points down at (0.48, 0, 0.22) m, gripper open, at rest. The ball lies on the
    floor, uniform over the sector 0.45-0.55 m from the base, ±45° about +x, a region in
    which every top-down pre-grasp, grasp and lift pose is reachable. The goal is 0.10 m
    above the ball.

    ## Episode End

    Terminated when the ball is within 0.03 m of the goal (``terminate_on_success``), and in
    ViaSequence after its single decision. Truncated by the registered time limit: 10 steps
    (ViaPoint), 1 (ViaSequence), 100 (EEDelta, JointDelta).

    ## Arguments

    ``gym.make("Arm6RBallGraspViaPoint-v0", interpolation="quintic", render_mode="rgb_array")``

    * ``action_mode``: "ViaPoint", "ViaSequence", "EEDelta" or "JointDelta";
    * ``reward_type``: "sparse" or "dense"; ``interpolation``: "cubic" or "quintic";
    * ``frame`` ("world"/"hand"), ``orientation`` ("top_down"/"full"), ``variable_duration``
      (ViaPoint); ``n_points`` (ViaSequence);
    * ``robot_config``: path of a robot YAML (default the source's arm);
    * ``control_period`` (0.05 s), ``physics_hz`` (240), ``ik_penalty`` (0.1),
      ``terminate_on_success`` (True), ``render_mode``, ``render_width``/``render_height``;
    * ``timing_info`` (False): add ``planning_time`` to ``info``. It is wall-clock time, so
      it is off by default: with it, infos are no longer bit-for-bit reproducible.

    Every argument is checked at make time (``ValueError``/``TypeError`` naming it):
    ``control_period`` in (0, 1] s and a whole number of physics steps, ``physics_hz`` in
    [10, 10000], ``render_width``/``render_height`` integers in [1, 4096], ``n_points`` in
    [1, 100], ``ik_penalty`` >= 0, flags True/False. ``reset(options=...)`` takes None or an
    empty dict. The env owns a live PyBullet world: ``copy.deepcopy`` and ``pickle`` raise
    ``TypeError`` (pass a constructor, as ``SubprocVecEnv`` and ``gymnasium.make_vec`` take).

    ## Info

    ``is_success``, ``sim_time`` (simulated seconds of the step), ``ik_failed``,
    ``ik_reason``, ``ik_branch`` (index into ``kinematics.BRANCH_NAMES``, −1 if none) and
    ``ik_branch_name``, ``planning_time`` (wall seconds of IK + planning, with
    ``timing_info=True``),
    ``peak_joint_velocity`` / ``_acceleration`` / ``_jerk`` of the planned trajectory,
    ``tracking_error`` (RMS joint error, rad), ``hand_ball_distance`` (m), ``ball_held``.

    ## Version History

    * v0: first release.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, action_mode: str = "ViaPoint", reward_type: str = "sparse",
                 interpolation: str = "quintic", render_mode: str | None = None,
                 frame: str = "world", orientation: str = "top_down",
                 variable_duration: bool = False, n_points: int = 3,
                 robot_config: str | Path | None = None, control_period: float = 0.05,
                 physics_hz: float = 240.0, ik_penalty: float = 0.1,
                 terminate_on_success: bool = True, render_width: int = 480,
                 render_height: int = 360, timing_info: bool = False):
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {sorted(ACTION_MODES)}, got {action_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, "
                             f"got {render_mode!r}")
        _check_make_kwargs(control_period=control_period, physics_hz=physics_hz, ik_penalty=ik_penalty,
                           render_width=render_width, render_height=render_height, n_points=n_points,
                           flags={"variable_duration": variable_duration,
                                  "terminate_on_success": terminate_on_success, "timing_info": timing_info})
        self.arm = Arm6R.from_yaml(robot_config) if robot_config else Arm6R.default()
        workspace = Workspace()
        if action_mode == "ViaPoint":
            self.action_mode = ViaPoint(frame=frame, orientation=orientation,
                                        variable_duration=variable_duration, workspace=workspace)
        elif action_mode == "ViaSequence":
            self.action_mode = ViaSequence(n_points=n_points, workspace=workspace)
        elif action_mode == "EEDelta":
            self.action_mode = EEDelta(workspace=workspace)
        else:
            self.action_mode = JointDelta()
        self.render_mode = render_mode
        self.render_size = (int(render_width), int(render_height))
        self.terminate_on_success = terminate_on_success
        self.timing_info = timing_info
        self.sim = Simulator(self.arm, gui=render_mode == "human", physics_hz=physics_hz,
                             control_period=control_period)
        self.robot = Robot(self.arm, self.sim, interpolation=interpolation)
        self.task = BallGraspTask(reward_type=reward_type,
                                  ik_penalty=ik_penalty, ball_radius=self.sim.ball_radius,
                                  spawn=SpawnRegion())
        self.q_home = self.arm.ik_closest(self.robot.top_down_pose(HOME_HAND_POSITION, 0.0), np.zeros(6))
        self.action_space = self.action_mode.space
        box = spaces.Box(-10.0, 10.0, shape=(3,), dtype=np.float32)
        # joint stops sit a little past ±π/±90°, unit axes may round past 1: loose bounds
        high = np.concatenate([np.full(6, np.pi + 0.1), np.full(6, 100.0), np.full(3, 10.0), np.full(6, 1.01),
                               [1.0], np.full(3, 10.0), np.full(3, 100.0), np.full(3, 20.0)])
        self.observation_space = spaces.Dict({
            "observation": spaces.Box(-high.astype(np.float32), high.astype(np.float32), dtype=np.float32),
            "achieved_goal": box,
            "desired_goal": box,
        })
        self._initial_state = self.sim.save_state()
        self._closed = False

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        if options:
            raise ValueError(f"unknown reset options {sorted(map(str, options))}; this env takes none")
        super().reset(seed=seed)
        self.sim.restore_state(self._initial_state)
        ball = self.task.reset(self.np_random)
        self.robot.reset(self.q_home, ball)
        obs = self._get_obs()
        return obs, {"is_success": False, "sim_time": 0.0}

    def step(self, action):
        action = self._check_action(action)
        info = self.action_mode.apply(action, self.robot)          # act and simulate
        obs = self._get_obs()                                      # observe
        reward, terminated, info = self._judge(obs, info)          # judge
        return obs, reward, terminated, False, info

    def compute_reward(self, achieved_goal, desired_goal, info):
        """Vectorised reward (see the class docstring); ``info`` a dict or array of dicts."""
        return self.task.compute_reward(achieved_goal, desired_goal, info)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.sim.render(*self.render_size)
        return None

    def close(self):
        if not self._closed:
            self._closed = True
            self.sim.close()

    def __reduce_ex__(self, protocol):
        raise TypeError(_NO_COPY)

    def __deepcopy__(self, memo):
        raise TypeError(_NO_COPY)

    # ------------------------------------------------------------------ helpers
    def _check_action(self, action) -> np.ndarray:
        try:
            a = np.asarray(action)
        except (TypeError, ValueError) as err:
            raise ValueError(f"action must be an array of numbers: {err}") from None
        if a.dtype.kind not in "biuf":
            raise ValueError(f"action must hold real numbers, got dtype {a.dtype}")
        a = a.astype(np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action contains NaN or infinite entries: {a.tolist()}; "
                             "the simulation was not touched")
        return np.clip(a, -1.0, 1.0)

    def _get_obs(self) -> dict:
        return observe(self.robot, self.task.goal)

    def _judge(self, obs: dict, info: dict):
        ball, goal = obs["achieved_goal"].tolist(), obs["desired_goal"].tolist()
        info["hand_ball_distance"] = math.hypot(*obs["observation"][-3:].tolist())
        info["ball_held"] = bool(self.sim.ball_touches_fingers())
        info["ik_branch_name"] = BRANCH_NAMES[info["ik_branch"]] if info.get("ik_branch", -1) >= 0 else ""
        success = self.task.step_success(ball, goal)
        info["is_success"] = success
        if not self.timing_info:
            info.pop("planning_time", None)
        reward = self.task.step_reward(ball, goal, info)    # == compute_reward (tested), in floats
        terminated = (success and self.terminate_on_success) or self.action_mode.one_shot
        return reward, terminated, info


_NO_COPY = ("an Arm6RBallGraspEnv owns a live PyBullet world and cannot be copied or pickled; "
            "pass a constructor instead, e.g. lambda: gym.make(env_id, **kwargs) (as SubprocVecEnv "
            "and gymnasium.make_vec take)")

#: Largest render image side, pixels (TinyRenderer allocates width × height × 4 bytes twice).
MAX_RENDER_SIDE = 4096


def _check_make_kwargs(*, control_period, physics_hz, ik_penalty, render_width, render_height, n_points,
                       flags) -> None:
    """Every numeric ``gym.make`` argument checked before anything is built; the error names it."""
    def real(name, value):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
        return float(value)

    def integer(name, value, low, high):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
        if not low <= value <= high:
            raise ValueError(f"{name} must be in [{low}, {high}], got {value!r}")

    if not 0 < real("control_period", control_period) <= 1.0:
        raise ValueError(f"control_period must be in (0, 1] seconds, got {control_period!r}")
    if not 10 <= real("physics_hz", physics_hz) <= 10_000:
        raise ValueError(f"physics_hz must be in [10, 10000], got {physics_hz!r}")
    if not real("ik_penalty", ik_penalty) >= 0:
        raise ValueError(f"ik_penalty must be >= 0, got {ik_penalty!r}")
    integer("render_width", render_width, 1, MAX_RENDER_SIDE)
    integer("render_height", render_height, 1, MAX_RENDER_SIDE)
    integer("n_points", n_points, 1, 100)
    for name, value in flags.items():
        if not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {type(value).__name__} {value!r}")


def observe(robot: Robot, goal: np.ndarray) -> dict:
    """The Dict observation of the env for a robot's world and a goal (m)."""
    q, qd = robot.joints()
    T = robot.hand_pose()
    ball, ball_v = robot.sim.ball_state()
    obs = np.concatenate([q, qd, T[:3, 3], T[:3, 0], T[:3, 2], [robot.gripper_opening()],
                          ball, ball_v, ball - T[:3, 3]]).astype(np.float32)
    return {"observation": obs, "achieved_goal": ball.astype(np.float32),
            "desired_goal": np.asarray(goal, dtype=np.float32)}


def _fill_docstring():
    rows = "\n    ".join(f"{i}. {name} ({n})" for i, (name, n) in enumerate(_OBS_LAYOUT, 1))
    tables = {m: "\n    ".join(ACTION_MODES[m].TABLE.splitlines()) for m in ACTION_MODES}
    Arm6RBallGraspEnv.__doc__ = Arm6RBallGraspEnv.__doc__.format(obs=rows, **tables)


_fill_docstring()

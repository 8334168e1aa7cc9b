"""The Gymnasium environment: a simulator, a robot, a task and an action mode, composed
(panda-gym's ``RobotTaskEnv`` is the model). The task and the mode come from the id's row of
:mod:`arm6r_gym.envs.registry`; nothing here knows which task it runs."""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import inspect
import os
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from arm6r_gym import checks
from arm6r_gym.envs import observation
from arm6r_gym.envs.actions import ACTION_MODES
from arm6r_gym.envs.observation import ROBOT_FIELDS, ObservationTable
from arm6r_gym.envs.randomize import Randomization
from arm6r_gym.envs.registry import TASKS
from arm6r_gym.envs.robot import HOME_HAND_POSITION, SETTLE_TIME, Robot, home_joints
from arm6r_gym.envs.tasks import Task
from arm6r_gym.kinematics import BRANCH_NAMES, UnreachablePose
from arm6r_gym.robot import PRESETS, Arm6R
from arm6r_gym.sim import SOLVER_ITERATIONS, Simulator

__all__ = ["HOME_HAND_POSITION", "SETTLE_TIME", "Arm6RBallGraspEnv", "Arm6RTaskEnv", "task_class"]
#: What an observation holds: the state vector, a camera image, or both (goals always).
OBS_MODES = ("state", "rgb", "state+rgb")
#: The camera of image observations (Simulator.camera keywords): the workspace from the front left.
DEFAULT_CAMERA = {"target": (0.3, 0.0, 0.2), "distance": 1.1, "yaw": 50.0, "pitch": -30.0}


class Arm6RTaskEnv(gym.Env):
    """## Description

    The six-joint arm (its DH model, closed-form IK with the least-joint-change rule, cubic or
    quintic joint trajectories: docs/mathematics.md#the-arm-and-its-dh-model) stands at the
    origin of a floor in PyBullet; a ball of radius 0.025 m lies on the floor in front of it.
    The task (``task``, the ``{{Task}}`` of the id ``Arm6RBall{{Task}}{{Mode}}-v0``) says what to do with it; this page
    describes ``Grasp``: grasp the ball with the parallel gripper and lift it 0.10 m (other
    tasks add their rows to the observation and say so in their class docstrings). The
    action mode decides what one action is: a via-point the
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

    A via-point without an IK solution within the joint limits sets ``info["ik_failed"]``
    and costs ``ik_penalty``; ViaPoint then goes to the last reachable pose on the way to it
    (``unreachable="clip"``, the default; ``info["clipped"]`` the distance left, m) or stays
    (``unreachable="stay"``); ViaSequence moves nothing and ends, having had its one decision;
    in EEDelta the arm holds its last target.

    ## Observation Space

    ``Dict(observation: Box(31,), achieved_goal: Box(3,) ball position,
    desired_goal: Box(3,) target)``, float32. ``observation`` is, in order:
    {obs}

    ## Rewards

    ``reward_type="sparse"``: ``−1`` while the ball is farther than 0.03 m from the goal,
    else ``0``. ``"dense"``: ``−‖ball − goal‖ − 0.5·‖hand − ball‖ − 0.25·(1 − held)``, held =
    both finger pads touch the ball, which lies between them (every term ≤ 0). Both subtract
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

    * ``task``: a row of ``registry.TASKS`` ("Grasp") or a :class:`~arm6r_gym.envs.tasks.Task`
      subclass; ``task_kwargs``: options of the task's class (an unknown one is a ``TypeError``);
    * ``action_mode``: "ViaPoint", "ViaSequence", "EEDelta" or "JointDelta";
    * ``reward_type``: "sparse" or "dense"; ``interpolation``: "cubic" or "quintic" (the
      source's) or "spline" (a C² cubic spline through all via-points, rest at both ends);
    * ``action_mode_kwargs``: options of the action mode's class (e.g. ``{{"duration": 1.5}}``
      for ViaPoint); an option the mode does not have is a ``TypeError`` naming it. Shortcuts:
      ``frame`` ("world"/"hand"), ``orientation`` ("top_down"/"full"), ``variable_duration``
      (ViaPoint); ``n_points`` (ViaSequence);
    * ``robot``: a preset arm, "source" (the default), "ur3e", "ur5e" or "ur10e"
      (configs/robot/, docs/howto/ur5e.md); ``robot_config``: the path of a robot YAML instead;
    * ``control_period`` (0.05 s: one decision of the low-level modes), ``physics_hz`` (240),
      ``setpoint_period`` (None: planned motions reach the motors as a setpoint every physics
      step, the servo rate; 0.05 gives the 50 ms staircase, for comparison only),
      ``servo_ramp`` (True: a low-level target is fed as a ramp over its control period),
      ``solver_iterations`` (50: PyBullet's constraint-solver iterations per physics step;
      fewer run faster, but the fingers sink into the ball and it slips in the hand:
      docs/results.md#cheaper-physics),
      ``ik_penalty`` (0.1), ``terminate_on_success`` (True), ``render_mode``,
      ``render_width``/``render_height``;
    * ``obs_mode``: "state" (default), "rgb" (a camera image instead of the state vector)
      or "state+rgb"; the image is ``uint8`` (H, W, 3) under the key ``image``, rendered
      headless with TinyRenderer; ``image_size`` (W, H), default (84, 84); ``camera``: any of
      ``target``, ``distance``, ``yaw``, ``pitch`` (default: the workspace from the front
      left). The goals stay in the Dict (HER); the planner policy reads the state vector (in "rgb"
      from the env it was built from: :meth:`state_vector`);
    * ``timing_info`` (False): add ``planning_time`` to ``info``. It is wall-clock time, so
      it is off by default: with it, infos are no longer bit-for-bit reproducible.

    Every argument is checked at make time (``ValueError``/``TypeError`` naming it):
    ``control_period`` in (0, 1] s and a whole number of physics steps, ``physics_hz`` in
    [10, 10000], ``solver_iterations`` an integer in [1, 1000], ``render_width``/``render_height``
    integers in [1, 4096], ``n_points`` in [1, 100], ``ik_penalty`` >= 0, flags True/False.
    ``reset(options=...)`` takes None or an empty dict. The env owns a live PyBullet world:
    ``copy.deepcopy`` and ``pickle`` raise ``TypeError`` (pass a constructor, as
    ``SubprocVecEnv`` and ``gymnasium.make_vec`` take).

    ## Info

    ``is_success``, ``sim_time`` (simulated seconds of the step), ``ik_failed``,
    ``ik_reason``, ``ik_branch`` (index into ``kinematics.BRANCH_NAMES``, −1 if none) and
    ``ik_branch_name``, ``planning_time`` (wall seconds of IK + planning, with
    ``timing_info=True``),
    ``peak_joint_velocity`` / ``_acceleration`` / ``_jerk`` of the planned trajectory,
    ``tracking_error`` (RMS joint error, rad), ``hand_ball_distance`` (m), ``ball_held``,
    ``ball_lift`` (ball height above where it spawned, m), ``clipped`` (ViaPoint: distance from
    the asked via-point to the executed one, m);
    what the physics measured during the step, read after every physics step:
    ``peak_torque`` (largest applied joint torque, N·m), ``peak_torque_step`` (largest change
    of an applied joint torque between two physics steps, N·m) and ``work`` (Σ|τ·q̇|·Δt, J).
    Flags and numbers are NumPy scalars (``np.bool_``, ``np.int64``, ``np.float64``), so a
    library that reads an info value's ``dtype`` (TorchRL) takes them; text stays ``str``.

    ## Version History

    * v0: the initial version. Within v0, planned motions reach the motors at the servo rate,
      episodes start from a settled arm, and ViaPoint clips an unreachable via-point to the last
      reachable pose on the way (``unreachable="stay"`` keeps the first release's behaviour);
      see CHANGELOG.md.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, task: str | type[Task] = "Grasp", action_mode: str = "ViaPoint",
                 reward_type: str = "sparse", interpolation: str = "quintic", render_mode: str | None = None,
                 frame: str | None = None, orientation: str | None = None,
                 variable_duration: bool | None = None, n_points: int | None = None,
                 action_mode_kwargs: dict | None = None, task_kwargs: dict | None = None,
                 robot: str | None = None, robot_config: str | Path | None = None, control_period: float = 0.05,
                 physics_hz: float = 240.0, setpoint_period: float | None = None, servo_ramp: bool = True,
                 solver_iterations: int = SOLVER_ITERATIONS, ik_penalty: float = 0.1,
                 terminate_on_success: bool = True, render_width: int = 480, render_height: int = 360,
                 timing_info: bool = False, obs_mode: str = "state",
                 image_size: tuple[int, int] = (84, 84), camera: dict | None = None,
                 randomize: str | Path | dict | None = "none"):
        checks.choice("action_mode", action_mode, sorted(ACTION_MODES))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, "
                             f"got {render_mode!r}")
        _check_make_kwargs(control_period=control_period, physics_hz=physics_hz, ik_penalty=ik_penalty,
                           render_width=render_width, render_height=render_height,
                           setpoint_period=setpoint_period, solver_iterations=solver_iterations,
                           flags={"terminate_on_success": terminate_on_success, "timing_info": timing_info,
                                  "servo_ramp": servo_ramp})
        checks.choice("obs_mode", obs_mode, OBS_MODES)
        if (not isinstance(image_size, (tuple, list)) or len(image_size) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) and 8 <= v <= 1024 for v in image_size)):
            raise ValueError(f"image_size must be (width, height), integers in [8, 1024], got {image_size!r}")
        camera = _check_camera(camera)
        #: the factors drawn anew every episode (domain randomization; "none": the fixed world)
        self.randomization = Randomization(randomize)
        _check_drawn_camera(camera, self.randomization)
        if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # "human" needs a display: without one, say so in this instance's metadata, so
            # Gymnasium's check_env (which makes the env once per declared mode) passes headless
            self.metadata = {**type(self).metadata, "render_modes": ["rgb_array"]}
        task_cls = task_class(task)
        task_kwargs = _options(f"task {task_cls.__name__}", task_cls, task_kwargs, reserved=("sim",))
        mode_kwargs = _mode_kwargs(action_mode, action_mode_kwargs, frame=frame, orientation=orientation,
                                   variable_duration=variable_duration, n_points=n_points)
        self.arm, arm_name = _arm(robot, robot_config)
        #: the preset's name ("source" for the default arm), or the YAML's arm name: a model records it
        self.robot_name = robot or (self.arm.name if robot_config else "source")
        try:
            self.q_home = home_joints(self.arm)
        except UnreachablePose as err:
            raise ValueError(f"{arm_name}: the home pose (hand at {HOME_HAND_POSITION} m pointing down) has no "
                             f"IK solution within the joint limits ({err.reason})") from None
        self.action_mode = ACTION_MODES[action_mode](**mode_kwargs)
        self.render_mode = render_mode
        self.render_size = (int(render_width), int(render_height))
        self.terminate_on_success = terminate_on_success
        self.timing_info = timing_info
        self.obs_mode, self.image_size, self.camera = obs_mode, (int(image_size[0]), int(image_size[1])), camera
        self.sim = Simulator(self.arm, gui=render_mode == "human", physics_hz=physics_hz,
                             control_period=control_period, setpoint_period=setpoint_period,
                             servo_ramp=servo_ramp, solver_iterations=int(solver_iterations))
        self.robot = Robot(self.arm, self.sim, interpolation=interpolation)
        self.task = task_cls(sim=self.sim, reward_type=reward_type, ik_penalty=ik_penalty, **task_kwargs)
        try:
            self.task.check_reachable(self.arm)
        except ValueError as err:
            self.sim.close()
            raise ValueError(f"{arm_name}: {err}") from None
        #: the layout of the ``observation`` vector: the robot's fields, then the task's
        self.obs_table = ObservationTable(_robot_fields(self.arm) + tuple(self.task.obs_fields))
        self._noise_rows = {kind: self.obs_table.rows(kind) for kind in ("position", "velocity")}
        self._episode_rng: np.random.Generator | None = None
        self._drawn: dict = {}
        self._episode_camera = camera
        self._episode_rng_source: np.random.Generator | None = None   # the np_random it was derived from
        self._obs_noise: list[tuple[np.ndarray, float]] = []    # (rows, std) of this episode's noise
        ball_factors = [f for f in self.randomization.ranges if f.startswith("ball_")]
        if ball_factors and not hasattr(self.task, "build_ball_sizes"):
            self.sim.close()
            raise ValueError(f"randomize: task {type(self.task).__name__} has no ball to vary "
                             f"(factor {ball_factors[0]!r})")
        if "ball_radius" in self.randomization:
            self.task.build_ball_sizes(self.randomization.radius_levels())  # type: ignore[attr-defined]
        self.action_space = self.action_mode.space
        self.observation_space = self._observation_space()
        self._initial_state = self._settled_start()
        self._closed = False

    def _observation_space(self) -> spaces.Dict:
        goal = spaces.Box(-10.0, 10.0, shape=(3,), dtype=np.float32)
        high = self.obs_table.bounds()
        parts = {}
        if self.obs_mode != "rgb":
            parts["observation"] = spaces.Box(-high, high, dtype=np.float32)
        if self.obs_mode != "state":
            w, h = self.image_size
            parts["image"] = spaces.Box(0, 255, shape=(h, w, 3), dtype=np.uint8)  # type: ignore[arg-type]
        return spaces.Dict({**parts, "achieved_goal": goal, "desired_goal": goal})

    def _settled_start(self):
        """The start state of every episode: the arm at home, settled under its motors (the
        integral loop has taken up gravity), so an episode's first motion starts without a
        torque jump; the task's objects where a first draw puts them."""
        self.robot.reset(self.q_home)
        self.task.reset(np.random.default_rng(0))
        self.robot.hold(SETTLE_TIME)
        return self.sim.snapshot()

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        if options:
            raise ValueError(f"unknown reset options {sorted(map(str, options))}; this env takes none")
        super().reset(seed=seed)
        self.sim.restore(self._initial_state)
        self.robot.q_cmd = self.q_home.copy()
        info: dict = {"is_success": False, "sim_time": 0.0}
        if self.randomization.enabled:
            info["randomization"] = self._randomize(seed)
        self.task.reset(self.np_random)
        obs = self._public(self._get_obs())
        return obs, _numpy_scalars(info)

    def step(self, action):
        action = self._check_action(action)
        if self._drawn:                                            # action noise, in the mode's own terms
            action = self.action_mode.disturb(action, self._drawn, self._episode_rng)
        with self.robot.metered() as motors:
            info = self.action_mode.apply(action, self.robot)      # act and simulate
        info.update(motors)                                        # what the motors did
        obs = self._get_obs()                                      # observe
        reward, terminated, info = self._judge(obs, info)          # judge
        return self._public(obs), reward, terminated, False, _numpy_scalars(info)

    def compute_reward(self, achieved_goal, desired_goal, info):
        """Vectorised reward (see the class docstring); ``info`` a dict or array of dicts."""
        return self.task.compute_reward(achieved_goal, desired_goal, info)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.sim.render(*self.render_size)
        return None

    def observe(self) -> dict:
        """The observation of the present state, as :meth:`reset` and :meth:`step` return it."""
        return self._public(self._get_obs())

    def state_vector(self) -> np.ndarray:
        """The state vector of the present state (``observation``'s layout, without observation
        noise) in every ``obs_mode``: what a scripted reference reads where the observation is
        an image alone (``obs_mode="rgb"``)."""
        return self._state_vector()

    @contextlib.contextmanager
    def every_control_period(self, callback: Callable[[], object]):
        """Call ``callback()`` at the end of every control period simulated inside the block,
        e.g. ``frames.append(env.render())`` for a video of the motion within a step."""
        with self.sim.every_control_period(callback):
            yield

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
        """Every reading (the state vector always: the reward needs it), the image if asked."""
        full = {"observation": self._state_vector(),
                "achieved_goal": self.task.achieved_goal().astype(np.float32),
                "desired_goal": np.asarray(self.task.goal, dtype=np.float32)}
        if self.obs_mode != "state":
            full["image"] = self.sim.render(*self.image_size, **self._episode_camera)
        return full

    def _state_vector(self) -> np.ndarray:
        q, qd = self.robot.joints()
        T = self.robot.hand_pose()
        parts = {"joints": q, "joint_velocities": qd, "hand": T[:3, 3], "hand_x": T[:3, 0], "hand_z": T[:3, 2],
                 "opening": self.robot.gripper_opening(), **self.task.observe(T)}
        return self.obs_table.assemble(parts)

    def _public(self, full: dict) -> dict:
        """What the agent sees: all of it, except the state vector in obs_mode "rgb"; under
        observation noise the state vector with fresh noise on its position and velocity rows
        (the goals stay exact: the reward is judged on the true state)."""
        if self.obs_mode == "rgb":
            return {k: v for k, v in full.items() if k != "observation"}
        if self._obs_noise:
            vector = full["observation"].copy()
            for rows, std in self._obs_noise:
                vector[rows] += self._episode_rng.normal(0.0, std, rows.size).astype(np.float32)  # type: ignore[union-attr]
            full = {**full, "observation": vector}
        return full

    def _randomize(self, seed: int | None) -> dict:
        """Draw this episode's factors from the env's randomization generator (seeded from
        ``reset(seed=)``, apart from the task's, so the task's draws are the fixed world's) and
        apply them through the simulator; returns the values drawn. A generator given through
        Gymnasium's ``np_random`` setter has no seed (``np_random_seed`` -1): its state stands in
        for one, read without drawing from it."""
        if seed is not None or self._episode_rng is None or self._episode_rng_source is not self.np_random:
            known = self.np_random_seed >= 0
            entropy = [int(self.np_random_seed)] if known else _state_words(self.np_random.bit_generator.state)
            self._episode_rng = np.random.default_rng([*entropy, 0x52414E44])
            self._episode_rng_source = self.np_random
        drawn = self.randomization.sample(self._episode_rng)
        scene, task = self.sim.scene, self.task
        if "ball_radius" in drawn:
            task.use_ball_size(drawn["ball_radius"])  # type: ignore[attr-defined]
        spec = task.ball_spec  # type: ignore[attr-defined]
        ball = {name: getattr(spec, name) * drawn[f"ball_{name}_scale"]
                for name in ("mass", "lateral_friction", "rolling_friction", "spinning_friction")
                if f"ball_{name}_scale" in drawn}
        if "ball_restitution" in drawn:
            ball["restitution"] = drawn["ball_restitution"]
        if ball:
            scene.set_dynamics(task.ball, **ball)  # type: ignore[attr-defined]
        if "link_mass_scale" in drawn or "joint_damping" in drawn:
            scene.set_arm_dynamics(drawn.get("link_mass_scale", 1.0), drawn.get("joint_damping"))
        if "motor_gain_scale" in drawn or "motor_force_scale" in drawn:
            self.sim.set_motor_scales(drawn.get("motor_gain_scale", 1.0), drawn.get("motor_force_scale", 1.0))
        if "latency" in drawn:
            self.sim.set_latency(drawn["latency"])
        self._episode_camera = {**self.camera,
                                "yaw": self.camera["yaw"] + drawn.get("camera_yaw", 0.0),
                                "pitch": self.camera["pitch"] + drawn.get("camera_pitch", 0.0),
                                "distance": self.camera["distance"] + drawn.get("camera_distance", 0.0)}
        self._drawn = drawn
        self._obs_noise = [(rows, drawn[f"obs_{kind}_noise"]) for kind, rows in self._noise_rows.items()
                           if drawn.get(f"obs_{kind}_noise", 0.0) > 0 and rows.size]
        return dict(drawn)

    def _judge(self, obs: dict, info: dict):
        ball, goal = obs["achieved_goal"].tolist(), obs["desired_goal"].tolist()
        vector, slices = obs["observation"], self.obs_table.slices
        self.task.step_info({f.name: vector[slices[f.name]] for f in self.task.obs_fields}, info)
        info["ik_branch_name"] = BRANCH_NAMES[info["ik_branch"]] if info.get("ik_branch", -1) >= 0 else ""
        success = self.task.step_success(ball, goal)
        info["is_success"] = success
        if not self.timing_info:
            info.pop("planning_time", None)
        reward = self.task.step_reward(ball, goal, info)    # == compute_reward (tested), in floats
        terminated = (success and self.terminate_on_success) or self.action_mode.one_shot
        return reward, terminated, info


#: The name of the first release's class, kept for code that imports it.
Arm6RBallGraspEnv = Arm6RTaskEnv

_NO_COPY = ("an arm6r-gym env owns a live PyBullet world and cannot be copied or pickled; "
            "pass a constructor instead, e.g. lambda: gym.make(env_id, **kwargs) (as SubprocVecEnv "
            "and gymnasium.make_vec take)")

#: Largest render image side, pixels (TinyRenderer allocates width × height × 4 bytes twice).
MAX_RENDER_SIDE = 4096


def _arm(robot: str | None, robot_config) -> tuple[Arm6R, str]:
    """The arm of ``robot=`` (a preset's name) or ``robot_config=`` (a YAML path), and how
    errors name it."""
    if robot is not None and robot_config:
        raise ValueError(f"give robot= or robot_config=, not both (got robot={robot!r}, robot_config={robot_config!r})")
    if robot is not None:
        checks.choice("robot", robot, list(PRESETS))
        return Arm6R.preset(robot), f"robot {robot!r}"
    if robot_config:
        return Arm6R.from_yaml(robot_config), f"{robot_config}"
    return Arm6R.default(), "the default arm"


def _robot_fields(arm: Arm6R) -> tuple:
    """The robot's observation fields; an arm whose joints turn past ±π (a UR arm's ±360°)
    gets the joints' bound widened to its limits."""
    turn = float(np.abs(arm.limits).max())
    if turn <= np.pi:
        return ROBOT_FIELDS
    return tuple(dataclasses.replace(f, bound=turn + 0.1) if f.name == "joints" else f for f in ROBOT_FIELDS)


def _check_make_kwargs(*, control_period, physics_hz, ik_penalty, render_width, render_height,
                       setpoint_period, solver_iterations, flags) -> None:
    """Every numeric ``gym.make`` argument checked before anything is built; the error names it."""
    checks.number("control_period", control_period, low=0, high=1.0, low_open=True, unit=" seconds")
    checks.number("physics_hz", physics_hz, low=10, high=10_000)
    checks.number("ik_penalty", ik_penalty, low=0)
    checks.integer("solver_iterations", solver_iterations, 1, 1000)
    checks.integer("render_width", render_width, 1, MAX_RENDER_SIDE)
    checks.integer("render_height", render_height, 1, MAX_RENDER_SIDE)
    if setpoint_period is not None:
        checks.number("setpoint_period", setpoint_period, low=0, high=float(control_period), low_open=True,
                      unit=" s (or None)")
    for name, value in flags.items():
        checks.flag(name, value)


def _check_camera(camera: dict | None) -> dict:
    """The camera options over the default, each checked: ``target`` three finite numbers (m),
    ``distance`` in (0, 100] m, ``yaw`` and ``pitch`` finite angles (degrees)."""
    if camera is not None and not isinstance(camera, dict):
        raise TypeError(f"camera must be a dict of {', '.join(DEFAULT_CAMERA)}, got {type(camera).__name__}")
    out = {**DEFAULT_CAMERA, **(camera or {})}
    unknown = set(out) - set(DEFAULT_CAMERA)
    if unknown:
        raise TypeError(f"camera has no option {sorted(unknown)[0]!r} (options: {', '.join(DEFAULT_CAMERA)})")
    target = out["target"]
    if not isinstance(target, (tuple, list, np.ndarray)) or len(target) != 3:
        raise TypeError(f"camera target must be 3 numbers (x, y, z in m), got {target!r}")
    out["target"] = tuple(checks.number(f"camera target[{i}]", v) for i, v in enumerate(target))
    out["distance"] = checks.number("camera distance", out["distance"], low=0, high=100, low_open=True, unit=" m")
    out["yaw"] = checks.number("camera yaw", out["yaw"])
    out["pitch"] = checks.number("camera pitch", out["pitch"])
    return out


def _numpy_scalars(info: dict) -> dict:
    """``info`` with its bools, integers and floats as NumPy scalars of the same values
    (``np.bool_``, ``np.int64``, ``np.float64``; a nested dict's too; text as it is), as
    libraries that read a value's ``dtype`` take them (TorchRL's ``default_info_dict_reader``).
    ``np.float64`` is a ``float``; ``bool()``, ``int()`` and ``float()`` give the values back."""
    out = {}
    for key, value in info.items():
        if isinstance(value, dict):
            value = _numpy_scalars(value)
        elif isinstance(value, (bool, np.bool_)):
            value = np.bool_(value)
        elif isinstance(value, (int, np.integer)):
            value = np.int64(value)
        elif isinstance(value, (float, np.floating)):
            value = np.float64(value)
        out[key] = value
    return out


def _check_drawn_camera(camera: dict, randomization: Randomization) -> None:
    """Every camera a ``camera_distance`` draw can give stays inside the fixed camera's bounds
    (distance in (0, 100] m): ValueError naming the end of the range that leaves them."""
    if "camera_distance" in randomization:
        for end, offset in zip(("low", "high"), randomization.ranges["camera_distance"]):
            checks.number(f"camera distance {camera['distance']:g} m + randomize camera_distance {end} ({offset:+g})",
                          camera["distance"] + offset, low=0, high=100, low_open=True, unit=" m")


def _state_words(state) -> list[int]:
    """A NumPy bit generator's state (a nested dict of its name, ints and arrays) as
    non-negative integers in a fixed order, for seed entropy: the same state, the same words."""
    if isinstance(state, dict):
        return [w for key in sorted(state) for w in _state_words(state[key])]
    if isinstance(state, str):
        return [int.from_bytes(state.encode(), "little")]
    if isinstance(state, np.ndarray):
        return [int(v) % 2**64 for v in state.ravel()]
    return [int(state) % 2**128] if isinstance(state, (int, np.integer)) else []


def task_class(task: str | type[Task]) -> type[Task]:
    """The :class:`Task` subclass named by a row of ``registry.TASKS``, or ``task`` itself."""
    if isinstance(task, type) and issubclass(task, Task):
        return task
    if task not in TASKS:
        raise ValueError(f"task must be one of {sorted(TASKS)} or a Task subclass, got {task!r}")
    module, _, name = TASKS[task].cls.partition(":")
    return getattr(importlib.import_module(module), name)


def _options(owner: str, cls, given: dict | None, reserved: tuple[str, ...] = ()) -> dict:
    """``given`` checked against the keywords of ``cls``: an option it does not have (or one
    the env sets itself) is a TypeError naming it and listing the options."""
    if given is not None and not isinstance(given, dict):
        raise TypeError(f"{owner} options must be a dict, got {type(given).__name__}")
    params = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    settable = [p for p in params if p not in reserved]
    for name in given or {}:
        if name not in settable:
            raise TypeError(f"{owner} has no option {name!r} (options: {', '.join(settable) or 'none'})")
    return dict(given or {})


def _mode_kwargs(action_mode: str, explicit: dict | None, **shortcuts) -> dict:
    """The action mode's constructor arguments: ``action_mode_kwargs`` plus the shortcuts
    (frame, orientation, variable_duration, n_points) that were given. The mode's class
    decides what it accepts: an option it does not have is a TypeError naming it."""
    if explicit is not None and not isinstance(explicit, dict):
        raise TypeError(f"action_mode_kwargs must be a dict, got {type(explicit).__name__}")
    kwargs = dict(explicit or {})
    for name, value in shortcuts.items():
        if value is not None:
            if name in kwargs:
                raise TypeError(f"{name} given both directly and in action_mode_kwargs")
            kwargs[name] = value
    return _options(f"action mode {action_mode}", ACTION_MODES[action_mode], kwargs)


def _fill_docstring():
    rows = "\n    ".join(observation.markdown_table().splitlines())
    tables = {m: "\n    ".join(ACTION_MODES[m].TABLE.splitlines()) for m in ACTION_MODES}
    Arm6RTaskEnv.__doc__ = Arm6RTaskEnv.__doc__.format(obs=rows, **tables)


_fill_docstring()

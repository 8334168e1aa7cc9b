"""The env's checks: every make-time keyword (:class:`~arm6r_gym.envs.settings.EnvSettings`)
before anything is built, the options of the task's and the action mode's classes, the arm,
``reset`` options and each action. Every error is a ``ValueError`` or ``TypeError`` that
names what was wrong; nothing here touches a simulator.
"""

from __future__ import annotations

import importlib
import inspect

import numpy as np

from arm6r_gym import checks
from arm6r_gym.envs.actions import ACTION_MODES
from arm6r_gym.envs.randomize import Randomization
from arm6r_gym.envs.registry import TASKS
from arm6r_gym.envs.robot import HOME_HAND_POSITION, home_joints
from arm6r_gym.envs.settings import DEFAULT_CAMERA, OBS_MODES, EnvSettings
from arm6r_gym.envs.tasks import Task
from arm6r_gym.kinematics import UnreachablePose
from arm6r_gym.robot import PRESETS, Arm6R

__all__ = ["MAX_RENDER_SIDE", "action", "arm", "camera", "home", "mode_kwargs", "options", "reset_options",
           "settings", "task_class", "task_factors"]

#: Largest render image side, pixels (TinyRenderer allocates width × height × 4 bytes twice).
MAX_RENDER_SIDE = 4096


def settings(s: EnvSettings, render_modes: list[str]) -> tuple[dict, Randomization]:
    """Check every keyword that needs no world: the action mode, render mode, numbers, flags,
    observation mode, image size and camera, and the randomization (its camera offsets kept
    inside the camera's bounds). Returns the camera (the default filled in) and the
    randomization."""
    checks.choice("action_mode", s.action_mode, sorted(ACTION_MODES))
    if s.render_mode is not None and s.render_mode not in render_modes:
        raise ValueError(f"render_mode must be one of {render_modes} or None, got {s.render_mode!r}")
    sim = s.sim
    checks.number("control_period", sim.control_period, low=0, high=1.0, low_open=True, unit=" seconds")
    checks.number("physics_hz", sim.physics_hz, low=10, high=10_000)
    checks.number("ik_penalty", s.ik_penalty, low=0)
    checks.integer("solver_iterations", sim.solver_iterations, 1, 1000)
    checks.integer("render_width", s.render_width, 1, MAX_RENDER_SIDE)
    checks.integer("render_height", s.render_height, 1, MAX_RENDER_SIDE)
    if sim.setpoint_period is not None:
        checks.number("setpoint_period", sim.setpoint_period, low=0, high=float(sim.control_period), low_open=True,
                      unit=" s (or None)")
    for name, value in (("terminate_on_success", s.terminate_on_success), ("timing_info", s.timing_info),
                        ("servo_ramp", sim.servo_ramp)):
        checks.flag(name, value)
    checks.choice("obs_mode", s.obs_mode, OBS_MODES)
    size = s.image_size
    if (not isinstance(size, (tuple, list)) or len(size) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) and 8 <= v <= 1024 for v in size)):
        raise ValueError(f"image_size must be (width, height), integers in [8, 1024], got {size!r}")
    cam = camera(s.camera)
    randomization = Randomization(s.randomize)
    if "camera_distance" in randomization:
        for end, offset in zip(("low", "high"), randomization.ranges["camera_distance"]):
            checks.number(f"camera distance {cam['distance']:g} m + randomize camera_distance {end} ({offset:+g})",
                          cam["distance"] + offset, low=0, high=100, low_open=True, unit=" m")
    return cam, randomization


def camera(given: dict | None) -> dict:
    """The camera options over the default, each checked: ``target`` three finite numbers (m),
    ``distance`` in (0, 100] m, ``yaw`` and ``pitch`` finite angles (degrees)."""
    if given is not None and not isinstance(given, dict):
        raise TypeError(f"camera must be a dict of {', '.join(DEFAULT_CAMERA)}, got {type(given).__name__}")
    out = {**DEFAULT_CAMERA, **(given or {})}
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


def task_class(task: str | type[Task]) -> type[Task]:
    """The :class:`Task` subclass named by a row of ``registry.TASKS``, or ``task`` itself."""
    if isinstance(task, type) and issubclass(task, Task):
        return task
    if task not in TASKS:
        raise ValueError(f"task must be one of {sorted(TASKS)} or a Task subclass, got {task!r}")
    module, _, name = TASKS[task].cls.partition(":")
    return getattr(importlib.import_module(module), name)


def options(owner: str, cls, given: dict | None, reserved: tuple[str, ...] = ()) -> dict:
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


def mode_kwargs(s: EnvSettings) -> dict:
    """The action mode's constructor arguments: ``action_mode_kwargs`` plus the shortcuts
    (frame, orientation, variable_duration, n_points) that were given. The mode's class
    decides what it accepts: an option it does not have is a TypeError naming it."""
    explicit = s.action_mode_kwargs
    if explicit is not None and not isinstance(explicit, dict):
        raise TypeError(f"action_mode_kwargs must be a dict, got {type(explicit).__name__}")
    kwargs = dict(explicit or {})
    shortcuts = {"frame": s.frame, "orientation": s.orientation, "variable_duration": s.variable_duration,
                 "n_points": s.n_points}
    for name, value in shortcuts.items():
        if value is not None:
            if name in kwargs:
                raise TypeError(f"{name} given both directly and in action_mode_kwargs")
            kwargs[name] = value
    return options(f"action mode {s.action_mode}", ACTION_MODES[s.action_mode], kwargs)


def arm(robot: str | None, robot_config) -> tuple[Arm6R, str]:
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


def home(arm6r: Arm6R, arm_name: str) -> np.ndarray:
    """The arm's home joints (:func:`~arm6r_gym.envs.robot.home_joints`), or the ValueError
    that says the home pose is out of its reach."""
    try:
        return home_joints(arm6r)
    except UnreachablePose as err:
        raise ValueError(f"{arm_name}: the home pose (hand at {HOME_HAND_POSITION} m pointing down) has no "
                         f"IK solution within the joint limits ({err.reason})") from None


def task_factors(task_cls: type[Task], randomization: Randomization) -> None:
    """A ball factor of the randomization is one the task applies (:attr:`Task.randomizes`)."""
    missing = [f for f in randomization.ranges if f.startswith("ball_") and f not in task_cls.randomizes]
    if missing:
        raise ValueError(f"randomize: task {task_cls.__name__} has no ball to vary (factor {missing[0]!r})")


def reset_options(given) -> None:
    """``reset(options=...)``: None or an empty dict (the env takes no reset options)."""
    if given is not None and not isinstance(given, dict):
        raise TypeError(f"options must be a dict or None, got {type(given).__name__}")
    if given:
        raise ValueError(f"unknown reset options {sorted(map(str, given))}; this env takes none")


def action(given, shape: tuple[int, ...]) -> np.ndarray:
    """The action as float64 clipped to [-1, 1]; ValueError for another shape, a non-number
    or a NaN or infinite entry (nothing is simulated then)."""
    try:
        a = np.asarray(given)
    except (TypeError, ValueError) as err:
        raise ValueError(f"action must be an array of numbers: {err}") from None
    if a.dtype.kind not in "biuf":
        raise ValueError(f"action must hold real numbers, got dtype {a.dtype}")
    a = a.astype(np.float64)
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action contains NaN or infinite entries: {a.tolist()}; "
                         "the simulation was not touched")
    return np.clip(a, -1.0, 1.0)

"""The make-time keywords of an env, as one record: :class:`EnvSettings`, with the simulator's
options grouped in :class:`SimSettings`.

``gym.make(env_id, physics_hz=480, ...)`` takes them flat, as always; the env gathers them
into an :class:`EnvSettings` (:meth:`EnvSettings.from_call`) and keeps it as
``env.unwrapped.settings``. Each field's ``doc`` is the keyword's reference: the docs page
``docs/environments/arguments.md`` is generated from it (:func:`markdown_table`), and the
env's signature (:data:`SIGNATURE`) from the fields, so a keyword, its default and its
description live in one place. The values are checked by :mod:`arm6r_gym.envs.validate`.
"""

from __future__ import annotations

import inspect
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

from arm6r_gym.sim import SOLVER_ITERATIONS, Simulator

__all__ = ["DEFAULT_CAMERA", "OBS_MODES", "SIGNATURE", "EnvSettings", "SimSettings", "keyword_fields",
           "markdown_table"]

#: What an observation holds: the state vector, a camera image, or both (goals always).
OBS_MODES = ("state", "rgb", "state+rgb")
#: The camera of image observations (Simulator.camera keywords): the workspace from the front left.
DEFAULT_CAMERA = {"target": (0.3, 0.0, 0.2), "distance": 1.1, "yaw": 50.0, "pitch": -30.0}


def setting(default: Any, doc: str) -> Any:
    """A field with its default and its reference text (Markdown, one paragraph)."""
    return field(default=default, metadata={"doc": doc})


@dataclass(frozen=True)
class SimSettings:
    """The simulator's options: rates, the setpoint feed and the constraint solver."""

    control_period: float = setting(0.05, "one decision of the low-level modes (EEDelta, JointDelta), s: in "
                                          "(0, 1] and a whole number of physics steps")
    physics_hz: float = setting(240.0, "the physics rate, Hz, in [10, 10000] (the motors' gain follows it)")
    setpoint_period: float | None = setting(None, "`None`: planned motions reach the motors as a setpoint every "
                                                  "physics step (the servo rate); 0.05 gives the 50 ms staircase, for "
                                                  "comparison only; at most `control_period`")
    servo_ramp: bool = setting(True, "a low-level target is fed as a straight-line ramp over its control period")
    solver_iterations: int = setting(SOLVER_ITERATIONS, "PyBullet's constraint-solver iterations per physics step, "
                                                        "an integer in [1, 1000]; fewer run faster, but the fingers "
                                                        "sink into the ball and it slips in the hand "
                                                        "([results](../results.md#cheaper-physics))")

    def build(self, arm, gui: bool = False) -> Simulator:
        """The simulator of ``arm`` under these options (``gui``: the PyBullet GUI)."""
        return Simulator(arm, gui=gui, physics_hz=self.physics_hz, control_period=self.control_period,
                         setpoint_period=self.setpoint_period, servo_ramp=self.servo_ramp,
                         solver_iterations=int(self.solver_iterations))


@dataclass(frozen=True)
class EnvSettings:
    """Every make-time keyword of an env, in the order of the env's signature."""

    task: str | type = setting("Grasp", "a row of `registry.TASKS` (`\"Grasp\"`, `\"OverWall\"`, `\"Place\"`, "
                                        "`\"Intercept\"`) or a `Task` subclass; each id sets it")
    action_mode: str = setting("ViaPoint", "`\"ViaPoint\"`, `\"ViaSequence\"`, `\"EEDelta\"` or `\"JointDelta\"`; "
                                           "each id sets it")
    reward_type: str = setting("sparse", "`\"sparse\"` or `\"dense\"`; each id sets it (the `Dense` suffix)")
    interpolation: str = setting("quintic", "the joint trajectory: the source's `\"cubic\"` or `\"quintic\"`, or "
                                            "`\"spline\"` (a C² cubic spline through all via-points, at rest at "
                                            "both ends)")
    render_mode: str | None = setting(None, "`\"rgb_array\"` (headless TinyRenderer) or `\"human\"` (the PyBullet "
                                            "GUI; needs a display)")
    frame: str | None = setting(None, "ViaPoint shortcut of `action_mode_kwargs`: `\"world\"` (the mode's default) "
                                      "or `\"hand\"`")
    orientation: str | None = setting(None, "ViaPoint shortcut: `\"top_down\"` (the mode's default) or `\"full\"`")
    variable_duration: bool | None = setting(None, "ViaPoint shortcut: a duration entry per via-point")
    n_points: int | None = setting(None, "ViaSequence shortcut: the number of via-points K (3 by default), in "
                                         "[1, 100]")
    action_mode_kwargs: dict | None = setting(None, "options of the action mode's class, e.g. `{\"duration\": 1.5}` "
                                                    "for ViaPoint; an option the mode does not have, or one given "
                                                    "both here and as a shortcut, is a `TypeError` naming it")
    task_kwargs: dict | None = setting(None, "options of the task's class (e.g. `{\"lift_height\": 0.2}`); an "
                                             "unknown one is a `TypeError` naming it")
    robot: str | None = setting(None, "a preset arm: `\"source\"` (the default arm), `\"ur3e\"`, `\"ur5e\"` or "
                                      "`\"ur10e\"` (configs/robot/, [the UR5e how-to](../howto/ur5e.md))")
    robot_config: str | Path | None = setting(None, "the path of a robot YAML instead of a preset (not both)")
    sim: SimSettings = field(default_factory=SimSettings, metadata={"group": SimSettings})
    ik_penalty: float = setting(0.1, "subtracted from the reward on a step whose via-point or target had no IK "
                                     "solution; ≥ 0")
    terminate_on_success: bool = setting(True, "end the episode on success")
    render_width: int = setting(480, "width of rendered frames, pixels, an integer in [1, 4096]")
    render_height: int = setting(360, "height of rendered frames, pixels, an integer in [1, 4096]")
    timing_info: bool = setting(False, "add `planning_time` (wall seconds of IK and planning) to `info`; off by "
                                       "default: wall-clock time makes the infos of identical runs differ")
    obs_mode: str = setting("state", "`\"state\"`, `\"rgb\"` (a camera image instead of the state vector) or "
                                     "`\"state+rgb\"`; the image is `uint8` (H, W, 3) under the key `image`, the goals "
                                     "stay ([image observations](../howto/rgb-observations.md))")
    image_size: tuple[int, int] = setting((84, 84), "the image observation's (width, height), integers in "
                                                    "[8, 1024]")
    camera: dict | None = setting(None, "the image observation's camera: any of `target` (m), `distance` (m, in "
                                        "(0, 100]), `yaw`, `pitch` (degrees); default the workspace from the front "
                                        "left, " + ", ".join(f"`{k}={v}`" for k, v in DEFAULT_CAMERA.items()))
    randomize: str | Path | dict | None = setting("none", "domain randomization: a preset (`\"none\"`, `\"mild\"`, "
                                                          "`\"strong\"`), a dict `{factor: [low, high]}` or a YAML "
                                                          "file ([how-to](../howto/randomization.md))")

    @classmethod
    def from_call(cls, *args, **keywords) -> EnvSettings:
        """The settings of a call ``Arm6RTaskEnv(*args, **keywords)``: bound as Python binds a
        signature (an unknown keyword is a ``TypeError`` naming it), the simulator's grouped."""
        try:
            given = SIGNATURE.bind(*args, **keywords).arguments
        except TypeError as err:
            raise TypeError(f"Arm6RTaskEnv.__init__() {err}") from None
        sim = {f.name: given.pop(f.name) for f in fields(SimSettings) if f.name in given}
        return cls(**given, sim=SimSettings(**sim))


def keyword_fields() -> list:
    """Every keyword's field, in the signature's order (the simulator's in place of ``sim``)."""
    out: list = []
    for f in fields(EnvSettings):
        out += fields(f.metadata["group"]) if "group" in f.metadata else [f]
    return out


def _signature() -> inspect.Signature:
    return inspect.Signature([inspect.Parameter(f.name, inspect.Parameter.POSITIONAL_OR_KEYWORD,
                                                default=None if f.default is MISSING else f.default,
                                                annotation=f.type) for f in keyword_fields()])


#: The env's signature, from the fields (``Arm6RTaskEnv.__init__`` carries it with ``self``).
SIGNATURE = _signature()


def _shown(value) -> str:
    return f'"{value}"' if isinstance(value, str) else repr(value)


def markdown_table() -> str:
    """| keyword | default | meaning | rows of every keyword, for docs/environments/arguments.md."""
    rows = ["| keyword | default | meaning |", "|---|---|---|"]
    for f in keyword_fields():
        rows.append(f"| `{f.name}` | `{_shown(f.default)}` | {f.metadata['doc']} |")
    return "\n".join(rows)

"""Domain randomization: physical quantities of the world drawn anew for every episode.

Off by default (``randomize="none"``: every published number is that of the fixed world). An
env made with ``gym.make(id, randomize=...)`` takes a preset name (:data:`PRESETS`: ``"none"``,
``"mild"``, ``"strong"``), a dict ``{factor: [low, high]}`` or the path of a YAML file holding
one. At every reset each factor is drawn uniformly from its range (``latency`` as a whole
number of control periods) with a generator of the env's own, seeded from ``reset(seed=)``
(so the same seed gives the same world in any process, and the task's draws, the ball's
start and the goal, are those of the fixed world: a randomized run pairs episode by episode
with the nominal one; a generator set with Gymnasium's ``np_random`` setter, which has no
seed, is read for one); the drawn values are in the reset ``info["randomization"]``.

The factors (:data:`FACTORS`) and where they act:

* the ball: ``ball_radius`` (m; one of :data:`RADIUS_LEVELS` balls built when the env is
  made, the nearest to the draw: PyBullet cannot resize a body); ``ball_mass_scale``,
  ``ball_lateral_friction_scale``, ``ball_rolling_friction_scale``,
  ``ball_spinning_friction_scale`` (multiples of the task's own ball's: the rolling ball of
  the intercept task has a twentieth of the grasp ball's rolling friction); ``ball_restitution``;
* the arm: ``link_mass_scale`` (every moving link's mass and inertia times it),
  ``joint_damping`` (N·m·s/rad, viscous, every arm joint); the motors: ``motor_gain_scale``
  (position gain), ``motor_force_scale`` (torque bound);
* actuation: ``latency`` (control periods between a command and the motors acting on it, the
  gripper's included); action noise in physical units, the standard deviation of Gaussian
  noise on what the action commands, which each action mode maps onto its own entries
  (:meth:`~arm6r_gym.envs.actions.ActionMode.noise_terms`), so one preset is the same
  disturbance in every mode: ``action_position_noise`` (m of hand position: a via-point's,
  an EEDelta step's displacement), ``action_rotation_noise`` (rad of hand rotation: a
  via-point's yaw, an EEDelta step's yaw change), ``action_joint_noise`` (rad of joint angle:
  a JointDelta step's), ``action_duration_noise`` (s of a via-point segment's duration, where
  the action sets it). The gripper entries stay exact; the disturbed command is not clipped
  back into the action box. The old ``action_noise`` (in [-1, 1] units, a different size in
  every mode) is refused, naming these;
* observation: ``obs_position_noise`` (m, on every position row of the state vector: hand,
  ball, ball-from-hand, the wall's pose) and ``obs_velocity_noise`` (m/s and rad/s, on the
  velocity rows), Gaussian, fresh at every observation. The goals (``achieved_goal``,
  ``desired_goal``) stay exact: the reward and success are judged on the true ball;
* the camera of image observations: ``camera_yaw``, ``camera_pitch`` (degrees) and
  ``camera_distance`` (m), offsets from the env's camera.

The reference planner is a reference, not a learner: it reads the true ball radius of the
episode (the task's), never the hidden physics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["FACTORS", "PRESETS", "RADIUS_LEVELS", "RETIRED", "Factor", "Randomization", "markdown_table"]


@dataclass(frozen=True)
class Factor:
    """One randomizable quantity: its nominal value, the range any draw may take (a range
    outside it is refused at make time), its unit and what it is."""

    nominal: float
    low: float
    high: float
    unit: str
    doc: str
    integer: bool = False
    low_open: bool = False


#: Every factor, by name.
FACTORS: dict[str, Factor] = {
    "ball_radius": Factor(0.025, 0.015, 0.035, "m", "ball radius (the nearest of the built sizes)"),
    "ball_mass_scale": Factor(1.0, 0.0, 20.0, "×", "the ball's mass", low_open=True),
    "ball_lateral_friction_scale": Factor(1.0, 0.0, 5.0, "×", "the ball's lateral friction coefficient"),
    "ball_rolling_friction_scale": Factor(1.0, 0.0, 50.0, "×", "the ball's rolling friction coefficient"),
    "ball_spinning_friction_scale": Factor(1.0, 0.0, 50.0, "×", "the ball's spinning friction coefficient"),
    "ball_restitution": Factor(0.0, 0.0, 1.0, "", "ball's restitution"),
    "link_mass_scale": Factor(1.0, 0.0, 10.0, "×", "every moving link's mass and inertia", low_open=True),
    "joint_damping": Factor(0.05, 0.0, 10.0, "N·m·s/rad", "viscous damping of every arm joint"),
    "motor_gain_scale": Factor(1.0, 0.0, 10.0, "×", "the arm motors' position gain", low_open=True),
    "motor_force_scale": Factor(1.0, 0.0, 10.0, "×", "the arm motors' torque bound", low_open=True),
    "latency": Factor(0, 0, 10, "control periods", "actuation latency", integer=True),
    "action_position_noise": Factor(0.0, 0.0, 0.05, "m", "std of Gaussian noise on the commanded hand position"),
    "action_rotation_noise": Factor(0.0, 0.0, 0.5, "rad", "std of Gaussian noise on the commanded hand rotation"),
    "action_joint_noise": Factor(0.0, 0.0, 0.5, "rad", "std of Gaussian noise on the commanded joint angles"),
    "action_duration_noise": Factor(0.0, 0.0, 0.05, "s", "std of Gaussian noise on a commanded segment duration"),
    "obs_position_noise": Factor(0.0, 0.0, 0.1, "m", "std of Gaussian noise on the position rows"),
    "obs_velocity_noise": Factor(0.0, 0.0, 1.0, "m/s, rad/s", "std of Gaussian noise on the velocity rows"),
    "camera_yaw": Factor(0.0, -45.0, 45.0, "deg", "camera yaw offset (image observations)"),
    "camera_pitch": Factor(0.0, -30.0, 30.0, "deg", "camera pitch offset (image observations)"),
    "camera_distance": Factor(0.0, -0.5, 0.5, "m", "camera distance offset (image observations)"),
}

#: The presets: "mild" about what a careful model of a real arm gets wrong (no actuation
#: latency: a model of the controller knows its delay), "strong" two to five times that, with
#: up to two control periods of latency. The action noise's joint std is twice its position
#: std in rad per m: a joint step of 0.004 rad on each joint moves the hand about 2 mm on each
#: axis at the home pose.
PRESETS: dict[str, dict[str, tuple[float, float]]] = {
    "none": {},
    "mild": {
        "ball_radius": (0.023, 0.027), "ball_mass_scale": (0.8, 1.2), "ball_lateral_friction_scale": (0.8, 1.2),
        "ball_rolling_friction_scale": (0.75, 1.25), "ball_spinning_friction_scale": (0.75, 1.25),
        "ball_restitution": (0.0, 0.1), "link_mass_scale": (0.95, 1.05), "joint_damping": (0.03, 0.08),
        "motor_gain_scale": (0.9, 1.1), "motor_force_scale": (0.9, 1.1),
        "action_position_noise": (0.0, 0.002), "action_rotation_noise": (0.0, 0.01),
        "action_joint_noise": (0.0, 0.004), "action_duration_noise": (0.0, 0.01),
        "obs_position_noise": (0.0, 0.002), "obs_velocity_noise": (0.0, 0.01),
        "camera_yaw": (-2.0, 2.0), "camera_pitch": (-2.0, 2.0), "camera_distance": (-0.02, 0.02),
    },
    "strong": {
        "ball_radius": (0.02, 0.03), "ball_mass_scale": (0.4, 4.0), "ball_lateral_friction_scale": (0.5, 1.5),
        "ball_rolling_friction_scale": (0.0, 5.0), "ball_spinning_friction_scale": (0.0, 5.0),
        "ball_restitution": (0.0, 0.3), "link_mass_scale": (0.8, 1.2), "joint_damping": (0.0, 0.5),
        "motor_gain_scale": (0.7, 1.3), "motor_force_scale": (0.7, 1.3), "latency": (0, 2),
        "action_position_noise": (0.0, 0.005), "action_rotation_noise": (0.0, 0.03),
        "action_joint_noise": (0.0, 0.01), "action_duration_noise": (0.0, 0.03),
        "obs_position_noise": (0.0, 0.005), "obs_velocity_noise": (0.0, 0.05),
        "camera_yaw": (-5.0, 5.0), "camera_pitch": (-5.0, 5.0), "camera_distance": (-0.05, 0.05),
    },
}

#: How many ball sizes an env randomizing ``ball_radius`` builds, evenly over its range.
RADIUS_LEVELS = 5

#: Factors that are no more, and what replaced them (named in the error that refuses them).
RETIRED: dict[str, str] = {
    "action_noise": ("was a std in the action box's [-1, 1] units, a different disturbance in every action mode "
                     "(0.02 was up to 9 mm on a ViaPoint, 0.4 mm on an EEDelta step); give it in physical units "
                     "instead: action_position_noise (m of hand position), action_rotation_noise (rad of hand "
                     "rotation), action_joint_noise (rad of joint angle), action_duration_noise (s of a segment's "
                     "duration); docs/howto/randomization.md has each mode's mapping"),
}


class Randomization:
    """A checked set of factor ranges: ``spec`` a preset name, a dict ``{factor: [low, high]}``
    (a single number: that value, fixed) or the path of a YAML file holding such a dict (or
    ``{preset: NAME}`` with overrides beside it)."""

    def __init__(self, spec: str | Path | dict | None = "none"):
        self.name, ranges = _resolve(spec)
        self.ranges: dict[str, tuple[float, float]] = {n: _check_range(n, r) for n, r in ranges.items()}

    @property
    def enabled(self) -> bool:
        return bool(self.ranges)

    def __contains__(self, factor: str) -> bool:
        return factor in self.ranges

    def __repr__(self) -> str:
        return f"Randomization({self.name!r}, {len(self.ranges)} factors)"

    def radius_levels(self) -> np.ndarray:
        """The ball radii an env builds for ``ball_radius`` (m), or none."""
        if "ball_radius" not in self.ranges:
            return np.zeros(0)
        low, high = self.ranges["ball_radius"]
        return np.unique(np.linspace(low, high, RADIUS_LEVELS))

    def sample(self, rng: np.random.Generator) -> dict[str, Any]:
        """One episode's values, in :data:`FACTORS` order (``latency`` an int)."""
        out: dict[str, Any] = {}
        for name in FACTORS:
            if name not in self.ranges:
                continue
            low, high = self.ranges[name]
            if FACTORS[name].integer:
                out[name] = int(rng.integers(int(low), int(high) + 1))
            else:
                out[name] = float(rng.uniform(low, high))
        if "ball_radius" in out:
            levels = self.radius_levels()
            out["ball_radius"] = float(levels[np.argmin(np.abs(levels - out["ball_radius"]))])
        return out


def _resolve(spec) -> tuple[str, dict]:
    if spec is None:
        return "none", {}
    if isinstance(spec, (str, Path)) and str(spec) in PRESETS:
        return str(spec), dict(PRESETS[str(spec)])
    if isinstance(spec, (str, Path)):
        path = Path(spec).expanduser()               # ~ as the shell and --out read it
        if not str(spec).strip() or (path.suffix.lower() not in (".yml", ".yaml", ".json") and not path.exists()):
            raise ValueError(f"randomize must be a preset ({', '.join(PRESETS)}), a dict of factor ranges or "
                             f"a YAML file, got {str(spec)!r}")
        if path.is_dir():
            raise ValueError(f"randomize file {str(spec)!r} is a folder, not a YAML file of factor ranges")
        if not path.is_file():
            raise ValueError(f"randomize file {str(spec)!r} does not exist")
        from arm6r_gym.yamlfile import load_yaml

        data = load_yaml(path)
        if not isinstance(data, dict):
            raise ValueError(f"randomize file {str(path)!r} must hold a mapping of factor ranges, "
                             f"got {type(data).__name__}")
        name, ranges = _resolve(dict(data))
        return str(path), ranges
    if not isinstance(spec, dict):
        raise TypeError(f"randomize must be a preset name, a dict or a YAML path, got {type(spec).__name__}")
    spec = dict(spec)
    base = spec.pop("preset", None)
    ranges = {}
    if base is not None:
        if not isinstance(base, str) or base not in PRESETS:
            raise ValueError(f"randomize preset must be one of {list(PRESETS)} (one name), got {base!r}")
        ranges.update(PRESETS[base])
    retired = [k for k in spec if k in RETIRED]
    if retired:
        raise ValueError(f"randomize factor {retired[0]!r} is no more: it {RETIRED[retired[0]]}")
    unknown = [k for k in spec if k not in FACTORS]
    if unknown:
        raise ValueError(f"randomize has no factor {unknown[0]!r} (factors: {', '.join(FACTORS)})")
    ranges.update(spec)
    return ("custom" if base is None else f"{base}+custom"), ranges


def _check_range(name: str, value) -> tuple[float, float]:
    f = FACTORS[name]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (value, value)
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ValueError(f"randomize factor {name!r} needs a range [low, high] (or one number), got {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(f"randomize factor {name!r}: the range {list(value)!r} must be two finite numbers")
    low, high = (_float(name, f, v, value) for v in value)
    if low > high:
        raise ValueError(f"randomize factor {name!r}: low {low:g} is above high {high:g}")
    if low < f.low or high > f.high or (f.low_open and low <= f.low):
        raise ValueError(f"randomize factor {name!r}: [{low:g}, {high:g}] leaves its allowed range "
                         f"{_allowed(f)} ({f.doc})")
    if f.integer and (low != int(low) or high != int(high)):
        raise ValueError(f"randomize factor {name!r} counts {f.unit}: the range needs whole numbers, "
                         f"got [{low:g}, {high:g}]")
    return low, high


def _float(name: str, f: Factor, v, value) -> float:
    """``v`` as a float; a non-finite one, or an integer too large for a float (a YAML file
    may hold one of any length), is a ValueError naming the factor and its allowed range."""
    try:
        out = float(v)
    except OverflowError:
        size = abs(int(v))
        digits = int(size.bit_length() * math.log10(2)) + 1     # no str(): Python caps its digits
        digits -= size < 10 ** (digits - 1)
        raise ValueError(f"randomize factor {name!r}: {'a negative' if v < 0 else 'an'} integer of {digits} digits "
                         "leaves its allowed range "
                         f"{_allowed(f)} ({f.doc})") from None
    if not math.isfinite(out):
        raise ValueError(f"randomize factor {name!r}: the range {list(value)!r} must be two finite numbers")
    return out


def _allowed(f: Factor) -> str:
    unit = f" {f.unit}" if f.unit and f.unit != "×" else ""
    return f"{'(' if f.low_open else '['}{f.low:g}, {f.high:g}]{unit}"


def markdown_table() -> str:
    """| factor | meaning | unit | nominal | allowed | mild | strong | rows, for the docs."""
    def rng(preset: str, name: str) -> str:
        r = PRESETS[preset].get(name)
        return "fixed" if r is None else f"[{r[0]:g}, {r[1]:g}]"

    rows = ["| factor | what it varies | unit | nominal | allowed | mild | strong |", "|---|---|---|---|---|---|---|"]
    for name, f in FACTORS.items():
        nominal = f"{f.nominal:g}"
        if name.endswith("_scale"):
            nominal = "1 (" + ("the task's ball" if name.startswith("ball_") else "nominal") + ")"
        allowed = f"{'(' if f.low_open else '['}{f.low:g}, {f.high:g}]"
        rows.append(f"| `{name}` | {f.doc} | {f.unit or '-'} | {nominal} | {allowed} | {rng('mild', name)} | "
                    f"{rng('strong', name)} |")
    return "\n".join(rows)

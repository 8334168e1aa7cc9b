"""The observation vector, defined once: a table of fields (name, size, bounds, meaning)
gives the vector's layout, its ``Box`` bounds, the docs' table with indices and named slices
(``SLICES["ball"]``) that policies and the env use instead of numbers. The robot's fields come
first, then the task's (:attr:`arm6r_gym.envs.tasks.Task.obs_fields`).

>>> SLICES["ball"], SIZE
(slice(22, 25, None), 31)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

__all__ = ["BALL_FIELDS", "FIELDS", "ROBOT_FIELDS", "SIZE", "SLICES", "ObsField", "ObservationTable",
           "assemble", "bounds", "markdown_table", "robot_fields"]


@dataclass(frozen=True)
class ObsField:
    name: str
    size: int
    bound: float          # the Box is [-bound, bound] for every entry of the field
    meaning: str
    #: what observation noise it takes under randomization: "position", "velocity" or none
    noise: str = ""


# Joint stops sit a little past ±π / ±90°, unit axes may round past 1: loose bounds, so a
# reading is never outside its Box (SB3 feeds Box values to the network unscaled).
#: What the robot reports, in every task.
ROBOT_FIELDS: tuple[ObsField, ...] = (
    ObsField("joints", 6, np.pi + 0.1, "joint angles q1..q6, rad"),
    ObsField("joint_velocities", 6, 100.0, "joint velocities, rad/s", noise="velocity"),
    ObsField("hand", 3, 10.0, "hand position (frame H), m", noise="position"),
    ObsField("hand_x", 3, 1.01, "hand x axis, the normal of the closing direction"),
    ObsField("hand_z", 3, 1.01, "hand approach axis z"),
    ObsField("opening", 1, 1.0, "gripper opening between the finger pads, m"),
)


def robot_fields(arm) -> tuple[ObsField, ...]:
    """The robot's fields for ``arm``: an arm whose joints turn past ±π (a UR arm's ±360°)
    gets the joints' bound widened to its limits."""
    turn = float(np.abs(arm.limits).max())
    if turn <= np.pi:
        return ROBOT_FIELDS
    return tuple(dataclasses.replace(f, bound=turn + 0.1) if f.name == "joints" else f for f in ROBOT_FIELDS)


#: What every ball task reports of its ball.
BALL_FIELDS: tuple[ObsField, ...] = (
    ObsField("ball", 3, 10.0, "ball position, m", noise="position"),
    ObsField("ball_velocity", 3, 100.0, "ball velocity, m/s", noise="velocity"),
    ObsField("ball_from_hand", 3, 20.0, "ball minus hand position, m", noise="position"),
)


class ObservationTable:
    """The layout of one env's ``observation`` vector: its fields in order."""

    def __init__(self, fields: tuple[ObsField, ...]):
        names = [f.name for f in fields]
        if len(set(names)) != len(names):
            raise ValueError(f"observation fields must have distinct names, got {names}")
        self.fields = tuple(fields)
        self.slices: dict[str, slice] = {}
        start = 0
        for f in self.fields:
            self.slices[f.name] = slice(start, start + f.size)
            start += f.size
        #: length of the vector
        self.size = start

    def rows(self, noise: str) -> np.ndarray:
        """Indices of the vector's entries whose fields take ``noise`` ("position", "velocity")."""
        return np.concatenate([np.arange(self.slices[f.name].start, self.slices[f.name].stop, dtype=np.intp)
                               for f in self.fields if f.noise == noise] or [np.zeros(0, dtype=np.intp)])

    def bounds(self) -> np.ndarray:
        """(size,) float32 upper bounds (the lower bounds are their negatives)."""
        return np.concatenate([np.full(f.size, f.bound) for f in self.fields]).astype(np.float32)

    def assemble(self, parts: dict) -> np.ndarray:
        """The float32 vector from a value for every field name (each of the field's size)."""
        return np.concatenate([np.ravel(parts[f.name]) for f in self.fields]).astype(np.float32)

    def space(self, obs_mode: str = "state", image_size: tuple[int, int] = (84, 84)):
        """The env's observation space: a Dict of ``observation`` (this table's Box; not in
        ``obs_mode="rgb"``), ``image`` ((H, W, 3) uint8 of ``image_size`` (W, H); not in
        ``"state"``), ``achieved_goal`` and ``desired_goal`` (3,)."""
        from gymnasium import spaces

        goal = spaces.Box(-10.0, 10.0, shape=(3,), dtype=np.float32)
        high = self.bounds()
        parts = {}
        if obs_mode != "rgb":
            parts["observation"] = spaces.Box(-high, high, dtype=np.float32)
        if obs_mode != "state":
            w, h = image_size
            parts["image"] = spaces.Box(0, 255, shape=(h, w, 3), dtype=np.uint8)  # type: ignore[arg-type]
        return spaces.Dict({**parts, "achieved_goal": goal, "desired_goal": goal})

    def readings(self, parts: dict) -> dict[str, np.ndarray]:
        """Each field's value as the vector holds it: (size,) float32, by field name."""
        return {f.name: np.ravel(parts[f.name]).astype(np.float32) for f in self.fields}

    def markdown(self) -> str:
        """| indices | name | meaning | bound | rows, for the docs and the env docstring."""
        rows = ["| indices | field | meaning | Box bound |", "|---|---|---|---|"]
        for f in self.fields:
            s = self.slices[f.name]
            idx = f"{s.start}" if f.size == 1 else f"{s.start}-{s.stop - 1}"
            rows.append(f"| {idx} | `{f.name}` | {f.meaning} | ±{f.bound:g} |")
        return "\n".join(rows)


#: The table of the ball tasks: the robot's fields, then the ball's (a task may add more after).
BALL_TABLE = ObservationTable(ROBOT_FIELDS + BALL_FIELDS)
FIELDS = BALL_TABLE.fields
SLICES = BALL_TABLE.slices
#: Length of the ball tasks' ``observation`` vector.
SIZE = BALL_TABLE.size
bounds = BALL_TABLE.bounds
assemble = BALL_TABLE.assemble
markdown_table = BALL_TABLE.markdown

"""The observation vector, defined once: one table of fields (name, size, bounds, meaning)
gives the vector's layout, its ``Box`` bounds, the docstring/README table with indices and
named slices (``SLICES["ball"]``) that policies and the env use instead of numbers.

>>> SLICES["ball"], SIZE
(slice(22, 25, None), 31)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FIELDS", "SIZE", "SLICES", "ObsField", "bounds", "markdown_table"]


@dataclass(frozen=True)
class ObsField:
    name: str
    size: int
    bound: float          # the Box is [-bound, bound] for every entry of the field
    meaning: str


# Joint stops sit a little past ±π / ±90°, unit axes may round past 1: loose bounds, so a
# reading is never outside its Box (SB3 feeds Box values to the network unscaled).
FIELDS: tuple[ObsField, ...] = (
    ObsField("joints", 6, np.pi + 0.1, "joint angles q1..q6, rad"),
    ObsField("joint_velocities", 6, 100.0, "joint velocities, rad/s"),
    ObsField("hand", 3, 10.0, "hand position (frame H), m"),
    ObsField("hand_x", 3, 1.01, "hand x axis, the normal of the closing direction"),
    ObsField("hand_z", 3, 1.01, "hand approach axis z"),
    ObsField("opening", 1, 1.0, "gripper opening between the finger pads, m"),
    ObsField("ball", 3, 10.0, "ball position, m"),
    ObsField("ball_velocity", 3, 100.0, "ball velocity, m/s"),
    ObsField("ball_from_hand", 3, 20.0, "ball minus hand position, m"),
)

SLICES: dict[str, slice] = {}
_start = 0
for _f in FIELDS:
    SLICES[_f.name] = slice(_start, _start + _f.size)
    _start += _f.size
#: Length of the ``observation`` vector.
SIZE = _start


def bounds() -> np.ndarray:
    """(SIZE,) float32 upper bounds (the lower bounds are their negatives)."""
    return np.concatenate([np.full(f.size, f.bound) for f in FIELDS]).astype(np.float32)


def assemble(parts: dict) -> np.ndarray:
    """The float32 vector from a value for every field name (each of the field's size)."""
    return np.concatenate([np.ravel(parts[f.name]) for f in FIELDS]).astype(np.float32)


def markdown_table() -> str:
    """| indices | name | meaning | bound | rows, for the README and the env docstring."""
    rows = ["| indices | field | meaning | Box bound |", "|---|---|---|---|"]
    for f in FIELDS:
        s = SLICES[f.name]
        idx = f"{s.start}" if f.size == 1 else f"{s.start}-{s.stop - 1}"
        rows.append(f"| {idx} | `{f.name}` | {f.meaning} | ±{f.bound:g} |")
    return "\n".join(rows)

"""The numerical tolerances of the inverse kinematics and the wrap of angles into [−π, π),
shared by :mod:`arm6r_gym.kinematics.inverse` and :mod:`arm6r_gym.kinematics.singular` (a module of
their own so that those two do not import each other). What each threshold decides:
docs/mathematics.md#inverse-kinematics and docs/mathematics.md#singular-families.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "AXIS_EPS",
    "FAMILY_TOL",
    "LIMIT_TOL",
    "NEAR_WRIST",
    "REACH_TOL",
    "WRIST_EPS",
    "wrap",
    "wrap_scalar",
]

#: Joints may exceed their limits by this much (rad) before a solution is invalid.
LIMIT_TOL = 1e-9
#: Tolerance on |cos q3| - 1 before a pose counts as beyond reach.
REACH_TOL = 1e-9
#: Below this distance (m) of the wrist point from the base axis q1 is free.
AXIS_EPS = 1e-12
#: Below this |a projected on the arm plane| the approach is parallel to joints 2-4: q234 is free.
WRIST_EPS = 1e-10
#: Below this |a projected on the arm plane| the wrist counts as near-singular (see singular.py).
NEAR_WRIST = 1e-4
#: Pose error (rad, ~m) allowed when a near-singular q234 moves within its family.
FAMILY_TOL = 1e-10
_TWO_PI = 2.0 * np.pi


def wrap(q):
    """Angles into [-π, π): q − 2π·floor((q + π) / 2π) (floor is cheaper than %)."""
    return q - _TWO_PI * np.floor((q + np.pi) * (1.0 / _TWO_PI))


def wrap_scalar(v: float) -> float:
    """One angle into [-π, π), for the scalar path."""
    return (v + math.pi) % (2.0 * math.pi) - math.pi

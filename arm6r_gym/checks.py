"""Argument checks shared by every layer: each names the argument, says what it must be and
what it got, and returns the value in its plain Python type.

>>> number("duration", 1.5, low=0, high=60, low_open=True)
1.5
>>> integer("n_points", 3, 1, 100)
3
>>> number("physics_hz", float("nan"))
Traceback (most recent call last):
...
ValueError: physics_hz must be finite, got nan
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = ["choice", "flag", "integer", "number"]


def number(name: str, value, low: float | None = None, high: float | None = None, *,
           low_open: bool = False, high_open: bool = False, unit: str = "") -> float:
    """A finite real number (not a bool) within [low, high] (an end ``*_open`` excludes it)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    below = low is not None and (value <= low if low_open else value < low)
    above = high is not None and (value >= high if high_open else value > high)
    if below or above:
        raise ValueError(f"{name} must be in {_interval(low, high, low_open, high_open)}{unit}, got {value!r}")
    return value


def integer(name: str, value, low: int | None = None, high: int | None = None) -> int:
    """An integer (not a bool, not a float) within [low, high]."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name} must be in {_interval(low, high, False, False)}, got {value!r}")
    return int(value)


def flag(name: str, value) -> bool:
    """True or False (NumPy's bool too), nothing that merely converts to one."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__} {value!r}")
    return bool(value)


def choice(name: str, value, options: Iterable):
    """One of ``options``."""
    options = tuple(options)
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def _interval(low, high, low_open, high_open) -> str:
    lo = "(-inf" if low is None else ("(" if low_open else "[") + f"{low:g}"
    hi = "inf)" if high is None else f"{high:g}" + (")" if high_open else "]")
    return f"{lo}, {hi}"

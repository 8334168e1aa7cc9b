"""What the env keeps per episode beside the task and the simulator: the generator of the
episode's randomization (derived from the env's ``np_random``), the camera a draw turns, and
the step's ``info`` as NumPy scalars."""

from __future__ import annotations

import numpy as np

__all__ = ["camera_of", "numpy_scalars", "randomization_rng", "state_words"]


def randomization_rng(np_random: np.random.Generator, seed: int) -> np.random.Generator:
    """The randomization's generator, apart from ``np_random`` (so the task's draws are the
    fixed world's): from ``seed`` (``np_random_seed``) where it is known, else from the state of
    ``np_random`` (a generator given through Gymnasium's ``np_random`` setter has seed -1),
    read without drawing from it."""
    entropy = [int(seed)] if seed >= 0 else state_words(np_random.bit_generator.state)
    return np.random.default_rng([*entropy, 0x52414E44])


def state_words(state) -> list[int]:
    """A NumPy bit generator's state (a nested dict of its name, ints and arrays) as
    non-negative integers in a fixed order, for seed entropy: the same state, the same words."""
    if isinstance(state, dict):
        return [w for key in sorted(state) for w in state_words(state[key])]
    if isinstance(state, str):
        return [int.from_bytes(state.encode(), "little")]
    if isinstance(state, np.ndarray):
        return [int(v) % 2**64 for v in state.ravel()]
    return [int(state) % 2**128] if isinstance(state, (int, np.integer)) else []


def camera_of(camera: dict, drawn: dict) -> dict:
    """The episode's camera: ``camera`` turned by the drawn ``camera_yaw``, ``camera_pitch`` and
    ``camera_distance`` offsets (0 where not drawn)."""
    return {**camera,
            "yaw": camera["yaw"] + drawn.get("camera_yaw", 0.0),
            "pitch": camera["pitch"] + drawn.get("camera_pitch", 0.0),
            "distance": camera["distance"] + drawn.get("camera_distance", 0.0)}


def numpy_scalars(info: dict) -> dict:
    """``info`` with its bools, integers and floats as NumPy scalars of the same values
    (``np.bool_``, ``np.int64``, ``np.float64``; a nested dict's too; text as it is), as
    libraries that read a value's ``dtype`` take them (TorchRL's ``default_info_dict_reader``).
    ``np.float64`` is a ``float``; ``bool()``, ``int()`` and ``float()`` give the values back."""
    out = {}
    for key, value in info.items():
        if isinstance(value, dict):
            value = numpy_scalars(value)
        elif isinstance(value, (bool, np.bool_)):
            value = np.bool_(value)
        elif isinstance(value, (int, np.integer)):
            value = np.int64(value)
        elif isinstance(value, (float, np.floating)):
            value = np.float64(value)
        out[key] = value
    return out

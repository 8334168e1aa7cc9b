"""What the env keeps per episode beside the task and the simulator: the episode's draws of
the domain randomization (:class:`EpisodeDraws`: their generator, derived from the env's
``np_random``, the camera they turn and the noise they add), and the step's ``info`` as
NumPy scalars."""

from __future__ import annotations

import numpy as np

__all__ = ["EpisodeDraws", "camera_of", "numpy_scalars", "randomization_rng", "state_words"]


class EpisodeDraws:
    """One env's randomization over its episodes: ``draw`` the factors of a new episode
    (the task and the simulator apply their own), the episode's :attr:`camera`, and the
    action and observation noise drawn for it (fresh at every step from the same generator)."""

    def __init__(self, randomization, camera: dict, noise_rows: dict[str, np.ndarray]):
        self.randomization = randomization
        #: this episode's factors ({} before the first draw) and camera
        self.drawn: dict = {}
        self.camera = camera
        self._fixed_camera = camera
        self._noise_rows = noise_rows                          # observation rows by noise kind
        self._rng: np.random.Generator | None = None
        self._source: np.random.Generator | None = None        # the np_random it was derived from
        self._obs_noise: list[tuple[np.ndarray, float]] = []    # (rows, std) of this episode's noise

    def draw(self, np_random: np.random.Generator, np_random_seed: int, seed: int | None) -> dict:
        """This episode's factors, from the randomization's generator: derived anew from the
        env's ``np_random`` (:func:`randomization_rng`) after ``reset(seed=)`` or a new
        ``np_random``, else drawn on from where the last episode left it."""
        if seed is not None or self._rng is None or self._source is not np_random:
            self._rng, self._source = randomization_rng(np_random, np_random_seed), np_random
        self.drawn = drawn = self.randomization.sample(self._rng)
        self.camera = camera_of(self._fixed_camera, drawn)
        self._obs_noise = [(rows, drawn[f"obs_{kind}_noise"]) for kind, rows in self._noise_rows.items()
                           if drawn.get(f"obs_{kind}_noise", 0.0) > 0 and rows.size]
        return drawn

    def noisy_action(self, action: np.ndarray, mode) -> np.ndarray:
        """``action`` with this episode's action noise, in the action mode's own terms
        (:meth:`~arm6r_gym.envs.actions.ActionMode.disturb`); itself when the episode drew none."""
        if not self.drawn:
            return action
        return mode.disturb(action, self.drawn, self._rng)

    def noisy_observation(self, vector: np.ndarray) -> np.ndarray:
        """The state vector with fresh noise on its position and velocity rows (itself when
        the episode drew none)."""
        if not self._obs_noise:
            return vector
        vector = vector.copy()
        for rows, std in self._obs_noise:
            vector[rows] += self._rng.normal(0.0, std, rows.size).astype(np.float32)  # type: ignore[union-attr]
        return vector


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

import numpy as np
import pytest

from arm6r_gym import Arm6R


@pytest.fixture(scope="session")
def arm() -> Arm6R:
    return Arm6R.default()


def wrap(q):
    return (np.asarray(q) + np.pi) % (2 * np.pi) - np.pi


def random_joints(arm: Arm6R, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.limits[:, 0], arm.limits[:, 1], size=(n, 6))

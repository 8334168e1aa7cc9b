import signal

import numpy as np
import pytest

from arm6r_gym import Arm6R

# Tests send SIGINT to the programs they start and check how those stop. A suite started as a
# background job of a shell without job control (`cmd &` in a script, `nohup`) inherits SIGINT
# ignored, and an ignored signal stays ignored across exec: every program it starts would ignore
# the test's Ctrl-C and run on. The suite's processes take SIGINT back to its default handler,
# which exec turns into the default for the programs they start.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def arm() -> Arm6R:
    return Arm6R.default()


def wrap(q):
    return (np.asarray(q) + np.pi) % (2 * np.pi) - np.pi


def random_joints(arm: Arm6R, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.limits[:, 0], arm.limits[:, 1], size=(n, 6))

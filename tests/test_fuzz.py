"""Fuzzing every environment id with arbitrary actions and make kwargs (Hypothesis, bounded):
each call either works or raises a documented exception (ValueError, TypeError); nothing
crashes, hangs or runs time backwards, and the env still works afterwards."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import arm6r_gym  # noqa: F401
from arm6r_gym.envs import ENV_IDS

DOCUMENTED = (ValueError, TypeError)

_special = st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e300, -1e300, math.nan, math.inf, -math.inf, 5e-324])
_values = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64), _special)


def _arrays():
    shapes = st.one_of(hnp.array_shapes(min_dims=0, max_dims=3, max_side=8), st.just((5,)), st.just((7,)),
                       st.just((15,)))
    dtypes = st.sampled_from([np.float64, np.float32, np.float16, np.int64, np.int8, np.uint8, np.bool_,
                              np.complex128])
    return st.one_of(
        hnp.arrays(dtypes, shapes, elements=None),
        st.tuples(shapes, _values).map(lambda sv: np.full(sv[0], sv[1])),
        st.lists(_values, max_size=16),
        st.sampled_from([None, "left", [[1, 2], [3]], {"a": 1}, object()]),
    )


@pytest.fixture(scope="module")
def envs():
    made = {env_id: gym.make(env_id) for env_id in ENV_IDS}
    for env in made.values():
        env.reset(seed=0)
    yield made
    for env in made.values():
        env.close()


def _step_checked(env, action):
    obs, reward, term, trunc, info = env.step(action)
    assert np.isfinite(obs["observation"]).all() and math.isfinite(reward)
    assert info["sim_time"] >= 0.0
    if term or trunc:
        env.reset()
    return info


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(ENV_IDS), _arrays())
def test_fuzz_actions_on_every_env(envs, env_id, action):
    env = envs[env_id]
    try:
        _step_checked(env, action)
    except DOCUMENTED:
        pass
    _step_checked(env, env.action_space.sample())          # the env still works


_kwarg_values = {
    "interpolation": st.sampled_from(["cubic", "quintic", "linear", "", None, 3]),
    "frame": st.sampled_from(["world", "hand", "moon", None]),
    "orientation": st.sampled_from(["top_down", "full", "sideways"]),
    "variable_duration": st.sampled_from([True, False, "yes", 1]),
    "n_points": st.sampled_from([1, 2, 3, 0, -1, 2.5, 10**9, "3"]),
    "control_period": st.sampled_from([0.05, 0.025, 1 / 240, -0.05, 0.0, math.nan, math.inf, 1e9, 0.0123]),
    "physics_hz": st.sampled_from([240.0, 480, 120, -240.0, 0.0, math.inf, math.nan, 1e12, "fast"]),
    "ik_penalty": st.sampled_from([0.1, 0.0, -1.0, math.nan, 1e300]),
    "terminate_on_success": st.sampled_from([True, False, None]),
    "render_width": st.sampled_from([64, 1, -5, 0, 10**7, 32.0]),
    "render_height": st.sampled_from([48, 1, -5, 0, 10**7]),
    "timing_info": st.sampled_from([True, False, "no"]),
}


@settings(max_examples=120, deadline=None)
@given(st.sampled_from(ENV_IDS), st.fixed_dictionaries({}, optional=_kwarg_values))
def test_fuzz_make_kwargs_on_every_env(env_id, kwargs):
    try:
        env = gym.make(env_id, **kwargs)
    except DOCUMENTED:
        return
    try:
        env.reset(seed=1)
        for _ in range(2):
            _step_checked(env, env.action_space.sample())
        if "render_width" in kwargs or "render_height" in kwargs:
            env.unwrapped.render_mode = "rgb_array"
            frame = env.unwrapped.render()
            assert frame.dtype == np.uint8 and frame.shape[2] == 3
    finally:
        env.close()

"""Trajectory planning against the closed forms and the continuity claims of the source
(docs/mathematics.md#joint-trajectories)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from arm6r_gym.trajectory import (
    cubic_coefficients,
    plan,
    quintic_coefficients,
    via_point_boundary_values,
)

TIMES = np.array([0.0, 1.0, 2.0, 3.0])          # the source's worked example


@pytest.fixture
def q_via():
    return np.random.default_rng(7).uniform(-1.2, 1.2, size=(4, 6))


@pytest.mark.parametrize("method", ["cubic", "quintic"])
def test_hits_every_via_point_at_its_time(q_via, method):
    traj = plan(q_via, TIMES, method=method)
    q, _, _ = traj.at(TIMES)
    np.testing.assert_allclose(q, q_via, atol=1e-12)
    for t_i, q_i in zip(TIMES, q_via):
        k = np.flatnonzero(np.isclose(traj.t, t_i, atol=0))
        assert len(k) == 1, "via-point times are sampled exactly"
        np.testing.assert_allclose(traj.q[k[0]], q_i, atol=1e-12)


def test_sampling_period_is_fifty_milliseconds(q_via):
    traj = plan(q_via, TIMES)
    assert traj.dt == 0.05 and len(traj.t) == 61
    np.testing.assert_allclose(np.diff(traj.t), 0.05, atol=1e-12)
    traj = plan(q_via, [0.0, 0.73, 1.6, 2.5], dt=0.1)
    assert {0.73, 1.6, 2.5} <= set(np.round(traj.t, 12))


@pytest.mark.parametrize("method", ["cubic", "quintic"])
def test_source_rule_values_at_via_points(q_via, method):
    traj = plan(q_via, TIMES, method=method)
    v, a = via_point_boundary_values(q_via, TIMES, "source")
    # written out for via-point 1 by hand (docs/mathematics.md#the-via-point-velocity-rule)
    v1 = 0.5 * ((q_via[1] - q_via[0]) / 1.0 + (q_via[2] - q_via[1]) / 1.0)
    v2 = 0.5 * ((q_via[2] - q_via[1]) / 1.0 + (q_via[3] - q_via[2]) / 1.0)
    np.testing.assert_allclose(v[1], v1)
    np.testing.assert_allclose(a[1], 0.5 * ((v1 - 0.0) / 1.0 + (v2 - v1) / 1.0))
    _, qd, qdd = traj.at(TIMES)
    np.testing.assert_allclose(qd, v, atol=1e-10)
    if method == "quintic":
        np.testing.assert_allclose(qdd, a, atol=1e-10)


@pytest.mark.parametrize("method,order", [("cubic", 1), ("quintic", 2)])
def test_continuity_across_via_points(q_via, method, order):
    traj = plan(q_via, TIMES, method=method)
    for t_i in TIMES[1:-1]:
        left = traj.evaluate(t_i, side="left")
        right = traj.evaluate(t_i, side="right")
        for d in range(order + 1):
            np.testing.assert_allclose(left[d], right[d], atol=1e-9)
        # and the next derivative does jump (the source's point): cubic acceleration
        # jumps at a via-point, quintic jerk does
        assert np.abs(left[order + 1] - right[order + 1]).max() > 1e-3
    # numerical derivative agrees with the analytic one
    t = np.linspace(0.1, 2.9, 57)
    h = 1e-6
    qp, _, _ = traj.at(t + h)
    qm, _, _ = traj.at(t - h)
    _, qd, _ = traj.at(t)
    np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-5)


def test_quintic_starts_and_ends_at_rest(q_via):
    traj = plan(q_via, TIMES, method="quintic")
    for t in (0.0, 3.0):
        _, qd, qdd = traj.at(t)
        np.testing.assert_allclose(qd, 0, atol=1e-12)
        np.testing.assert_allclose(qdd, 0, atol=1e-12)
    # outside the time span it holds still
    q, qd, qdd = traj.at([-1.0, 5.0])
    np.testing.assert_allclose(q, q_via[[0, -1]], atol=1e-12)
    assert not qd.any() and not qdd.any()


def test_rest_to_rest_quintic_is_the_closed_form():
    q0, q1, T = np.array([0.3, -1.0]), np.array([1.5, 0.2]), 2.5
    traj = plan(np.stack([q0, q1]), [0.0, T], method="quintic")
    s = np.linspace(0, 1, 101)
    q, _, _ = traj.at(s * T)
    expected = q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)[:, None]
    np.testing.assert_allclose(q, expected, atol=1e-12)


def test_rest_rule_stops_at_every_via_point(q_via):
    for method in ("cubic", "quintic"):
        traj = plan(q_via, TIMES, method=method, via_rule="rest")
        _, qd, _ = traj.at(TIMES)
        np.testing.assert_allclose(qd, 0, atol=1e-12)


def test_segment_coefficients_solve_their_boundary_conditions():
    rng = np.random.default_rng(8)
    q0, q1, v0, v1, a0, a1 = rng.normal(size=(6, 5))
    T = rng.uniform(0.5, 2.0, 5)
    c = quintic_coefficients(q0, q1, v0, v1, a0, a1, T)
    P = np.polynomial.polynomial
    for i in range(5):
        p = c[i]
        np.testing.assert_allclose([P.polyval(T[i], p), P.polyval(T[i], P.polyder(p)),
                                    P.polyval(T[i], P.polyder(p, 2))], [q1[i], v1[i], a1[i]])
    c3 = cubic_coefficients(q0, q1, v0, v1, T)
    for i in range(5):
        np.testing.assert_allclose([P.polyval(T[i], c3[i]), P.polyval(T[i], P.polyder(c3[i]))],
                                   [q1[i], v1[i]])


@pytest.mark.parametrize("bad_times,match", [
    ([0, 1, 1, 2], "strictly increasing"),
    ([0, 2, 1, 3], "strictly increasing"),
    ([0, 1, 2], "shape"),
    ([0, 1, np.nan, 3], "finite"),
])
def test_bad_input_raises(q_via, bad_times, match):
    with pytest.raises(ValueError, match=match):
        plan(q_via, bad_times)


def test_bad_arguments_raise(q_via):
    with pytest.raises(ValueError, match="finite"):
        plan(np.where(np.eye(4, 6) > 0, np.inf, q_via), TIMES)
    with pytest.raises(ValueError, match="method"):
        plan(q_via, TIMES, method="septic")
    with pytest.raises(ValueError, match="via_rule"):
        plan(q_via, TIMES, via_rule="magic")
    with pytest.raises(ValueError, match="K >= 2"):
        plan(q_via[:1], TIMES[:1])
    with pytest.raises(ValueError, match="dt"):
        plan(q_via, TIMES, dt=0)


@settings(max_examples=100, deadline=None)
@given(arrays(float, (5, 3), elements=st.floats(-3, 3)),
       arrays(float, (4,), elements=st.floats(0.1, 3.0)),
       st.sampled_from(["cubic", "quintic"]))
def test_property_via_points_and_continuity(q_via, durations, method):
    times = np.concatenate([[0.0], np.cumsum(durations)])
    traj = plan(q_via, times, method=method)
    np.testing.assert_allclose(traj.at(times)[0], q_via, atol=1e-9)
    scale = 1 + np.abs(traj.qdd).max()
    for t_i in times[1:-1]:
        left, right = traj.evaluate(t_i, "left"), traj.evaluate(t_i, "right")
        np.testing.assert_allclose(left[1], right[1], atol=1e-8 * scale)
        if method == "quintic":
            np.testing.assert_allclose(left[2], right[2], atol=1e-7 * scale)

"""Kinematics against independent truths: the DH chain written out link by link, the
round trip FK -> IK -> FK, and the singular configurations
(docs/mathematics.md#singular-families)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arm6r_gym import Arm6R, UnreachablePose
from arm6r_gym import kinematics as kin
from tests.conftest import random_joints, wrap


def _dh_reference(q, lengths):
    """Textbook product of Rz·Tz·Tx·Rx matrices, one joint at a time (a second derivation)."""
    L1, L2, L3, L4, L5 = lengths
    table = [(L1, 0, math.pi / 2), (0, L2, 0), (0, L3, 0), (0, L4, -math.pi / 2),
             (0, 0, math.pi / 2), (L5, 0, 0)]

    def rz(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def rx(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def tr(x, z):
        m = np.eye(4)
        m[0, 3], m[2, 3] = x, z
        return m

    frames = [np.eye(4)]
    for qi, (d, a, alpha) in zip(q, table):
        frames.append(frames[-1] @ rz(qi) @ tr(0, d) @ tr(a, 0) @ rx(alpha))
    return np.array(frames)


def test_fk_matches_textbook_chain(arm):
    q = random_joints(arm, 50, seed=1)
    F = arm.link_frames(q)
    for qi, Fi in zip(q, F):
        np.testing.assert_allclose(Fi, _dh_reference(qi, arm.lengths), atol=1e-12)
    np.testing.assert_allclose(arm.fk(q), F[:, -1], atol=1e-15)


def test_fk_is_vectorised_over_any_batch_shape(arm):
    q = random_joints(arm, 24, seed=2).reshape(2, 3, 4, 6)
    T = arm.fk(q)
    assert T.shape == (2, 3, 4, 4, 4)
    np.testing.assert_allclose(T[1, 2, 3], arm.fk(q[1, 2, 3]), atol=1e-15)
    assert arm.link_frames(q).shape == (2, 3, 4, 7, 4, 4)


def test_home_pose_points_along_minus_y(arm):
    T = arm.fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 2], [0, -1, 0], atol=1e-15)
    L1, L2, L3, L4, L5 = arm.lengths
    np.testing.assert_allclose(T[:3, 3], [L2 + L3 + L4, -L5, L1], atol=1e-15)


def test_default_arm_is_the_source_at_five_centimetres_per_unit(arm):
    np.testing.assert_allclose(arm.lengths, [0.41, 0.35, 0.25, 0.15, 0.10], atol=1e-15)
    np.testing.assert_allclose(np.degrees(arm.limits[1:5]), [[-90, 90]] * 4)


@pytest.mark.parametrize("rpy", [(0.3, -0.7, 2.0), (np.pi, 0.0, 0.5), (-2.0, 1.2, -3.0)])
def test_pose_rpy_round_trip(arm, rpy):
    T = arm.pose(0.1, -0.2, 0.3, *rpy)
    c = [math.cos(v) for v in rpy]
    s = [math.sin(v) for v in rpy]
    Rx = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]])
    Ry = np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]])
    Rz = np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
    np.testing.assert_allclose(T[:3, :3], Rz @ Ry @ Rx, atol=1e-15)
    back = arm.xyzrpy(T)
    np.testing.assert_allclose(arm.pose(*back), T, atol=1e-12)


def test_ik_recovers_10000_random_configurations(arm):
    q = random_joints(arm, 10_000, seed=3)
    T = arm.fk(q)
    Q, valid = arm.ik_batch(T)
    assert Q.shape == (10_000, 8, 6) and valid.shape == (10_000, 8)
    assert np.all(np.isfinite(Q))
    err = np.abs(wrap(Q - q[:, None, :])).max(axis=-1)
    best = np.where(valid, err, np.inf).min(axis=1)
    assert best.max() <= 1e-9, f"original not among solutions for {np.sum(best > 1e-9)} poses"
    T_back = arm.fk(Q)
    pos_err = np.linalg.norm(T_back[..., :3, 3] - T[:, None, :3, 3], axis=-1)
    rot_err = np.abs(T_back[..., :3, :3] - T[:, None, :3, :3]).max(axis=(-1, -2))
    assert np.where(valid, pos_err, 0).max() <= 1e-9
    assert np.where(valid, rot_err, 0).max() <= 1e-9
    assert arm.within_limits(Q[valid]).all()


def test_single_pose_ik_equals_batch(arm):
    q = random_joints(arm, 300, seed=4)
    T = arm.fk(q)
    Qb, valid = arm.ik_batch(T)
    for i in range(len(q)):
        Q, branches = arm.ik(T[i], return_branches=True)
        assert len(Q) == len(branches) <= valid[i].sum()
        np.testing.assert_allclose(Q, Qb[i, branches], atol=1e-12)
        # every batch solution that is valid appears in the single-pose list (maybe deduplicated)
        for b in np.flatnonzero(valid[i]):
            assert np.abs(Q - Qb[i, b]).max(axis=1).min() < 1e-9


def test_reachable_pose_has_up_to_eight_distinct_branches(arm):
    # An arm without joint limits sees all 8 branches of a generic pose.
    free = Arm6R(lengths=arm.lengths, limits=np.array([[-np.pi, np.pi]] * 6))
    T = free.fk(np.array([0.4, -0.7, -1.4, -1.5, 0.9, 1.2]))  # a folded pose: all 8 reach
    Q, branches = free.ik(T, return_branches=True)
    assert len(Q) == 8 and sorted(branches) == list(range(8))
    np.testing.assert_allclose(free.fk(Q), np.broadcast_to(T, (8, 4, 4)), atol=1e-12)
    assert len(kin.BRANCH_NAMES) == 8


def test_beyond_reach_gives_no_solution_and_no_nan(arm):
    T = arm.pose(2.0, 0.0, 0.4, 0.0, 0.0, 0.0)
    Q, valid = arm.ik_batch(T[None])
    assert not valid.any() and np.all(np.isfinite(Q))
    assert arm.ik(T).shape == (0, 6)
    with pytest.raises(UnreachablePose) as err:
        arm.ik_closest(T, np.zeros(6))
    assert err.value.reason == "out_of_reach"


def test_unreachable_reasons(arm):
    # Joint limits: q2 = 150 deg is a valid pose of the arm but outside the limits.
    free = Arm6R(lengths=arm.lengths, limits=np.array([[-np.pi, np.pi]] * 6))
    T = free.fk(np.radians([10, 150, 80, 100, 120, 0]))
    if len(arm.ik(T)) == 0:
        with pytest.raises(UnreachablePose) as err:
            arm.ik_closest(T, np.zeros(6))
        assert err.value.reason == "joint_limits"
    # Orientation: the hand position is within reach, but approaching along -x puts the
    # wrist point w = p - L5·a beyond the reach of the shoulder chain L2 + L3 + L4.
    L1, L2, L3, L4, L5 = arm.lengths
    x = L2 + L3 + L4 + 0.5 * L5
    T_in = arm.pose(x, 0.0, L1, 0.0, -np.pi / 2, 0.0)       # Ry(-90°): approach a = -x
    np.testing.assert_allclose(T_in[:3, 2], [-1, 0, 0], atol=1e-15)
    with pytest.raises(UnreachablePose) as err:
        arm.ik_closest(T_in, np.zeros(6))
    assert err.value.reason == "orientation"
    # the same position approached along +x (wrist point inside reach) is solvable
    assert len(free.ik(arm.pose(x, 0.0, L1, 0.0, np.pi / 2, 0.0))) > 0


def test_singular_wrist_point_on_base_axis(arm):
    L1, L2, L3, L4, L5 = arm.lengths
    free = Arm6R(lengths=arm.lengths, limits=np.array([[-np.pi, np.pi]] * 6))
    # Wrist point straight above the base: hand pointing up from w = (0, 0, L1 + 0.3).
    T = free.pose(0.0, 0.0, L1 + 0.3 + L5, 0.0, 0.0, 0.0)
    for ref in (None, np.array([0.7, 0, 0, 0, 0, 0])):
        Q, valid = free.ik_batch(T[None], q_ref=ref)
        assert valid.any() and np.all(np.isfinite(Q))
        np.testing.assert_allclose(free.fk(Q[valid]), np.broadcast_to(T, (valid.sum(), 4, 4)),
                                   atol=1e-9)
        expected = 0.0 if ref is None else 0.7
        assert np.any(np.isclose(Q[0, valid[0], 0], expected))


def test_singular_q5_zero_wrist_alignment(arm):
    # q5 = 0: joint 6's axis is parallel to joints 2-4 and q234 is free.
    q = np.array([0.4, 0.3, -0.5, 0.6, 0.0, 0.2])
    T = arm.fk(q)
    for ref in (None, q):
        Q = arm.ik(T, q_ref=ref)
        assert len(Q) > 0 and np.all(np.isfinite(Q))
        np.testing.assert_allclose(arm.fk(Q), np.broadcast_to(T, Q.shape[:1] + (4, 4)), atol=1e-9)
    # With the reference, q234 keeps its value, so the original joints come back exactly.
    q_sel = arm.ik_closest(T, q)
    np.testing.assert_allclose(q_sel, q, atol=1e-9)


def test_singular_stretched_elbow(arm):
    q = np.array([0.2, 0.1, 0.0, -0.4, 0.5, 0.3])   # q3 = 0: arm fully stretched
    T = arm.fk(q)
    Q, branches = arm.ik(T, return_branches=True)
    assert np.all(np.isfinite(Q))
    np.testing.assert_allclose(arm.fk(Q), np.broadcast_to(T, Q.shape[:1] + (4, 4)), atol=1e-9)
    assert np.abs(wrap(Q - q)).max(axis=1).min() < 1e-7
    # the two elbow branches coincide and are returned once
    assert len({tuple(np.round(s, 9)) for s in Q}) == len(Q)


def test_ik_closest_minimises_squared_joint_change(arm):
    rng = np.random.default_rng(5)
    q = random_joints(arm, 200, seed=6)
    for qi in q:
        T = arm.fk(qi)
        q_ref = qi + rng.normal(0, 0.05, 6)
        sel, branch = arm.ik_closest(T, q_ref, return_branch=True)
        Q = arm.ik(T)
        costs = ((Q - q_ref) ** 2).sum(axis=1)
        assert ((sel - q_ref) ** 2).sum() == pytest.approx(costs.min())
        assert 0 <= branch < 8


def test_select_closest_batch_agrees_with_ik_closest(arm):
    q = random_joints(arm, 200, seed=13)
    T = arm.fk(q)
    q_ref = q + np.random.default_rng(14).normal(0, 0.3, q.shape)
    Q, valid = arm.ik_batch(T)
    idx, any_valid = kin.select_closest(Q, valid, q_ref)
    assert any_valid.all()
    for i in range(len(q)):
        cost = np.where(valid[i], ((Q[i] - q_ref[i]) ** 2).sum(axis=1), np.inf)
        assert idx[i] == np.argmin(cost)
        np.testing.assert_allclose(Q[i, idx[i]], arm.ik_closest(T[i], q_ref[i]), atol=1e-12)
    none = np.zeros_like(valid)
    assert not kin.select_closest(Q, none, q_ref)[1].any()


def test_bad_poses_raise(arm):
    with pytest.raises(ValueError, match="NaN"):
        arm.ik(np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="rotation"):
        arm.ik(np.diag([2.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="shape"):
        arm.ik(np.eye(3))
    with pytest.raises(ValueError, match="q_ref"):
        arm.ik_closest(np.eye(4), [0, 0, 0])


# Joints anywhere within their limits, the limits themselves included, and the corners where
# singularities meet: q3 at or near 0 (stretched elbow) and q5 at or near 0 (aligned wrist).
unit = st.floats(-1.0, 1.0, allow_nan=False)
near_zero = st.sampled_from([0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-7, -1e-7, 1e-5])


@settings(max_examples=400, deadline=None)
@given(st.lists(unit, min_size=6, max_size=6), near_zero, near_zero, st.integers(0, 3))
def test_property_every_solution_reproduces_the_pose(u, d3, d5, corner):
    arm = Arm6R.default()
    q = arm.limits[:, 0] + (np.asarray(u) + 1) / 2 * (arm.limits[:, 1] - arm.limits[:, 0])
    if corner & 1:
        q[2] = d3
    if corner & 2:
        q[4] = d5
    T = arm.fk(q)
    for ref in (q, np.zeros(6)):
        Q = arm.ik(T, q_ref=ref)
        assert len(Q) >= 1, "an in-limit joint vector's pose has an in-limit solution"
        assert arm.within_limits(Q).all()
        err = np.abs(arm.fk(Q) - T).max(axis=(1, 2))
        assert err.min() <= 1e-9
        assert err.max() <= 2e-9                 # LIMIT_TOL clipping of joints on a limit included
    Q = arm.ik(T, q_ref=q)
    # The joints come back where the pose determines them well. Near a stretched elbow
    # (q3 ~ 0) or an aligned wrist (q5 ~ 0) they are fixed only to about
    # sqrt(eps) / distance-from-singularity: hypothesis finds those corners at once.
    if abs(math.sin(q[2])) > 1e-3 and abs(math.sin(q[4])) > 1e-3:
        assert np.abs(wrap(Q - q)).max(axis=1).min() <= 1e-7


@settings(max_examples=300, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-1, 2),
       st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi))
def test_property_arbitrary_pose_is_solved_or_flagged(x, y, z, r, p, yw):
    arm = Arm6R.default()
    T = arm.pose(x, y, z, r, p, yw)
    Q, valid = arm.ik_batch(T[None])
    assert np.all(np.isfinite(Q))
    if valid.any():
        np.testing.assert_allclose(arm.fk(Q[valid]), np.broadcast_to(T, (valid.sum(), 4, 4)),
                                   atol=1e-9)
    else:
        with pytest.raises(UnreachablePose):
            arm.ik_closest(T, np.zeros(6))

"""Forward and closed-form inverse kinematics of the 6R arm (SPEC §1-3), pure NumPy.

Conventions
-----------
Standard Denavit-Hartenberg, one transform per joint (SPEC §1)::

    A_i = Rot_z(theta_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(alpha_i),   T = A_1 ... A_6

with the fixed structure ``d = (L1, 0, 0, 0, 0, L5)``, ``a = (0, L2, L3, L4, 0, 0)``,
``alpha = (+90°, 0, 0, -90°, +90°, 0)``. Lengths are metres, angles radians, poses 4×4
homogeneous transforms of the hand frame H in the base frame. Batch dimensions come first.

Inverse kinematics (derived from the chain above, SPEC §3)
-----------------------------------------------------------
With ``n, o, a`` the columns of the hand rotation and ``p`` its position:

1. wrist point ``w = p − L5·a`` (it is the origin of frame 4);
2. shoulder branch: ``q1 = atan2(w_y, w_x)`` or that ``+ π``; ``r = (cos q1, sin q1, 0)``
   spans the arm plane with ``k = (0, 0, 1)``;
3. wrist branch: joint 5's axis ``z4 = −sin(q234)·r + cos(q234)·k`` must be perpendicular
   to ``a``, so ``q234 = atan2(a_z, a·r)`` or that ``+ π``;
4. elbow branch: the planar two-link problem for the point
   ``(x, z) = (w·r − L4 cos q234, w_z − L1 − L4 sin q234)`` of the arm plane:
   ``cos q3 = (x² + z² − L2² − L3²) / (2 L2 L3)`` (law of cosines), ``q3 = ±acos``,
   ``q2 = atan2(z, x) − atan2(L3 sin q3, L2 + L3 cos q3)``, ``q4 = q234 − q2 − q3``;
5. the remaining wrist rotation ``R_4^T R = Rot_z(q5) · Rot_x(90°) · Rot_z(q6)`` whose third
   column is ``(sin q5, −cos q5, 0)`` and third row ``(sin q6, cos q6, 0)``:
   ``q5 = atan2(x4·a, z1·a)``, ``q6 = atan2(z4·n, z4·o)`` with ``x4 = cos q234·r + sin q234·k``
   and ``z1 = (sin q1, −cos q1, 0)``.

This yields 2 × 2 × 2 = 8 candidate solutions. Branch ``b`` (0..7) is
``4·shoulder + 2·wrist + elbow``; see :data:`BRANCH_NAMES`.

Singular cases and the defined choice made in each:

* wrist point on the base axis (``hypot(w_x, w_y) < 1e-12`` m): ``q1`` is free; it keeps the
  reference value ``q_ref[0]`` when one is given, else 0 (the other shoulder branch adds π);
* approach axis parallel to joints 2-4 (``a ∥ z1`` within 1e-10, i.e. ``q5 = 0``): ``q234`` is
  free (``q6`` absorbs it), a one-parameter family of solutions. Within the family the choice
  is the in-limit member whose ``q234`` is closest to ``q_ref[1] + q_ref[2] + q_ref[3]`` (without a
  reference: to the direction from the shoulder to the wrist point, ``atan2(w_z − L1, w·r)``),
  found on a grid plus the members that put joint 2 or 3 exactly on a limit or stretch the
  elbow, refined by bisection up to the edge of the in-limit set;
* near that singularity (``|a|`` in the arm plane below 1e-4) the pose fixes ``q234`` only to
  about 1e-16 / that size, enough to push a joint on its limit (or a stretched elbow) out.
  Where the formula's solution is out of limits, the members of the family within
  ``FAMILY_TOL / size`` of it (they reproduce the pose to ``FAMILY_TOL`` = 1e-10) are searched
  by the same rule;
* stretched or folded elbow (``|cos q3|`` within 1e-9 of 1): ``cos q3`` is clipped to ±1, the
  two elbow branches coincide and :func:`ik` returns the solution once. Near it (within 1e-6)
  the pose fixes q3 only to about ``sqrt(1e-16 / (1 − |cos q3|))``; where the formula's q2 or
  q4 then lands just outside a limit, the q3 closest to the formula's among those whose elbow
  reaches the wrist to ``FAMILY_TOL`` is taken.

Angles are wrapped into ``[−π, π)``; a solution whose joints lie outside the limits by no
more than :data:`LIMIT_TOL` is clipped onto the limit, one beyond that is invalid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ALPHA",
    "BRANCH_NAMES",
    "LIMIT_TOL",
    "IKResult",
    "UnreachablePose",
    "dh_transforms",
    "fk",
    "ik",
    "ik_batch",
    "link_frames",
    "pose_from_xyzrpy",
    "select_closest",
    "xyzrpy_from_pose",
]

#: DH twist angles alpha_i of the fixed structure (SPEC §1), rad.
ALPHA = np.array([np.pi / 2, 0.0, 0.0, -np.pi / 2, np.pi / 2, 0.0])
#: Joints may exceed their limits by this much (rad) before a solution is invalid.
LIMIT_TOL = 1e-9
#: Tolerance on |cos q3| - 1 before a pose counts as beyond reach.
REACH_TOL = 1e-9
_AXIS_EPS = 1e-12
_WRIST_EPS = 1e-10
#: Hand positions farther than this from the base (m) are out of reach without arithmetic.
_FAR = 1e6
#: Below this |a projected on the arm plane| the wrist counts as near-singular (see ik).
_NEAR_WRIST = 1e-4
#: Below this 1 − |cos q3| the elbow counts as near-stretched (or folded), see _elbow_band.
_ELBOW_BAND = 1e-6
#: Pose error (rad, ~m) allowed when a near-singular q234 moves within its family.
FAMILY_TOL = 1e-10
_TWO_PI = 2.0 * np.pi

#: Names of the 8 branches, index ``4·shoulder + 2·wrist + elbow``.
BRANCH_NAMES = tuple(
    f"shoulder={'front' if s == 0 else 'back'},wrist={'+' if w == 0 else '-'},"
    f"elbow={'+' if e == 0 else '-'}"
    for s in (0, 1)
    for w in (0, 1)
    for e in (0, 1)
)


class UnreachablePose(ValueError):
    """No joint solution within limits exists for a pose.

    ``reason`` is one of ``"out_of_reach"`` (the hand position is farther than the arm
    reaches), ``"orientation"`` (the position is within reach but the wrist point that this
    orientation needs is not) or ``"joint_limits"`` (solutions exist, none within limits).
    """

    def __init__(self, reason: str, detail: str = ""):
        self.reason = reason
        super().__init__(f"unreachable pose ({reason}){': ' + detail if detail else ''}")


@dataclass(frozen=True)
class IKResult:
    """All 8 candidate solutions of a batch of poses (SPEC §3).

    q: (N, 8, 6) joint angles, rad, wrapped into [-π, π) (clipped onto limits within
    LIMIT_TOL); reachable: (N, 8) the planar sub-problem has a solution; valid: (N, 8)
    reachable and within joint limits.
    """

    q: np.ndarray
    reachable: np.ndarray
    valid: np.ndarray


# ----------------------------------------------------------------------------- forward


def dh_transforms(q: np.ndarray, lengths) -> np.ndarray:
    """Joint transforms A_1..A_6 (SPEC §1).

    q: (..., 6) joint angles, rad; lengths: (L1, L2, L3, L4, L5), m.
    Returns (..., 6, 4, 4).
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (6,):
        raise ValueError(f"q must have shape (..., 6), got {q.shape}")
    L1, L2, L3, L4, L5 = (float(v) for v in lengths)
    d = np.array([L1, 0.0, 0.0, 0.0, 0.0, L5])
    a = np.array([0.0, L2, L3, L4, 0.0, 0.0])
    ca, sa = np.cos(ALPHA), np.sin(ALPHA)
    ct, st = np.cos(q), np.sin(q)
    A = np.zeros(q.shape[:-1] + (6, 4, 4))
    A[..., 0, 0] = ct
    A[..., 0, 1] = -st * ca
    A[..., 0, 2] = st * sa
    A[..., 0, 3] = a * ct
    A[..., 1, 0] = st
    A[..., 1, 1] = ct * ca
    A[..., 1, 2] = -ct * sa
    A[..., 1, 3] = a * st
    A[..., 2, 1] = sa
    A[..., 2, 2] = ca
    A[..., 2, 3] = d
    A[..., 3, 3] = 1.0
    return A


def link_frames(q: np.ndarray, lengths) -> np.ndarray:
    """Frames 0 (base) to 6 (hand H) in the base frame (SPEC §2).

    q: (..., 6) rad. Returns (..., 7, 4, 4); frame i is A_1 ... A_i, frame 0 the identity.
    """
    A = dh_transforms(q, lengths)
    F = np.empty(A.shape[:-3] + (7, 4, 4))
    F[..., 0, :, :] = np.eye(4)
    for i in range(6):
        F[..., i + 1, :, :] = F[..., i, :, :] @ A[..., i, :, :]
    return F


def fk(q: np.ndarray, lengths) -> np.ndarray:
    """Hand pose T = A_1 ... A_6 (SPEC §2). q: (..., 6) rad -> (..., 4, 4), m.

    Example: at q = 0 the hand points along -y of the base frame (SPEC §1 note).

    >>> T = fk(np.zeros(6), (0.41, 0.35, 0.25, 0.15, 0.10))
    >>> np.round(T[:3, 2], 6).tolist(), np.round(T[:3, 3], 6).tolist()
    ([0.0, -1.0, 0.0], [0.75, -0.1, 0.41])
    """
    A = dh_transforms(q, lengths)
    T = A[..., 0, :, :]
    for i in range(1, 6):
        T = T @ A[..., i, :, :]
    return T


# ------------------------------------------------------------------------- orientation


def pose_from_xyzrpy(x, y, z, roll, pitch, yaw) -> np.ndarray:
    """4×4 pose from position (m) and roll, pitch, yaw (rad), broadcasting over inputs.

    ``R = Rot_z(yaw) · Rot_y(pitch) · Rot_x(roll)`` (SPEC §1). Returns (..., 4, 4).
    """
    x, y, z, roll, pitch, yaw = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (x, y, z, roll, pitch, yaw))
    )
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    T = np.zeros(x.shape + (4, 4))
    T[..., 0, 0] = cy * cp
    T[..., 0, 1] = cy * sp * sr - sy * cr
    T[..., 0, 2] = cy * sp * cr + sy * sr
    T[..., 1, 0] = sy * cp
    T[..., 1, 1] = sy * sp * sr + cy * cr
    T[..., 1, 2] = sy * sp * cr - cy * sr
    T[..., 2, 0] = -sp
    T[..., 2, 1] = cp * sr
    T[..., 2, 2] = cp * cr
    T[..., 0, 3], T[..., 1, 3], T[..., 2, 3] = x, y, z
    T[..., 3, 3] = 1.0
    return T


def xyzrpy_from_pose(T: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pose_from_xyzrpy`: (..., 4, 4) -> (..., 6) as x, y, z, roll, pitch, yaw.

    Pitch is returned in [-π/2, π/2]; at pitch = ±π/2 (gimbal lock) roll is set to 0 and
    yaw carries the whole rotation about z.
    """
    T = np.asarray(T, dtype=float)
    R = T[..., :3, :3]
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    cp = np.hypot(R[..., 0, 0], R[..., 1, 0])
    lock = cp < 1e-9
    roll = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    yaw = np.where(lock, np.arctan2(-R[..., 0, 1], R[..., 1, 1]),
                   np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    return np.stack([T[..., 0, 3], T[..., 1, 3], T[..., 2, 3], roll, pitch, yaw], axis=-1)


def _check_poses(T: np.ndarray) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape[-2:] != (4, 4):
        raise ValueError(f"pose must have shape (..., 4, 4), got {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError("pose contains NaN or infinite entries")
    if np.any(T[..., 3, :] != np.array([0.0, 0.0, 0.0, 1.0])):
        raise ValueError("pose bottom row must be [0, 0, 0, 1]")
    n, o, a = T[..., :3, 0], T[..., :3, 1], T[..., :3, 2]
    # orthonormal with det +1  <=>  |n| = |o| = 1, n ⊥ o and a = n × o
    err = np.maximum(np.abs(np.einsum("...i,...i->...", n, n) - 1.0),
                     np.abs(np.einsum("...i,...i->...", o, o) - 1.0))
    err = np.maximum(err, np.abs(np.einsum("...i,...i->...", n, o)))
    err = np.maximum(err, np.abs(np.cross(n, o) - a).max(axis=-1))
    if np.any(err > 1e-6):
        raise ValueError("pose rotation is not a proper rotation matrix "
                         "(columns must be orthonormal with z = x × y)")
    return T


# ----------------------------------------------------------------------------- inverse


def _wrap(q):
    """Angles into [-π, π): q − 2π·floor((q + π) / 2π) (floor is ~4× cheaper than %)."""
    return q - _TWO_PI * np.floor((q + np.pi) * (1.0 / _TWO_PI))


def ik_batch(T: np.ndarray, lengths, limits, q_ref: np.ndarray | None = None) -> IKResult:
    """All 8 closed-form IK branches for a batch of poses (SPEC §3, module docstring).

    T: (N, 4, 4) hand poses, m; lengths: (L1..L5), m; limits: (6, 2) rad;
    q_ref: optional (N, 6) or (6,) reference joints, rad, used only in singular cases.
    Returns :class:`IKResult` with q (N, 8, 6), reachable and valid (N, 8).
    """
    T = _check_poses(T)
    if T.ndim != 3:
        raise ValueError(f"ik_batch expects poses of shape (N, 4, 4), got {T.shape}")
    N = T.shape[0]
    L1, L2, L3, L4, L5 = (float(v) for v in lengths)
    limits = np.asarray(limits, dtype=float)
    if q_ref is None:
        q1_ref = np.zeros(N)
        q234_ref = None
    else:
        q_ref = np.broadcast_to(np.asarray(q_ref, dtype=float), (N, 6))
        q1_ref = q_ref[:, 0]
        q234_ref = q_ref[:, 1] + q_ref[:, 2] + q_ref[:, 3]

    # Components as contiguous (N,) rows: elementwise kernels run ~2× faster than on the
    # strided views of an (N, 4, 4) array.
    C = np.ascontiguousarray(T[:, :3, :].transpose(2, 1, 0))       # (4 columns, 3 rows, N)
    n, o, a, p = (C[j].T for j in range(4))                          # (N, 3) views
    far = np.abs(p).max(axis=1) > _FAR
    if far.any():                       # out of reach: the scalar path says so below, no overflow
        p = np.where(far[:, None], 0.0, p)
    w = p - L5 * a
    rho = np.hypot(w[:, 0], w[:, 1])
    phi = np.where(rho < _AXIS_EPS, q1_ref, np.arctan2(w[:, 1], w[:, 0]))
    h = w[:, 2] - L1

    # Branch axes: shoulder s (N, 2), then wrist f, then elbow e -> (N, 2, 2, 2).
    sgn = np.array([1.0, -1.0])
    q1 = phi[:, None] + np.array([0.0, np.pi])                       # (N, 2)
    c1, s1 = np.cos(phi)[:, None] * sgn, np.sin(phi)[:, None] * sgn  # cos(φ + π) = −cos φ
    rho_s = np.where((rho < _AXIS_EPS)[:, None], w[:, 0:1] * c1 + w[:, 1:2] * s1, rho[:, None] * sgn)
    ar = a[:, 0:1] * c1 + a[:, 1:2] * s1                               # a·r
    az = np.broadcast_to(a[:, 2:3], ar.shape)
    wrist_singular = np.hypot(ar, az) < _WRIST_EPS
    if q234_ref is None:
        free = np.arctan2(np.broadcast_to(h[:, None], ar.shape), rho_s)
    else:
        free = np.broadcast_to(q234_ref[:, None], ar.shape)
    q234_0 = np.where(wrist_singular, free, np.arctan2(az, ar))
    q234 = q234_0[:, :, None] + np.array([0.0, np.pi])                # (N, 2, 2)
    c234, s234 = np.cos(q234_0)[..., None] * sgn, np.sin(q234_0)[..., None] * sgn

    x = rho_s[:, :, None] - L4 * c234
    z = h[:, None, None] - L4 * s234
    D = (x * x + z * z - L2 * L2 - L3 * L3) / (2.0 * L2 * L3)
    reach = np.abs(D) <= 1.0 + REACH_TOL
    D = np.clip(D, -1.0, 1.0)
    s3_abs = np.sqrt(1.0 - D * D)
    # elbow e: q3 = ±atan2(|s3|, D) and q2 = atan2(z, x) ∓ atan2(L3 |s3|, L2 + L3 D) (atan2 is
    # odd in its first argument), so both elbows come from evaluations at (N, 2, 2).
    a3 = np.arctan2(s3_abs, D)
    beta = np.arctan2(L3 * s3_abs, L2 + L3 * D)
    base = np.arctan2(z, x)

    c1b, s1b = c1[:, :, None], s1[:, :, None]
    za = a[:, 0, None, None] * s1b - a[:, 1, None, None] * c1b          # z1·a
    xa = c234 * ar[:, :, None] + s234 * a[:, 2, None, None]             # x4·a
    q5 = np.arctan2(xa, za)
    nr = n[:, 0, None, None] * c1b + n[:, 1, None, None] * s1b
    orr = o[:, 0, None, None] * c1b + o[:, 1, None, None] * s1b
    q6 = np.arctan2(-s234 * nr + c234 * n[:, 2, None, None],
                    -s234 * orr + c234 * o[:, 2, None, None])

    # Wrap, check and clip each joint at its own (N, 2, 2) branch shape, per elbow.
    lo, hi = limits[:, 0] - LIMIT_TOL, limits[:, 1] + LIMIT_TOL
    Q = np.empty((N, 2, 2, 2, 6))
    shared = reach.copy()
    for j, qj in ((0, np.broadcast_to(q1[:, :, None], q5.shape)), (4, q5), (5, q6)):
        qj = _wrap(qj)
        shared &= (qj >= lo[j]) & (qj <= hi[j])
        Q[..., j] = np.clip(qj, limits[j, 0], limits[j, 1])[..., None]
    within = np.empty((N, 2, 2, 2), dtype=bool)
    for e, sign in ((0, 1.0), (1, -1.0)):
        q2 = _wrap(base - sign * beta)
        q3 = _wrap(sign * a3)
        q4 = _wrap(q234 - q2 - q3)
        ok = shared.copy()
        for j, qj in ((1, q2), (2, q3), (3, q4)):
            ok &= (qj >= lo[j]) & (qj <= hi[j])
            Q[:, :, :, e, j] = np.clip(qj, limits[j, 0], limits[j, 1])
        within[..., e] = ok
    Q = Q.reshape(N, 8, 6)
    reachable = np.broadcast_to(reach[..., None], (N, 2, 2, 2)).reshape(N, 8).copy()
    valid = within.reshape(N, 8)
    # Rows at or near the wrist singularity, the base axis or a stretched elbow, or far away,
    # take the scalar path (its family searches, module docstring): the two stay equal by
    # construction. They are rare.
    special = ((np.hypot(ar, az) < _NEAR_WRIST).any(axis=1) | far | (rho < _NEAR_WRIST)
               | (reach & (np.abs(D) > 1.0 - _ELBOW_BAND)).any(axis=(1, 2)))
    for i in np.flatnonzero(special):
        Qi, bi, _ = ik(T[i], lengths, limits, None if q_ref is None else q_ref[i])
        valid[i] = False
        valid[i, bi] = True
        reachable[i, bi] = True
        Q[i, bi] = Qi
    return IKResult(q=Q, reachable=reachable, valid=valid)


def _check_pose_rows(rows: list[list[float]]) -> None:
    """:func:`_check_poses` for one pose as nested lists (the scalar path)."""
    (nx, ox, ax, _), (ny, oy, ay, _), (nz, oz, az, _) = rows[:3]
    if not all(math.isfinite(v) for row in rows for v in row):
        raise ValueError("pose contains NaN or infinite entries")
    if max(abs(nx * nx + ny * ny + nz * nz - 1.0), abs(ox * ox + oy * oy + oz * oz - 1.0),
           abs(nx * ox + ny * oy + nz * oz), abs(ny * oz - nz * oy - ax),
           abs(nz * ox - nx * oz - ay), abs(nx * oy - ny * ox - az)) > 1e-6:
        raise ValueError("pose rotation is not a proper rotation matrix "
                         "(columns must be orthonormal with z = x × y)")
    if rows[3] != [0.0, 0.0, 0.0, 1.0]:
        raise ValueError(f"pose bottom row must be [0, 0, 0, 1], got {rows[3]}")


def _wrap_scalar(v: float) -> float:
    return (v + math.pi) % (2.0 * math.pi) - math.pi


def ik(T: np.ndarray, lengths, limits, q_ref=None) -> tuple[np.ndarray, np.ndarray, str | None]:
    """Closed-form IK of one pose, every solution within limits (SPEC §3).

    A scalar twin of :func:`ik_batch` (same formulas, same branch order) that avoids
    NumPy's per-call overhead for single poses; the tests hold the two equal.

    T: (4, 4) hand pose, m; lengths (L1..L5), m; limits (6, 2) rad; q_ref: optional (6,)
    reference, rad, used only in singular cases.
    Returns ``(Q, branches, reason)``: Q (k, 6) rad with k <= 8 distinct solutions,
    branches (k,) their branch indices, and ``None`` or the reason there is none
    (see :class:`UnreachablePose`).
    """
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"ik expects one pose of shape (4, 4), got {T.shape}")
    L1, L2, L3, L4, L5 = lengths
    rows = T.tolist()
    (nx, ox, ax, px), (ny, oy, ay, py), (nz, oz, az, pz) = rows[:3]
    _check_pose_rows(rows)
    lim = limits.tolist() if isinstance(limits, np.ndarray) else limits
    if math.hypot(px, py, pz) > _FAR:
        return np.zeros((0, 6)), np.zeros(0, dtype=int), "out_of_reach"
    wx, wy, wz = px - L5 * ax, py - L5 * ay, pz - L5 * az
    rho = math.hypot(wx, wy)
    phis = _shoulder_angles(wx, wy, ax, ay, rho, None if q_ref is None else float(q_ref[0]))
    h = wz - L1
    pref = None if q_ref is None else float(q_ref[1]) + float(q_ref[2]) + float(q_ref[3])
    sols: list[list[float]] = []
    branches: list[int] = []
    any_reach = False
    for phi in phis:
        if sols:
            break
        for s in (0, 1):
            q1 = phi + s * math.pi
            c1, s1 = math.cos(q1), math.sin(q1)
            rs = wx * c1 + wy * s1
            terms = (ax * c1 + ay * s1, az, ax * s1 - ay * c1, nx * c1 + ny * s1, nz, ox * c1 + oy * s1, oz)
            found, reach = _shoulder_solutions(q1, rs, h, terms, lengths, lim, pref)
            any_reach |= reach
            for f_e, q in found:
                if not any(max(abs(u - v) for u, v in zip(q, prev)) < 1e-9 for prev in sols):
                    sols.append(q)
                    branches.append(4 * s + f_e)
    reason = None
    if not sols:
        if any_reach:
            reason = "joint_limits"
        elif math.hypot(px, py, pz - L1) <= L2 + L3 + L4 + L5:
            reason = "orientation"
        else:
            reason = "out_of_reach"
    return np.array(sols, dtype=float).reshape(-1, 6), np.array(branches, dtype=int), reason


def _shoulder_angles(wx, wy, ax, ay, rho, q1_ref) -> list[float]:
    """Candidate values of q1 (each with its + π twin), tried in order until one gives a
    solution.

    Away from the base axis: ``atan2(w_y, w_x)``. On it (``rho < 1e-12``) q1 is free: the
    reference's (else 0), then the one that also aligns joint 5 with the approach axis
    (``z1 ∥ a``), the only one left when the elbow is stretched too. Near it the wrist point
    fixes q1 only to ~1e-16 / rho, so those two follow ``atan2`` where they lie within
    ``FAMILY_TOL / rho`` of it (they reproduce the pose to FAMILY_TOL)."""
    free = [0.0 if q1_ref is None else q1_ref]
    if math.hypot(ax, ay) > _AXIS_EPS:
        free.append(math.atan2(ax, -ay))
    if rho < _AXIS_EPS:
        return free
    phi = math.atan2(wy, wx)
    phis = [phi]
    if rho < _NEAR_WRIST:
        window = FAMILY_TOL / rho
        for cand in free:
            for base in (phi, phi + math.pi):
                d = _wrap_scalar(cand - base)
                if abs(d) <= window:
                    phis.append(base + d)
    return phis


def _shoulder_solutions(q1, rs, h, terms, lengths, lim, pref):
    """The in-limit solutions [(2·wrist + elbow, q), ...] of one shoulder branch and whether
    the planar sub-problem had any: the formulas, or the singular family where they fail."""
    ar, az = terms[0], terms[1]
    wrist = math.hypot(ar, az)
    if wrist < _WRIST_EPS:
        found, reach = [], False
    else:
        found, reach = _regular_solutions(q1, rs, h, terms, lengths, lim, math.atan2(az, ar))
    if not found and wrist < _NEAR_WRIST:
        found = _singular_solutions(q1, rs, h, terms, lengths, lim, wrist, pref)
        reach |= bool(found)
    return found, reach


def _regular_solutions(q1, rs, h, terms, lengths, lim, q234_0):
    """The in-limit solutions [(2·wrist + elbow, q list), ...] of one shoulder branch away from
    the wrist singularity, and whether the planar sub-problem had a solution."""
    L1, L2, L3, L4, L5 = lengths
    ar, az, za, nr, nz, orr, oz = terms
    found, any_reach = [], False
    for f in (0, 1):
        q234 = q234_0 + f * math.pi
        c234, s234 = math.cos(q234), math.sin(q234)
        x = rs - L4 * c234
        z = h - L4 * s234
        D = (x * x + z * z - L2 * L2 - L3 * L3) / (2.0 * L2 * L3)
        if abs(D) > 1.0 + REACH_TOL:
            continue
        any_reach = True
        D = min(1.0, max(-1.0, D))
        s3a = math.sqrt(1.0 - D * D)
        q5 = math.atan2(c234 * ar + s234 * az, za)
        q6 = math.atan2(-s234 * nr + c234 * nz, -s234 * orr + c234 * oz)
        base = math.atan2(z, x)
        for e in (0, 1):
            s3 = s3a if e == 0 else -s3a
            q3 = math.atan2(s3, D)
            q2 = base - math.atan2(L3 * s3, L2 + L3 * D)
            q = [_wrap_scalar(v) for v in (q1, q2, q3, q234 - q2 - q3, q5, q6)]
            if all(lo - LIMIT_TOL <= v <= hi + LIMIT_TOL for v, (lo, hi) in zip(q, lim)):
                found.append((2 * f + e, [min(hi, max(lo, v)) for v, (lo, hi) in zip(q, lim)]))
            elif abs(D) > 1.0 - _ELBOW_BAND:
                q = _elbow_band(q, base, D, 1.0 if e == 0 else -1.0, q234, math.hypot(x, z), lengths, lim)
                if q is not None:
                    found.append((2 * f + e, q))
    return found, any_reach


def _elbow_band(q, base, D, sign, q234, reach, lengths, lim):
    """Near a stretched (or folded) elbow the pose fixes q3 only to about sqrt(1e-16 / (1 − |D|)),
    and the q2 and q4 that follow it can land just outside a limit. Every q3 whose elbow
    reaches the wrist's joint-4 origin to FAMILY_TOL m reproduces the pose to that: search
    them for the in-limit one closest to the formula's (None if there is none)."""
    L1, L2, L3, L4, L5 = lengths
    # |cos q3 − D| · L2 · L3 / reach is the reach error; keep it within FAMILY_TOL
    width = FAMILY_TOL * max(reach, 1e-12) / (L2 * L3)
    c_lo, c_hi = max(-1.0, D - width), min(1.0, D + width)
    candidates = sorted({math.acos(c) for c in np.linspace(c_lo, c_hi, 201)} | {math.acos(D)},
                        key=lambda a: abs(a - math.acos(D)))
    for a3 in candidates:
        q3 = sign * a3
        q2 = _wrap_scalar(base - math.atan2(L3 * math.sin(q3), L2 + L3 * math.cos(q3)))
        cand = [q[0], q2, _wrap_scalar(q3), _wrap_scalar(q234 - q2 - q3), q[4], q[5]]
        if all(lo - LIMIT_TOL <= v <= hi + LIMIT_TOL for v, (lo, hi) in zip(cand, lim)):
            return [min(hi, max(lo, v)) for v, (lo, hi) in zip(cand, lim)]
    return None


def _singular_solutions(q1, rs, h, terms, lengths, lim, wrist, pref):
    """At and near the wrist singularity (SPEC §3): the in-limit members of the q234 family
    closest to the reference's q2 + q3 + q4 (``pref``, or without one the shoulder-to-wrist
    direction at the singularity and the pose's own value near it).

    At the singularity (``wrist < _WRIST_EPS``) every q234 gives the pose (q6 absorbs it).
    Near it the pose fixes q234 only to ~1e-16 / wrist rad, which can push a joint on its
    limit, or a stretched elbow, out; members within FAMILY_TOL / wrist of the pose's value
    reproduce the pose to FAMILY_TOL and are searched."""
    ar, az = terms[0], terms[1]
    if wrist < _WRIST_EPS:
        centre = math.atan2(h, rs) if pref is None else pref
        return _family(q1, rs, h, terms, lengths, lim, centre, math.pi, centre)
    window = min(math.pi, FAMILY_TOL / wrist)
    found = []
    for f in (0, 1):
        centre = math.atan2(az, ar) + f * math.pi
        target = centre if pref is None else centre + max(-window, min(window, _wrap_scalar(pref - centre)))
        found += [(2 * f + e, q) for e, q in _family(q1, rs, h, terms, lengths, lim, centre, window, target)]
    return found


def _family_joints(q1, rs, h, wrist_terms, lengths, q234):
    """Joints (M, 2, 6) and planar reach (M,) for candidate values q234 (M,) of one shoulder
    branch: elbow + and - (the formulas of :func:`ik`, vectorised over q234)."""
    L1, L2, L3, L4, L5 = lengths
    ar, az, za, nr, nz, orr, oz = wrist_terms
    c234, s234 = np.cos(q234), np.sin(q234)
    x = rs - L4 * c234
    z = h - L4 * s234
    D = (x * x + z * z - L2 * L2 - L3 * L3) / (2.0 * L2 * L3)
    reach = np.abs(D) <= 1.0 + REACH_TOL
    D = np.clip(D, -1.0, 1.0)
    s3a = np.sqrt(1.0 - D * D)
    Q = np.empty((len(q234), 2, 6))
    Q[:, :, 0] = q1
    Q[:, :, 4] = np.arctan2(c234 * ar + s234 * az, za)[:, None]
    Q[:, :, 5] = np.arctan2(-s234 * nr + c234 * nz, -s234 * orr + c234 * oz)[:, None]
    base = np.arctan2(z, x)
    for e, sign in ((0, 1.0), (1, -1.0)):
        q3 = np.arctan2(sign * s3a, D)
        q2 = base - np.arctan2(L3 * sign * s3a, L2 + L3 * D)
        Q[:, e, 1], Q[:, e, 2], Q[:, e, 3] = q2, q3, q234 - q2 - q3
    return _wrap(Q), reach


def _circle_hits(c1, r1, c2, r2) -> list[np.ndarray]:
    """Intersections of two circles in the plane (a tangent counts once, within 1e-12)."""
    c1, c2 = np.asarray(c1, dtype=float), np.asarray(c2, dtype=float)
    d = float(np.hypot(*(c2 - c1)))
    if d < 1e-15:
        return []
    along = (d * d + r1 * r1 - r2 * r2) / (2 * d)
    h2 = r1 * r1 - along * along
    if h2 < -1e-12:
        return []
    u = (c2 - c1) / d
    base = c1 + along * u
    off = math.sqrt(max(h2, 0.0)) * np.array([-u[1], u[0]])
    return [base + off, base - off]


def _snapped(rs, h, lengths, lim, centre, window) -> list[float]:
    """Values of q234 at which, on the singular family of one shoulder, joint 2 or 3 sits
    exactly on a limit or the elbow is exactly stretched. A member with two joints on their
    limits is a single point of the family that no grid finds; these values do."""
    L1, L2, L3, L4, L5 = lengths
    hits = []
    for q3 in (lim[2][0], lim[2][1], 0.0):               # |joint-4 origin| fixed by q3
        radius = math.sqrt(max(L2 * L2 + L3 * L3 + 2 * L2 * L3 * math.cos(q3), 0.0))
        hits += _circle_hits((rs, h), L4, (0.0, 0.0), radius)
    for q2 in (lim[1][0], lim[1][1]):                    # elbow fixed by q2
        hits += _circle_hits((rs, h), L4, (L2 * math.cos(q2), L2 * math.sin(q2)), L3)
    values = [math.atan2(h - P[1], rs - P[0]) for P in hits]
    return [centre + _wrap_scalar(v - centre) for v in values if abs(_wrap_scalar(v - centre)) <= window]


def _family(q1, rs, h, wrist_terms, lengths, lim, centre, window, target, n_grid=361):
    """The in-limit solutions of the one-parameter family ``q234 ∈ centre ± window`` of one
    shoulder branch, each elbow's with q234 closest to ``target``: [(elbow, q list), ...].

    A grid finds the in-limit values; bisection then moves the chosen one towards the
    target up to the edge of the in-limit set (to 1e-12 rad)."""
    lim = np.asarray(lim, dtype=float)
    grid = np.concatenate([centre + np.linspace(-window, window, n_grid), [target],
                           _snapped(rs, h, lengths, lim, centre, window)])
    # A tolerance far tighter than LIMIT_TOL first: the member is chosen on the edge of the
    # in-limit set, where clipping by LIMIT_TOL would move the hand by up to 1e-9 × reach.
    # LIMIT_TOL only where nothing else is in limits (a stretched elbow fixes q3 only to ~1e-8).
    for tol in (1e-12, LIMIT_TOL):
        found = _family_members(q1, rs, h, wrist_terms, lengths, lim, grid, target, tol)
        if found:
            return found
    return []


def _family_members(q1, rs, h, wrist_terms, lengths, lim, grid, target, tol):
    lo, hi = lim[:, 0] - tol, lim[:, 1] + tol

    def valid(q234):
        Q, reach = _family_joints(q1, rs, h, wrist_terms, lengths, np.atleast_1d(q234))
        ok = np.all((Q >= lo) & (Q <= hi), axis=-1) & reach[:, None]
        return Q, ok

    Q, ok = valid(grid)
    found = []
    for e in (0, 1):
        if not ok[:, e].any():
            continue
        dist = np.where(ok[:, e], np.abs(_wrap(grid - target)), np.inf)
        good = grid[int(np.argmin(dist))]
        bad = good + _wrap_scalar(target - good)
        if dist.min() > 0:                      # bisect between the in-limit value and the target
            for _ in range(60):
                mid = 0.5 * (good + bad)
                if valid(mid)[1][0, e]:
                    good = mid
                else:
                    bad = mid
                if abs(bad - good) < 1e-12:
                    break
        q = np.clip(valid(good)[0][0, e], lim[:, 0], lim[:, 1])
        found.append((e, q.tolist()))
    return found


def select_closest(Q: np.ndarray, valid: np.ndarray, q_ref: np.ndarray):
    """SPEC §3 selection rule: the valid solution minimising Σ_i (q_i − q_ref_i)².

    Q: (..., k, 6) rad (k = 8 from :func:`ik_batch`, or the k solutions of :func:`ik`);
    valid: (..., k) bool; q_ref: (..., 6) rad.
    Returns (index (...,) int, any_valid (...,) bool); index is 0 where none is valid.
    """
    cost = np.sum((np.asarray(Q) - np.asarray(q_ref)[..., None, :]) ** 2, axis=-1)
    cost = np.where(valid, cost, np.inf)
    return np.argmin(cost, axis=-1), np.any(valid, axis=-1)

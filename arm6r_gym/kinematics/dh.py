"""The arm's Denavit-Hartenberg model, pure NumPy: the DH table, the joint transforms, link
frames and forward kinematics, poses from position and roll-pitch-yaw and back, and the checks
that a pose is a proper rigid transform. Lengths are metres, angles radians, poses 4×4
homogeneous transforms of the hand frame in the base frame, batch dimensions first.
See docs/mathematics.md#the-arm-and-its-dh-model and docs/mathematics.md#forward-kinematics.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "ALPHA",
    "check_pose_rows",
    "check_poses",
    "dh_transforms",
    "fk",
    "link_frames",
    "pose_from_xyzrpy",
    "xyzrpy_from_pose",
]

#: DH twist angles alpha_i of the fixed structure, rad (docs/mathematics.md#the-arm-and-its-dh-model).
ALPHA = np.array([np.pi / 2, 0.0, 0.0, -np.pi / 2, np.pi / 2, 0.0])


# ----------------------------------------------------------------------------- forward


def dh_transforms(q: np.ndarray, lengths) -> np.ndarray:
    """Joint transforms A_1..A_6 (docs/mathematics.md#the-arm-and-its-dh-model).

    ``A_i = Rot_z(q_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(alpha_i)`` with
    ``d = (L1, 0, 0, 0, 0, L5)``, ``a = (0, L2, L3, L4, 0, 0)`` and :data:`ALPHA`.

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
    """Frames 0 (base) to 6 (hand H) in the base frame (docs/mathematics.md#forward-kinematics).

    q: (..., 6) rad. Returns (..., 7, 4, 4); frame i is A_1 ... A_i, frame 0 the identity.
    """
    A = dh_transforms(q, lengths)
    F = np.empty(A.shape[:-3] + (7, 4, 4))
    F[..., 0, :, :] = np.eye(4)
    for i in range(6):
        F[..., i + 1, :, :] = F[..., i, :, :] @ A[..., i, :, :]
    return F


def fk(q: np.ndarray, lengths) -> np.ndarray:
    """Hand pose T = A_1 ... A_6 (docs/mathematics.md#forward-kinematics). q: (..., 6) rad -> (..., 4, 4), m.

    Example: at q = 0 the hand points along -y of the base frame (docs/mathematics.md#the-arm-and-its-dh-model).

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

    ``R = Rot_z(yaw) · Rot_y(pitch) · Rot_x(roll)`` (docs/mathematics.md#the-arm-and-its-dh-model).
    Returns (..., 4, 4).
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


# ------------------------------------------------------------------------ pose checks


def check_poses(T: np.ndarray) -> np.ndarray:
    """Hand poses (..., 4, 4) as a float array, checked: finite, bottom row [0, 0, 0, 1] and a
    proper rotation (to 1e-6); ValueError otherwise."""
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


def check_pose_rows(rows: list[list[float]]) -> None:
    """:func:`check_poses` for one pose as nested lists (the scalar path)."""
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

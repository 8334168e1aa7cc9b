"""Kinematics of the 6R arm, pure NumPy: the DH model and forward kinematics (:mod:`.dh`), the
closed-form inverse kinematics (:mod:`.inverse`) and its singular families (:mod:`.singular`),
with the tolerances they share (:mod:`.tolerances`).
"""

from arm6r_gym.kinematics.dh import ALPHA, dh_transforms, fk, link_frames, pose_from_xyzrpy, xyzrpy_from_pose
from arm6r_gym.kinematics.inverse import (
    BRANCH_NAMES,
    FAMILY_TOL,
    LIMIT_TOL,
    REACH_TOL,
    IKResult,
    UnreachablePose,
    ik,
    ik_batch,
    select_closest,
)

__all__ = [
    "ALPHA",
    "BRANCH_NAMES",
    "FAMILY_TOL",
    "LIMIT_TOL",
    "REACH_TOL",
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

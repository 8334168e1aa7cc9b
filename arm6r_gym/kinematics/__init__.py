"""Kinematics of the 6R arm, pure NumPy: forward kinematics, the closed-form inverse kinematics
and its singular families (:mod:`.ik`)."""

from arm6r_gym.kinematics.ik import (
    ALPHA,
    BRANCH_NAMES,
    FAMILY_TOL,
    LIMIT_TOL,
    REACH_TOL,
    IKResult,
    UnreachablePose,
    dh_transforms,
    fk,
    ik,
    ik_batch,
    link_frames,
    pose_from_xyzrpy,
    select_closest,
    xyzrpy_from_pose,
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

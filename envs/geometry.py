"""Distances between the arm and a box, pure NumPy: the exact distance from line segments (and
points) to a box turned about the vertical, and the arm as capsules around its link segments
plus a box around the gripper, so a planned joint trajectory can be checked against an
obstacle without a simulator.

The shapes enclose what :func:`arm6r_gym.sim.urdf.build_urdf` gives the simulator: link ``i``
is a cylinder of ``LINK_RADIUS_FACTORS[i] · link_radius`` along the DH link from joint ``i``
(a capsule of that radius around the segment holds it), the gripper's palm and both fingers
at any opening lie in one box in the hand frame. ``tests/test_wall.py`` checks the distances
against PyBullet's own closest points.

>>> box = Box(centre=(0.0, 0.0, 0.5), half_extents=(0.1, 0.2, 0.5), yaw=0.0)
>>> round(float(segment_box_distance([0.3, -1.0, 1.2], [0.3, 1.0, 1.2], box)), 6)   # √(0.2² + 0.2²)
0.282843
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["FINGER_TIP_BEYOND_H", "LINK_NAMES", "LINK_RADIUS_FACTORS", "PALM_THICKNESS", "ArmShape", "Box",
           "point_box_distance", "segment_box_distance"]

#: The radius of each link's cylinder in the simulator, as a multiple of the arm's ``link_radius``
#: (link1 the column, link5 the short wrist, link6 the hand link up to the palm).
LINK_RADIUS_FACTORS = (1.2, 1.0, 0.85, 0.7, 0.7, 0.5)
#: The simulated wrist cylinder's length, as a multiple of ``link_radius``.
WRIST_LENGTH_FACTOR = 0.6
#: The palm plate's thickness (m) and how far the finger tips reach past H, as a fraction of
#: the finger length (as the simulator builds them).
PALM_THICKNESS = 0.01
FINGER_TIP_BEYOND_H = 0.4
#: The names of the parts :meth:`ArmShape.distances` reports, in order.
LINK_NAMES = ("link1", "link2", "link3", "link4", "link5", "link6", "gripper")


@dataclass(frozen=True)
class Box:
    """A box of ``half_extents`` (3,) m along its own axes, centred at ``centre`` (3,) m, its x
    and y axes turned ``yaw`` rad about the vertical (its z axis stays vertical)."""

    centre: tuple[float, float, float]
    half_extents: tuple[float, float, float]
    yaw: float = 0.0

    @property
    def rotation(self) -> np.ndarray:
        """3×3: the box's axes (columns) in the world."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def to_local(self, points) -> np.ndarray:
        """Points (..., 3) m in the box's frame (its centre the origin, its axes the frame's)."""
        return (np.asarray(points, dtype=float) - np.asarray(self.centre, dtype=float)) @ self.rotation

    def corners(self) -> np.ndarray:
        """(8, 3) the corners in the world, m."""
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        return np.asarray(self.centre, dtype=float) + (signs * np.asarray(self.half_extents)) @ self.rotation.T


def _outside_sq(p: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Squared distance from local points (..., 3) to the box [-h, h]."""
    return np.sum(np.maximum(np.abs(p) - h, 0.0) ** 2, axis=-1)


def point_box_distance(points, box: Box) -> np.ndarray:
    """(...,) distance (m) from points (..., 3) to the box, 0 inside."""
    return np.sqrt(_outside_sq(box.to_local(points), np.asarray(box.half_extents, dtype=float)))


def segment_box_distance(a, b, box: Box) -> np.ndarray:
    """(...,) the exact distance (m) from segments a→b ((..., 3) each) to the box, 0 where they
    meet it.

    Along a segment p(t) = a + t·(b − a), t ∈ [0, 1], the squared distance to the box is convex
    and, between the t where p crosses one of the box's six face planes, a quadratic with
    fixed terms: its minimum over each such interval (the stationary point clamped into it)
    is exact, and the least of them is the distance."""
    h = np.asarray(box.half_extents, dtype=float)
    a = box.to_local(a)
    d = box.to_local(b) - a
    with np.errstate(divide="ignore", invalid="ignore"):
        crossings = np.concatenate([(h - a) / d, (-h - a) / d], axis=-1)
    crossings = np.clip(np.where(np.isfinite(crossings), crossings, 0.0), 0.0, 1.0)
    ends = np.zeros(a.shape[:-1] + (1,))
    knots = np.sort(np.concatenate([ends, ends + 1.0, crossings], axis=-1), axis=-1)       # (..., 8)
    lo, hi = knots[..., :-1], knots[..., 1:]
    mid = 0.5 * (lo + hi)
    p_mid = a[..., None, :] + mid[..., None] * d[..., None, :]                               # (..., 7, 3)
    side = np.where(p_mid > h, 1.0, np.where(p_mid < -h, -1.0, 0.0))                          # the active faces
    sd = side * d[..., None, :]
    num = np.sum(sd * (h - side * a[..., None, :]), axis=-1)
    den = np.sum(sd * sd, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_min = np.where(den > 0.0, num / den, mid)
    t = np.concatenate([knots, np.clip(t_min, lo, hi)], axis=-1)                              # (..., 15)
    p = a[..., None, :] + t[..., None] * d[..., None, :]
    return np.sqrt(np.min(_outside_sq(p, h), axis=-1))


#: The gripper box's 12 edges, as pairs of corner indices (corners ordered as Box.corners).
_EDGES = np.array([(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1])


class ArmShape:
    """The arm as the simulator builds it, for distances to a box: a capsule around each link's
    cylinder (link ``i`` from joint ``i`` along its DH link, radius ``LINK_RADIUS_FACTORS[i] ·
    link_radius``) and a box around the gripper in the hand frame H (the palm and both
    fingers at any opening: the pads' full travel across the approach axis, from the palm's
    back face to the finger tips)."""

    def __init__(self, arm):
        self.arm = arm
        r = arm.link_radius
        g = arm.gripper
        L5 = arm.lengths[4]
        tip = FINGER_TIP_BEYOND_H * g.finger_length
        palm_back = tip - g.finger_length - PALM_THICKNESS      # along z_H, from H
        #: the link capsules' radii (6,), m
        self.radii = np.array(LINK_RADIUS_FACTORS) * r
        #: link6's cylinder ends at the palm: its length along z of frame 5 (m)
        self.hand_link_length = max(L5 + palm_back, 1e-3)
        self.wrist_length = WRIST_LENGTH_FACTOR * r
        half_y = g.max_opening / 2 + g.finger_thickness
        #: the gripper box in the hand frame: centre (3,) and half extents (3,), m
        self.gripper_centre = np.array([0.0, 0.0, 0.5 * (palm_back + tip)])
        self.gripper_half = np.array([g.finger_width / 2, half_y, 0.5 * (tip - palm_back)])

    def segments(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The arm at joints ``q`` (..., 6) rad as segments: starts and ends (..., 18, 3) m and
        radii (18,) m: the six links' capsules, then the gripper box's 12 edges (radius 0)."""
        F = self.arm.link_frames(np.asarray(q, dtype=float))
        o = F[..., :3, 3]                                       # joint origins, (..., 7, 3)
        z = F[..., :3, 2]
        starts = [o[..., 0, :], o[..., 1, :], o[..., 2, :], o[..., 3, :], o[..., 4, :], o[..., 5, :]]
        ends = [o[..., 1, :], o[..., 2, :], o[..., 3, :], o[..., 4, :],
                o[..., 4, :] + self.wrist_length * z[..., 4, :],
                o[..., 5, :] + self.hand_link_length * z[..., 5, :]]
        H = F[..., 6, :, :]
        signs = np.array([[x, y, w] for x in (-1, 1) for y in (-1, 1) for w in (-1, 1)], dtype=float)
        local = self.gripper_centre + signs * self.gripper_half                                  # (8, 3)
        corners = np.einsum("...ij,kj->...ki", H[..., :3, :3], local) + H[..., None, :3, 3]     # (..., 8, 3)
        a = np.concatenate([np.stack(starts, axis=-2), corners[..., _EDGES[:, 0], :]], axis=-2)
        b = np.concatenate([np.stack(ends, axis=-2), corners[..., _EDGES[:, 1], :]], axis=-2)
        return a, b, np.concatenate([self.radii, np.zeros(len(_EDGES))])

    def distances(self, q, box: Box) -> np.ndarray:
        """(..., 7) distance (m) from each part of :data:`LINK_NAMES` to the box, 0 where it
        meets the box (the capsules' surfaces: a negative value is a depth inside)."""
        a, b, radii = self.segments(q)
        d = segment_box_distance(a, b, box) - radii
        return np.concatenate([d[..., :6], d[..., 6:].min(axis=-1, keepdims=True)], axis=-1)

    def clearance(self, q, box: Box) -> np.ndarray:
        """(...,) the least distance (m) from the arm at joints ``q`` (..., 6) to the box."""
        return self.distances(q, box).min(axis=-1)

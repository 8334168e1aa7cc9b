"""Joint-space trajectories through via-points with cubic or quintic polynomials
(docs/mathematics.md#joint-trajectories).

Every joint is planned independently and all joints share the via-point times. A segment
``j`` runs from ``times[j]`` to ``times[j+1]`` (duration ``T_j``) in local time
``τ = t − times[j]``:

* cubic: ``q(τ) = c0 + c1 τ + c2 τ² + c3 τ³`` from position and velocity at both ends;
* quintic: ``q(τ) = c0 + ... + c5 τ⁵`` from position, velocity and acceleration at both ends.

Boundary values at the via-points (``via_rule``):

* ``"source"`` (the study's heuristic, docs/mathematics.md#the-via-point-velocity-rule): start
  and goal at rest (zero velocity and acceleration); at an intermediate via-point ``i`` the
  velocity is the mean of the average velocities of the two segments meeting there,
  ``v_i = ((q_i − q_{i−1}) / T_{i−1} + (q_{i+1} − q_i) / T_i) / 2``, and the acceleration is
  the mean of those segments' average accelerations, ``ā_j = (v_{j+1} − v_j) / T_j``,
  ``a_i = (ā_{i−1} + ā_i) / 2``;
* ``"rest"``: zero velocity and acceleration at every via-point (rest-to-rest segments).

``method="spline"`` (beyond the source): the C²-continuous cubic spline through all the
via-points with rest at both ends (SciPy's ``CubicSpline`` with clamped ends). Its
acceleration is continuous at the via-points, like the quintic's, without the quintic's jerk
peaks between them; it sets its own interior velocities (``via_rule`` "source" is the only
one that applies with more than two via-points). With two via-points it is the cubic.

Example: a single rest-to-rest quintic is the minimum-jerk profile
``q0 + (q1 − q0)(10 s³ − 15 s⁴ + 6 s⁵)``, ``s = t / T``:

>>> traj = plan([[0.0], [1.0]], [0.0, 2.0], method="quintic")
>>> round(float(traj.at(1.0)[0][0]), 12), len(traj.t)
(0.5, 41)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "MAX_SAMPLES",
    "METHODS",
    "MIN_SEGMENT",
    "VIA_RULES",
    "Trajectory",
    "cubic_coefficients",
    "plan",
    "quintic_coefficients",
    "via_point_boundary_values",
]

METHODS = ("cubic", "quintic", "spline")
#: Shortest segment plan() accepts, s: below it the coefficients (∝ 1/T⁵) lose the end
#: points to rounding (a 1e-8 s segment misses its end by 0.03 rad).
MIN_SEGMENT = 1e-3
#: Most samples plan() returns (about 200 MB of arrays for 6 joints).
MAX_SAMPLES = 5_000_000
VIA_RULES = ("source", "rest")


def cubic_coefficients(q0, q1, v0, v1, T) -> np.ndarray:
    """Cubic segment coefficients (c0..c3), vectorised over any broadcast shape.

    q0, q1: positions, v0, v1: velocities at τ = 0 and τ = T; T > 0: duration, s.
    Returns (..., 4): q(τ) = Σ c_k τ^k.
    """
    q0, q1, v0, v1, T = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (q0, q1, v0, v1, T)))
    dq = q1 - q0
    c2 = 3.0 * dq / T**2 - (2.0 * v0 + v1) / T
    c3 = -2.0 * dq / T**3 + (v0 + v1) / T**2
    return np.stack([q0, v0, c2, c3], axis=-1)


def quintic_coefficients(q0, q1, v0, v1, a0, a1, T) -> np.ndarray:
    """Quintic segment coefficients (c0..c5), vectorised over any broadcast shape.

    Position, velocity and acceleration at τ = 0 (q0, v0, a0) and τ = T (q1, v1, a1).
    Returns (..., 6): q(τ) = Σ c_k τ^k (the standard closed form of the 6×6 system).
    """
    q0, q1, v0, v1, a0, a1, T = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (q0, q1, v0, v1, a0, a1, T)))
    return _quintic(q0, q1, v0, v1, a0, a1, T)


def _quintic(q0, q1, v0, v1, a0, a1, T):
    dq = q1 - q0
    T2, T3 = T * T, T * T * T
    c3 = (20.0 * dq - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3)
    c4 = (-30.0 * dq + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (2.0 * T3 * T)
    c5 = (12.0 * dq - 6.0 * (v1 + v0) * T - (a0 - a1) * T2) / (2.0 * T3 * T2)
    return np.stack([q0, v0, 0.5 * a0, c3, c4, c5], axis=-1)


def via_point_boundary_values(q_via: np.ndarray, times: np.ndarray, via_rule: str = "source"):
    """Velocities and accelerations at every via-point (docs/mathematics.md#the-via-point-velocity-rule).

    q_via: (K, n) positions; times: (K,) s. Returns (v, a), each (K, n).
    """
    K = q_via.shape[0]
    v = np.zeros_like(q_via)
    a = np.zeros_like(q_via)
    if via_rule == "rest" or K == 2:
        return v, a
    T = (times[1:] - times[:-1])[:, None]                         # (K-1, 1)
    seg_vel = (q_via[1:] - q_via[:-1]) / T                        # average velocity per segment
    v[1:-1] = 0.5 * (seg_vel[:-1] + seg_vel[1:])
    seg_acc = (v[1:] - v[:-1]) / T                                # average acceleration
    a[1:-1] = 0.5 * (seg_acc[:-1] + seg_acc[1:])
    return v, a


def _spline_coefficients(q_via: np.ndarray, times: np.ndarray, via_rule: str) -> np.ndarray:
    """(K-1, n, 6) coefficients of the C²-continuous cubic spline through every via-point with
    zero velocity at both ends (SciPy's ``CubicSpline``, ``bc_type="clamped"``)."""
    from scipy.interpolate import CubicSpline

    if via_rule == "rest" and len(times) > 2:
        raise ValueError("method='spline' chooses its own velocities at interior via-points; "
                         "via_rule='rest' applies only to cubic and quintic")
    spline = CubicSpline(times, q_via, axis=0, bc_type="clamped")
    coeffs = np.zeros(q_via[:-1].shape + (6,))
    coeffs[..., :4] = spline.c[::-1].transpose(1, 2, 0)              # (4, K-1, n), highest power first
    return coeffs


def _head(values: np.ndarray, n: int = 8) -> str:
    """The first n values of an array, for an error message."""
    shown = ", ".join(f"{v:g}" for v in values[:n])
    return f"[{shown}{', ...' if len(values) > n else ''}] ({len(values)} values)"


def _validate(q_via, times, method, dt, via_rule):
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if via_rule not in VIA_RULES:
        raise ValueError(f"via_rule must be one of {VIA_RULES}, got {via_rule!r}")
    q_via = np.asarray(q_via, dtype=float)
    times = np.asarray(times, dtype=float)
    if q_via.ndim == 1:
        q_via = q_via[:, None]
    if q_via.ndim != 2 or q_via.shape[0] < 2:
        raise ValueError(f"q_via must have shape (K, n) with K >= 2 via-points, got {q_via.shape}")
    if times.shape != (q_via.shape[0],):
        raise ValueError(f"times must have shape ({q_via.shape[0]},) to match q_via "
                         f"{q_via.shape}, got {times.shape}")
    if not (np.isfinite(q_via).all() and np.isfinite(times).all()):
        raise ValueError("q_via and times must be finite (found NaN or infinity)")
    durations = np.diff(times)
    if (durations <= 0).any():
        raise ValueError(f"times must be strictly increasing, got {_head(times)}")
    if (durations < MIN_SEGMENT).any():
        j = int(np.argmin(durations))
        raise ValueError(f"segment {j} lasts {durations[j]:.3g} s, shorter than the minimum "
                         f"{MIN_SEGMENT} s (polynomials that short lose the via-points to rounding)")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    return q_via, times


def _sample_times(times: np.ndarray, dt: float) -> np.ndarray:
    """Every dt from the first via-point time, plus every via-point time exactly (grid points
    within 1e-9 s of one give way). Memory is linear in samples plus via-points: each grid
    point is compared with its two neighbouring via-points only (``searchsorted``)."""
    span = times[-1] - times[0]
    n = int(np.floor(span / dt + 1e-9))
    if n + len(times) > MAX_SAMPLES:
        raise ValueError(f"a span of {span:g} s sampled every {dt:g} s gives {n + 1:,} samples, "
                         f"more than {MAX_SAMPLES:,}; use a larger dt")
    grid = times[0] + dt * np.arange(n + 1)
    right = np.searchsorted(times, grid).clip(0, len(times) - 1)
    left = (right - 1).clip(0, None)
    near = np.minimum(np.abs(grid - times[left]), np.abs(grid - times[right])) <= 1e-9
    return np.sort(np.concatenate([grid[~near], times]))


@dataclass(frozen=True)
class Trajectory:
    """A piecewise-polynomial joint trajectory, sampled and evaluable anywhere.

    times: (K,) via-point times, s; coeffs: (K-1, n, 6) per segment and joint, local time;
    t: (M,) sample times (every dt, plus every via-point time exactly);
    q, qd, qdd, qddd: (M, n) rad, rad/s, rad/s², rad/s³ at the samples.
    Before the first and after the last via-point the trajectory holds still.
    """

    times: np.ndarray
    coeffs: np.ndarray
    method: str
    via_rule: str
    dt: float
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray

    @property
    def duration(self) -> float:
        """Time from the first to the last via-point, s."""
        return float(self.times[-1] - self.times[0])

    def evaluate(self, t, side: str = "right"):
        """Position, velocity, acceleration and jerk at times t (any shape), each (..., n).

        At a via-point time ``side="right"`` uses the segment that starts there and
        ``side="left"`` the one that ends there (both give the same value where the
        trajectory is continuous).
        """
        return _evaluate(self.times, self.coeffs, t, side)

    def at(self, t, side: str = "right"):
        """(q, qd, qdd) at times t (any shape), each (..., n)."""
        return self.evaluate(t, side)[:3]


_DERIV = np.array([
    [1, 1, 1, 1, 1, 1],
    [0, 1, 2, 3, 4, 5],
    [0, 0, 2, 6, 12, 20],
    [0, 0, 0, 6, 24, 60],
], dtype=float)


# B[d, k] picks tau^(k-d) (index clipped at 0; _DERIV is 0 where k < d).
_POW_INDEX = np.clip(np.arange(6)[None, :] - np.arange(4)[:, None], 0, None)


def _evaluate(times, coeffs, t, side="right", inside=False):
    t = np.asarray(t, dtype=float)
    flat = t.reshape(-1)
    nseg, n = coeffs.shape[0], coeffs.shape[1]
    idx = np.searchsorted(times, flat, side=side) - 1
    idx = idx.clip(0, nseg - 1)
    tau = flat - times[idx]
    if not inside:
        tau = tau.clip(0.0, times[idx + 1] - times[idx])
    powers = np.empty((flat.size, 6))
    powers[:, 0] = 1.0
    powers[:, 1:] = tau[:, None]
    powers = powers.cumprod(axis=1)                                    # (M, 6): τ^k
    basis = powers[:, _POW_INDEX] * _DERIV                            # (M, 4, 6)
    # value of derivative d: Σ_k k!/(k-d)! c_k τ^(k-d)
    vals = np.matmul(basis, coeffs.transpose(0, 2, 1)[idx])          # (M, 4, n)
    if not inside:
        held = (flat < times[0]) | (flat > times[-1])
        if held.any():
            vals[held, 1:] = 0.0
    shape = t.shape + (n,)
    return tuple(vals[:, d].reshape(shape) for d in range(4))


def plan(q_via, times, method: str = "quintic", dt: float = 0.05,
         via_rule: str = "source") -> Trajectory:
    """Plan a joint trajectory through via-points (docs/mathematics.md#joint-trajectories).

    q_via: (K, n) joint positions (rad), K >= 2 (a (K,) array is one joint); times: (K,)
    strictly increasing arrival times, s; method: "cubic", "quintic" or "spline"; dt: sampling period,
    s (the source's 50 ms); via_rule: "source" or "rest" (module docstring); "spline" is
    the C² cubic spline through all points (module docstring).
    Returns a :class:`Trajectory`. Raises ValueError for mismatched shapes, times not
    strictly increasing, NaN or infinity.
    """
    q_via, times = _validate(q_via, times, method, dt, via_rule)
    v, a = via_point_boundary_values(q_via, times, via_rule)
    T = (times[1:] - times[:-1])[:, None]
    if method == "spline":
        coeffs = _spline_coefficients(q_via, times, via_rule)
    elif method == "cubic":
        coeffs = np.zeros(q_via[:-1].shape + (6,))
        coeffs[..., :4] = cubic_coefficients(q_via[:-1], q_via[1:], v[:-1], v[1:], T)
    else:
        coeffs = _quintic(q_via[:-1], q_via[1:], v[:-1], v[1:], a[:-1], a[1:], T)
    t = _sample_times(times, dt)
    q, qd, qdd, qddd = _evaluate(times, coeffs, t, inside=True)
    return Trajectory(times=times, coeffs=coeffs, method=method, via_rule=via_rule, dt=float(dt),
                      t=t, q=q, qd=qd, qdd=qdd, qddd=qddd)

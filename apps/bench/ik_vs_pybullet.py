"""The closed-form IK against PyBullet's own numerical IK on the same generated URDF: time
per call and the share of poses each solves."""

from __future__ import annotations

import time

import numpy as np

from arm6r_gym.apps.bench.report import Row
from arm6r_gym.robot import Arm6R

__all__ = ["bench_ik_vs_pybullet", "quat_from_matrix"]


def bench_ik_vs_pybullet(n: int = 1000, seed: int = 0) -> list[Row]:
    """Closed-form IK vs PyBullet's ``calculateInverseKinematics`` (the simulator's
    :meth:`~arm6r_gym.sim.Scene.numerical_ik`) on the generated URDF: µs per call and
    position error over ``n`` random reachable poses (FK of random joints within limits).
    PyBullet's damped least squares starts from q = 0 each time, with its default 100
    iterations and with 1,000."""
    from arm6r_gym.sim import Simulator

    arm = Arm6R.default()
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], size=(n, 6))
    T = arm.fk(q_true)
    home = np.zeros(6)
    t_ours = 0.0
    e_ours = []
    for Ti in T:
        t0 = time.perf_counter()
        q = arm.ik_closest(Ti, home)
        t_ours += time.perf_counter() - t0
        e_ours.append(np.linalg.norm(arm.fk(q)[:3, 3] - Ti[:3, 3]))
    e_ours = np.array(e_ours)
    rows = []
    with Simulator(arm) as sim:
        for iters in (100, 1000):
            t_pb = 0.0
            e_pb = []
            for Ti in T:
                sim.reset(home)                                   # PyBullet's IK starts from the present joints
                quat = quat_from_matrix(Ti[:3, :3])
                position = Ti[:3, 3].tolist()
                t0 = time.perf_counter()
                sol = sim.scene.numerical_ik(position, quat, iterations=iters, threshold=1e-10)
                t_pb += time.perf_counter() - t0
                e_pb.append(np.linalg.norm(arm.fk(sol)[:3, 3] - Ti[:3, 3]))
            e_pb = np.array(e_pb)
            rows.append(Row(f"closed-form IK (all branches + selection), {n} poses: time per call",
                            1e6 * t_ours / n, "µs", f"PyBullet calculateInverseKinematics, {iters} iterations",
                            1e6 * t_pb / n, ""))
            rows.append(Row("closed-form IK: share of poses solved within 1 mm", float(np.mean(e_ours < 1e-3)),
                            "fraction", f"PyBullet IK ({iters} iterations), same poses", float(np.mean(e_pb < 1e-3)),
                            f"median error: closed form {np.median(e_ours):.1e} m, PyBullet {np.median(e_pb):.1e} m"))
    return rows


def quat_from_matrix(R: np.ndarray) -> list[float]:
    """(x, y, z, w) quaternion of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    return [float(v) for v in q]

"""The accuracy figures docs/results.md#speed-and-accuracy quotes, measured: the IK round
trip, the simulator's link frames against the DH model, tracking, and the gravity sag the
integral loop removes (the tests assert bounds on the same quantities)."""

from __future__ import annotations

import numpy as np

from arm6r_gym.robot import Arm6R
from arm6r_gym.trajectory import plan

__all__ = ["accuracy_report"]


def accuracy_report(seed: int = 0) -> str:
    """The accuracy table (Markdown): IK round trip over 10,000 random configurations, the
    simulator's frames against ``arm.link_frames`` over 1,000, the RMS tracking error of the
    ball-grasp path of ``seed`` (cubic and quintic) and the hand's error after it without and
    with the integral loop."""
    from arm6r_gym.apps.experiments import scenario_from_seed
    from arm6r_gym.envs.tasks.grasp import BALL
    from arm6r_gym.sim import Simulator

    arm = Arm6R.default()
    rng = np.random.default_rng(seed)
    lines = ["## Accuracy", "", "| quantity | value |", "|---|---:|"]

    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], size=(10_000, 6))
    T = arm.fk(q)
    Q, valid = arm.ik_batch(T)
    wrapped = np.abs((Q - q[:, None] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
    back = arm.fk(Q)
    pos = np.linalg.norm(back[..., :3, 3] - T[:, None, :3, 3], axis=-1)
    rot = np.abs(back[..., :3, :3] - T[:, None, :3, :3]).max(axis=(-1, -2))
    lines += [
        f"| IK, 10,000 random configurations: worst distance of the original from its nearest solution "
        f"| {np.where(valid, wrapped, np.inf).min(axis=1).max():.2e} rad |",
        f"| IK: worst position error of any valid solution | {np.where(valid, pos, 0).max():.2e} m |",
        f"| IK: worst rotation-matrix entry error of any valid solution | {np.where(valid, rot, 0).max():.2e} |",
        f"| IK: valid solutions per pose (mean) | {valid.sum(axis=1).mean():.2f} |",
    ]

    with Simulator(arm) as sim:
        ball = BALL.build(sim)                        # the envs' world: floor, arm, ball
        scene = sim.scene
        pos_err = rot_err = 0.0
        for qi in q[:1000]:
            sim.reset(qi)
            F = arm.link_frames(qi)
            for i in range(6):
                c, s = np.cos(qi[i]), np.sin(qi[i])
                Rz = np.eye(4)
                Rz[:2, :2] = [[c, -s], [s, c]]
                expected, got = F[i] @ Rz, scene.link_matrix(scene.link_ids[i])
                pos_err = max(pos_err, float(np.linalg.norm(got[:3, 3] - expected[:3, 3])))
                cos = (np.trace(got[:3, :3].T @ expected[:3, :3]) - 1) / 2
                rot_err = max(rot_err, float(np.arccos(np.clip(cos, -1, 1))))
        lines += [f"| PyBullet link frames vs `arm.link_frames`, 1,000 configurations: position | {pos_err:.1e} m |",
                  f"| same: rotation | {rot_err:.1e} rad |"]

        sc = scenario_from_seed(seed)
        out_of_the_way = [2.0, 2.0, BALL.radius]
        for method in ("cubic", "quintic"):
            sim.reset(sc.q_via[0])
            scene.place(ball, out_of_the_way)
            sim.hold(0.3)
            stats = sim.execute(plan(sc.q_via, sc.times, method=method, dt=sim.control_period))
            lines.append(f"| RMS joint tracking error, ball-grasp path (seed {seed}), {method}, servo-rate setpoints "
                         f"| {stats.rms_tracking_error:.4f} rad |")
        # the gravity sag: after the path, hold 0.1 s without and with the integral loop
        target = arm.fk(sc.q_via[-1])[:3, 3]
        for gain, label in ((0.0, "without"), (None, "with")):
            sim.reset(sc.q_via[0])                                                # bias 0
            scene.place(ball, out_of_the_way)
            for _ in range(6):                                                    # 0.3 s at rest
                if gain is None:
                    sim.hold(0.05)
                else:
                    sim.servo(sim.setpoint, integral_gain=gain, velocity=np.zeros(6))
            sim.execute(plan(sc.q_via, sc.times, dt=sim.control_period))
            for _ in range(2):
                if gain is None:
                    sim.hold(0.05)
                else:
                    sim.servo(sim.setpoint, integral_gain=gain, velocity=np.zeros(6))
            err = np.linalg.norm(scene.hand_pose()[:3, 3] - target)
            lines.append(f"| hand position error 0.1 s after the path, {label} the integral loop "
                         f"| {1e3 * err:.2f} mm |")
    return "\n".join(lines)

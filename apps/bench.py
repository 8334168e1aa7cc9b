"""Benchmarks printed by ``arm6r bench``: every figure beside a reference measured in the same
run, as a ratio. These are goals to read, not timed tests; ``benchmarks/`` holds thin scripts
over these functions.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from arm6r_gym import kinematics as kin
from arm6r_gym.robot import Arm6R
from arm6r_gym.trajectory import plan

__all__ = ["Row", "bench_kinematics", "format_table", "machine_description", "median_time", "soak"]


@dataclass
class Row:
    """One benchmark line: ``value`` in ``unit`` beside ``reference`` (same unit) and a goal."""

    name: str
    value: float
    unit: str
    reference_name: str
    reference: float
    goal: str = ""

    @property
    def ratio(self) -> float:
        """How many times better than the reference (higher is better for rates,
        reference / value for times)."""
        if self.unit in ("µs", "ms", "s") or "lower is better" in self.unit:
            return self.reference / self.value
        return self.value / self.reference


def machine_description() -> str:
    """CPU model, core count, Python and NumPy versions."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"NumPy {np.__version__}")


def median_time(fn: Callable[[], object], repeat: int = 200, min_time: float = 0.2) -> float:
    """Median wall time of one call to ``fn``, seconds (after one warm-up call)."""
    fn()
    samples = []
    start = time.perf_counter()
    while len(samples) < repeat or time.perf_counter() - start < min_time:
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
        if len(samples) > 100 * repeat:
            break
    return float(np.median(samples))


def _naive_quintic_plan(q_via, times, dt=0.05):
    """Reference: the textbook way, a 6×6 linear solve per segment and joint, then a
    Python loop over samples."""
    v, a = _source_rule_loops(q_via, times)
    out = []
    t_grid = np.arange(times[0], times[-1] + 1e-9, dt)
    for j in range(q_via.shape[1]):
        coeffs = []
        for s in range(len(times) - 1):
            T = times[s + 1] - times[s]
            M = np.array([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                          [1, T, T**2, T**3, T**4, T**5],
                          [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
                          [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3]], dtype=float)
            b = [q_via[s, j], v[s, j], a[s, j], q_via[s + 1, j], v[s + 1, j], a[s + 1, j]]
            coeffs.append(np.linalg.solve(M, b))
        col = []
        for t in t_grid:
            s = min(int(np.searchsorted(times, t, side="right")) - 1, len(times) - 2)
            tau = t - times[s]
            col.append(sum(c * tau**k for k, c in enumerate(coeffs[s])))
        out.append(col)
    return np.array(out).T


def _source_rule_loops(q_via, times):
    K, n = q_via.shape
    v = np.zeros((K, n))
    a = np.zeros((K, n))
    for i in range(1, K - 1):
        v[i] = 0.5 * ((q_via[i] - q_via[i - 1]) / (times[i] - times[i - 1])
                      + (q_via[i + 1] - q_via[i]) / (times[i + 1] - times[i]))
    for i in range(1, K - 1):
        a[i] = 0.5 * ((v[i] - v[i - 1]) / (times[i] - times[i - 1])
                      + (v[i + 1] - v[i]) / (times[i + 1] - times[i]))
    return v, a


def bench_kinematics(n_batch: int = 100_000, seed: int = 0) -> list[Row]:
    """IK (single and batched), FK and planning, each against a same-run reference."""
    arm = Arm6R.default()
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], size=(n_batch, 6))
    T = arm.fk(q)
    rows = []

    t_single = median_time(lambda: arm.ik(T[0]), repeat=2000)
    t_batch1 = median_time(lambda: arm.ik_batch(T[:1]), repeat=500)
    rows.append(Row("IK, one pose, all 8 branches", t_single * 1e6, "µs",
                    "vectorised ik_batch on 1 pose", t_batch1 * 1e6, "≤ 30 µs"))

    t0 = time.perf_counter()
    arm.ik_batch(T)
    t_vec = time.perf_counter() - t0
    n_loop = min(5000, n_batch)
    t0 = time.perf_counter()
    for Ti in T[:n_loop]:
        arm.ik(Ti)
    t_loop = (time.perf_counter() - t0) / n_loop
    rows.append(Row(f"IK, batch of {n_batch:,} poses", n_batch / t_vec, "poses/s",
                    "Python loop over single-pose ik", 1.0 / t_loop,
                    "≥ 300,000 /s and ≥ 20× the loop"))

    t0 = time.perf_counter()
    arm.fk(q)
    t_fk = time.perf_counter() - t0
    t0 = time.perf_counter()
    for qi in q[:n_loop]:
        kin.fk(qi, arm.lengths)
    t_fk_loop = (time.perf_counter() - t0) / n_loop
    rows.append(Row(f"FK, batch of {n_batch:,} configurations", n_batch / t_fk, "configs/s",
                    "Python loop over single fk", 1.0 / t_fk_loop, ""))

    q_via = rng.uniform(-1, 1, size=(4, 6))
    times = np.array([0.0, 1.0, 2.0, 3.0])
    t_plan = median_time(lambda: plan(q_via, times, "quintic"), repeat=2000)
    t_naive = median_time(lambda: _naive_quintic_plan(q_via, times), repeat=20)
    rows.append(Row("plan, 4 via-points × 6 joints, quintic, 50 ms", t_plan * 1e6, "µs",
                    "6×6 solve per segment + Python sample loop", t_naive * 1e6, "≤ 100 µs"))
    t_cubic = median_time(lambda: plan(q_via, times, "cubic"), repeat=2000)
    rows.append(Row("plan, 4 via-points × 6 joints, cubic, 50 ms", t_cubic * 1e6, "µs",
                    "6×6 solve per segment + Python sample loop", t_naive * 1e6, "≤ 100 µs"))
    return rows


def _fmt(v: float) -> str:
    if v >= 1e4:
        return f"{v:,.0f}"
    if v >= 100:
        return f"{v:.0f}"
    return f"{v:.3g}"


def format_table(rows: list[Row], title: str) -> str:
    """A plain-text (Markdown) table with the machine line on top."""
    lines = [f"## {title}", "", f"machine: {machine_description()}", "",
             "| benchmark | value | unit | reference (same run) | reference value | ratio | goal |",
             "|---|---:|---|---|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r.name} | {_fmt(r.value)} | {r.unit} | {r.reference_name} | "
                     f"{_fmt(r.reference)} | {r.ratio:.2f}× | {r.goal} |")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- environments

def _run_policy(env, n_steps: int, seed: int = 0, policy=None) -> tuple[float, float, int]:
    """(wall s, simulated s, env steps) of ``n_steps`` steps of ``policy`` (default: uniform
    random actions); resets are not timed."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    wall = sim_time = 0.0
    actions = rng.uniform(-1, 1, (n_steps,) + env.action_space.shape).astype(np.float32)
    for i in range(n_steps):
        a = actions[i] if policy is None else policy.predict(obs)[0]
        t0 = time.perf_counter()
        obs, _, term, trunc, info = env.step(a)
        wall += time.perf_counter() - t0
        sim_time += info["sim_time"]
        if term or trunc:
            obs, _ = env.reset()
    return wall, sim_time, n_steps


def _raw_stepping(n_physics_steps: int) -> float:
    """Wall s of ``stepSimulation`` alone on the same scene, arm under its motors."""
    from arm6r_gym.envs.core import HOME_HAND_POSITION
    from arm6r_gym.sim import Simulator

    arm = Arm6R.default()
    sim = Simulator(arm)
    q = arm.ik_closest(arm.pose(*HOME_HAND_POSITION, np.pi, 0, 0), np.zeros(6))
    sim.reset(q, ball_position=[0.5, 0.0, 0.025])
    step = sim.client.stepSimulation
    t0 = time.perf_counter()
    for _ in range(n_physics_steps):
        step()
    wall = time.perf_counter() - t0
    sim.close()
    return wall


def measure_mode(mode: str, n: int, use_policy: bool, metering: bool = True, **env_kwargs) -> dict:
    import gymnasium as gym

    from arm6r_gym.agents import PlannerPolicy

    env = gym.make(f"Arm6RBallGrasp{mode}-v0", **env_kwargs)
    sim = env.unwrapped.sim
    sim.metering = metering
    policy = PlannerPolicy(env) if use_policy else None
    _run_policy(env, 2, policy=policy)                          # warm-up
    sim.physics_wall = 0.0
    wall, sim_time, steps = _run_policy(env, n, policy=policy)
    out = {"wall": wall, "sim_time": sim_time, "steps": steps, "physics": sim.physics_wall,
           "physics_steps": int(round(sim_time / sim.physics_dt))}
    env.close()
    return out


def overhead_floor_parts() -> dict:
    """Seconds of what one EEDelta step must spend outside stepSimulation: per physics step
    one ramp setpoint (``control``) and one torque-meter read (``read``), per step one
    closed-form IK with the least-joint-change rule (``ik``) and one observation (``obs``)."""
    import gymnasium as gym

    env = gym.make("Arm6RBallGraspEEDelta-v0")
    base = env.unwrapped
    env.reset(seed=0)
    sim, arm, q = base.sim, base.arm, base.robot.q_cmd
    fast, ql, zero = sim._fast, q.tolist(), [0.0] * 6
    pose = arm.fk(q)
    parts = {
        "control": median_time(lambda: sim._control(targetPositions=ql, targetVelocities=zero), repeat=2000),
        "read": median_time(lambda: fast["getJointStates"](sim.robot, sim.joint_ids), repeat=2000),
        "ik": median_time(lambda: arm.ik_closest(pose, q), repeat=500),
        "obs": median_time(lambda: (sim._cache.clear(), base._get_obs()), repeat=500),
    }
    env.close()
    return parts


def overhead_floor(parts: dict, physics_steps: int) -> float:
    """Seconds per EEDelta step of :func:`overhead_floor_parts` with ``physics_steps`` per step."""
    return physics_steps * (parts["control"] + parts["read"]) + parts["ik"] + parts["obs"]


def _overhead_floor_row(n: int = 500) -> Row:
    """The floor against the time inside stepSimulation per EEDelta step, same run."""
    m = measure_mode("EEDelta", n, use_policy=False)
    floor = overhead_floor(overhead_floor_parts(), round(m["physics_steps"] / m["steps"]))
    physics = m["physics"] / m["steps"]
    return Row("EEDelta: overhead floor (ramp setpoints, torque-meter reads, IK, observation) over stepSimulation",
               100 * floor / physics, "% (lower is better)", "the env overhead goal", 20.0,
               f"{1e6 * floor:.0f} µs against {1e6 * physics:.0f} µs inside stepSimulation per step")


def bench_env(quick: bool = False) -> list[Row]:
    """Real-time factor and overhead of every mode, steps/s of the low-level modes, what the
    torque meter costs, and the closed-form IK against PyBullet's own IK on the same URDF.

    The via-point modes run the reference policy (every decision a real motion; random
    via-points are half unreachable and move nothing); the low-level modes random actions.
    References, measured in the same run: the wall time spent inside ``stepSimulation``
    (same scene, same physics steps: the rest is env logic, so ``wall / physics − 1`` is the
    overhead), and raw stepping of a fresh, resting scene for the same number of steps.
    """
    import arm6r_gym  # noqa: F401  (registers the ids)

    rows = []
    budget = {"ViaPoint": 60, "ViaSequence": 20, "EEDelta": 2000, "JointDelta": 2000}
    for mode, n in budget.items():
        n = max(5, n // 5) if quick else n
        via = mode.startswith("Via")
        m = measure_mode(mode, n, use_policy=via)
        raw = _raw_stepping(m["physics_steps"])
        overhead = 100 * (m["wall"] / m["physics"] - 1)
        actions = "reference policy" if via else "random actions"
        rows.append(Row(f"{mode}: real-time factor, {actions} ({m['steps']} steps), servo-rate setpoints",
                        m["sim_time"] / m["wall"], "sim s / wall s",
                        "raw stepSimulation of a resting scene, same steps", m["sim_time"] / raw,
                        "≥ 100" if mode == "ViaPoint" else ""))
        rows.append(Row(f"{mode}: wall time per simulated second", 1e3 * m["wall"] / m["sim_time"], "ms",
                        "time inside stepSimulation in the same run", 1e3 * m["physics"] / m["sim_time"],
                        f"env overhead {overhead:.1f}% (goal ≤ {35 if via else 20}%)"))
        if not via:
            rows.append(Row(f"{mode}: env steps per second at 20 Hz control", m["steps"] / m["wall"], "steps/s",
                            "stepSimulation alone, same run", m["steps"] / m["physics"],
                            "≥ 1,500 /s" if mode == "EEDelta" else ""))
    # what reading the motors after every physics step costs (info's peak_torque, work, ...)
    n = 12 if quick else 60
    on = measure_mode("ViaPoint", n, use_policy=True)
    off = measure_mode("ViaPoint", n, use_policy=True, metering=False)
    rows.append(Row("ViaPoint: real-time factor with the torque meter", on["sim_time"] / on["wall"], "sim s / wall s",
                    "the same run without it", off["sim_time"] / off["wall"], "cost ≤ 10% (ratio ≥ 0.9)"))
    stair = measure_mode("ViaPoint", n, use_policy=True, setpoint_period=0.05)
    rows.append(Row("ViaPoint: real-time factor, servo-rate setpoints", on["sim_time"] / on["wall"], "sim s / wall s",
                    "50 ms setpoints (the envs before)", stair["sim_time"] / stair["wall"], ""))
    # the fastest physics that still holds the ball (benchmarks/pipeline_levers.py: with fewer
    # solver iterations per simulated second the fingers sink into it and it slips)
    fast = measure_mode("ViaPoint", n, use_policy=True, physics_hz=120, solver_iterations=100)
    rows.append(Row("ViaPoint: real-time factor at 120 Hz / 100 solver iterations", fast["sim_time"] / fast["wall"],
                    "sim s / wall s", "240 Hz / 50 iterations (the default), same run", on["sim_time"] / on["wall"],
                    "fastest setting that holds the ball"))
    rows.append(_overhead_floor_row(100 if quick else 500))
    # image observations (TinyRenderer, headless): what an 84×84 camera image costs per step
    n = 100 if quick else 500
    state = measure_mode("EEDelta", n, use_policy=False)
    image = measure_mode("EEDelta", n, use_policy=False, obs_mode="rgb")
    rows.append(Row("EEDelta, obs_mode='rgb' (84×84 image): env steps per second", image["steps"] / image["wall"],
                    "steps/s", "obs_mode='state', same run", state["steps"] / state["wall"],
                    f"image cost {1e3 * (image['wall'] - state['wall']) / n:.2f} ms per step"))
    rows.extend(bench_ik_vs_pybullet(n=200 if quick else 1000))
    return rows


def bench_ik_vs_pybullet(n: int = 1000, seed: int = 0) -> list[Row]:
    """Closed-form IK vs ``calculateInverseKinematics`` on the generated URDF: µs per call and
    position error over ``n`` random reachable poses (FK of random joints within limits).
    PyBullet's damped least squares starts from q = 0 each time, with its default 100
    iterations and with 1,000."""
    from arm6r_gym.sim import Simulator

    arm = Arm6R.default()
    sim = Simulator(arm)
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], size=(n, 6))
    T = arm.fk(q_true)
    home = np.zeros(6)
    c = sim.client
    t_ours = 0.0
    e_ours = []
    for Ti in T:
        t0 = time.perf_counter()
        q = arm.ik_closest(Ti, home)
        t_ours += time.perf_counter() - t0
        e_ours.append(np.linalg.norm(arm.fk(q)[:3, 3] - Ti[:3, 3]))
    e_ours = np.array(e_ours)
    rows = []
    for iters in (100, 1000):
        t_pb = 0.0
        e_pb = []
        for Ti in T:
            sim.reset(home)
            quat = _quat_from_matrix(Ti[:3, :3])
            t0 = time.perf_counter()
            sol = c.calculateInverseKinematics(sim.robot, sim.hand_link, Ti[:3, 3].tolist(), quat,
                                               maxNumIterations=iters, residualThreshold=1e-10)
            t_pb += time.perf_counter() - t0
            e_pb.append(np.linalg.norm(arm.fk(np.array(sol[:6]))[:3, 3] - Ti[:3, 3]))
        e_pb = np.array(e_pb)
        rows.append(Row(f"closed-form IK (all branches + selection), {n} poses: time per call",
                        1e6 * t_ours / n, "µs", f"PyBullet calculateInverseKinematics, {iters} iterations",
                        1e6 * t_pb / n, ""))
        rows.append(Row("closed-form IK: share of poses solved within 1 mm", float(np.mean(e_ours < 1e-3)),
                        "fraction", f"PyBullet IK ({iters} iterations), same poses", float(np.mean(e_pb < 1e-3)),
                        f"median error: closed form {np.median(e_ours):.1e} m, PyBullet {np.median(e_pb):.1e} m"))
    sim.close()
    return rows


def _quat_from_matrix(R: np.ndarray) -> list[float]:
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


# ----------------------------------------------------------------------------- accuracy

def accuracy_report(seed: int = 0) -> str:
    """The accuracy figures the README and notes quote, measured (the tests assert bounds on
    the same quantities): IK round trip, simulator frames against the DH model, tracking and
    the gravity sag the integral loop removes."""
    from arm6r_gym.apps.experiments import scenario_from_seed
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
        pos_err = rot_err = 0.0
        for qi in q[:1000]:
            sim.reset(qi)
            F = arm.link_frames(qi)
            for i in range(6):
                c, s = np.cos(qi[i]), np.sin(qi[i])
                Rz = np.eye(4)
                Rz[:2, :2] = [[c, -s], [s, c]]
                expected, got = F[i] @ Rz, sim.link_matrix(sim.link_ids[i])
                pos_err = max(pos_err, float(np.linalg.norm(got[:3, 3] - expected[:3, 3])))
                cos = (np.trace(got[:3, :3].T @ expected[:3, :3]) - 1) / 2
                rot_err = max(rot_err, float(np.arccos(np.clip(cos, -1, 1))))
        lines += [f"| PyBullet link frames vs `arm.link_frames`, 1,000 configurations: position | {pos_err:.1e} m |",
                  f"| same: rotation | {rot_err:.1e} rad |"]

        sc = scenario_from_seed(seed)
        for method in ("cubic", "quintic"):
            sim.reset(sc.q_via[0], ball_position=[2.0, 2.0, sim.ball_radius])
            sim.hold(0.3)
            stats = sim.execute(plan(sc.q_via, sc.times, method=method, dt=sim.control_period))
            lines.append(f"| RMS joint tracking error, ball-grasp path (seed {seed}), {method}, servo-rate setpoints "
                         f"| {stats.rms_tracking_error:.4f} rad |")
        # the gravity sag: after the path, hold 0.1 s without and with the integral loop
        target = arm.fk(sc.q_via[-1])[:3, 3]
        for gain, label in ((0.0, "without"), (None, "with")):
            sim.reset(sc.q_via[0], ball_position=[2.0, 2.0, sim.ball_radius])     # bias 0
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
            err = np.linalg.norm(sim.hand_pose()[:3, 3] - target)
            lines.append(f"| hand position error 0.1 s after the path, {label} the integral loop "
                         f"| {1e3 * err:.2f} mm |")
    return "\n".join(lines)


def soak(steps: dict[str, int] | None = None, seed: int = 0, progress: bool = True) -> str:
    """Run each action mode for a fixed number of random-action steps and report RSS at
    start and end (MB), steps per second and the number of non-finite observations.

    Goals: no non-finite observation; RSS growth under 5 MB over 100,000 EEDelta steps."""
    import gymnasium as gym
    import psutil

    import arm6r_gym  # noqa: F401

    steps = steps or {"EEDelta": 100_000, "JointDelta": 20_000, "ViaPoint": 2_000, "ViaSequence": 300}
    proc = psutil.Process()
    lines = [f"Soak: random actions, one env per mode ({machine_description()})", "",
             "| mode | steps | episodes | RSS start (MB) | RSS end (MB) | growth (MB) | steps/s | non-finite obs |",
             "|---|---|---|---|---|---|---|---|"]
    for mode, n in steps.items():
        env = gym.make(f"Arm6RBallGrasp{mode}-v0")
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        for _ in range(min(n, 200)):                      # warm-up: caches, lazy imports
            obs, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                obs, _ = env.reset()
        rss0 = proc.memory_info().rss / 2**20
        bad = episodes = 0
        t0 = time.perf_counter()
        for i in range(n):
            obs, reward, term, trunc, _ = env.step(env.action_space.sample())
            bad += int(not (np.isfinite(obs["observation"]).all() and np.isfinite(reward)))
            if term or trunc:
                episodes += 1
                obs, _ = env.reset()
            if progress and i % 10_000 == 0:
                print(f"soak {mode}: {i}/{n}", file=sys.stderr, flush=True)
        rate = n / (time.perf_counter() - t0)
        rss1 = proc.memory_info().rss / 2**20
        env.close()
        lines.append(f"| {mode} | {n:,} | {episodes:,} | {rss0:.1f} | {rss1:.1f} | {rss1 - rss0:+.1f} | "
                     f"{rate:,.0f} | {bad} |")
    return "\n".join(lines)


def bench_compare(others_python: str | None = None, steps: int = 2000) -> list[Row]:
    """EEDelta's real-time factor beside panda-gym's PandaPickAndPlace-v3 and
    Gymnasium-Robotics' FetchPickAndPlace-v4, all with random actions, measured in the same
    run. The others run in ``others_python`` (an interpreter with panda-gym,
    gymnasium-robotics and mujoco<3.4; default this one, with the ``compare`` extra)."""
    import json
    import subprocess
    from pathlib import Path

    m = measure_mode("EEDelta", steps, use_policy=False)
    ours = m["sim_time"] / m["wall"]
    script = Path(__file__).with_name("rtf_others.py")
    proc = subprocess.run([others_python or sys.executable, str(script), str(steps)], capture_output=True,
                          text=True, timeout=1800)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("[")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"the comparison script failed: {proc.stderr.strip().splitlines()[-1:]}")
    others = json.loads(lines[-1])
    best = max((o["real_time_factor"] for o in others if "error" not in o), default=None)
    rows = []
    for other in others:
        if "error" in other:
            rows.append(Row(f"{other['env_id']}: not measured ({other['error'][:60]})", float("nan"),
                            "sim s / wall s", "—", float("nan"), ""))
            continue
        rows.append(Row("EEDelta: real-time factor, random actions (50 ms steps)", ours, "sim s / wall s",
                        f"{other['env_id']} ({1000 * other['control_period_s']:.0f} ms steps)",
                        other["real_time_factor"], "≥ 4× the best" if other["real_time_factor"] == best else ""))
    return rows

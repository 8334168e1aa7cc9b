"""The environments' speed: real-time factor and overhead of every action mode against the
time inside the physics of the same run, what the torque meter, the setpoint rate, the
physics settings and image observations cost, and the floor of the low-level modes'
overhead."""

from __future__ import annotations

import time

import numpy as np

from arm6r_gym.apps.bench.report import Row, median_time
from arm6r_gym.robot import Arm6R

__all__ = ["bench_env", "bench_tasks", "measure_env", "measure_mode", "overhead_floor", "overhead_floor_parts",
           "raw_stepping", "run_policy"]


def run_policy(env, n_steps: int, seed: int = 0, policy=None) -> tuple[float, float, int]:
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


def raw_stepping(n_physics_steps: int) -> float:
    """Wall s of ``n_physics_steps`` bare physics steps (stepSimulation alone) of a fresh
    scene as the envs build it (floor, arm, ball), the arm at home under its motors and the
    ball resting on the floor."""
    from arm6r_gym.envs.robot import home_joints
    from arm6r_gym.envs.tasks.grasp import BALL
    from arm6r_gym.sim import Simulator

    arm = Arm6R.default()
    with Simulator(arm) as sim:
        ball = BALL.build(sim)
        sim.reset(home_joints(arm))
        sim.scene.place(ball, [0.5, 0.0, BALL.radius])
        return sim.time_primitives(physics_steps=n_physics_steps)["stepping"]


def measure_mode(mode: str, n: int, use_policy: bool, metering: bool = True, **env_kwargs) -> dict:
    """``n`` timed steps of ``Arm6RBallGrasp{mode}-v0`` (see :func:`measure_env`)."""
    return measure_env(f"Arm6RBallGrasp{mode}-v0", n, use_policy, metering, **env_kwargs)


def measure_env(env_id: str, n: int, use_policy: bool, metering: bool = True, **env_kwargs) -> dict:
    """``n`` timed steps of ``env_id`` (made with ``env_kwargs``), the reference policy's or
    random actions, after two warm-up steps: wall s, simulated s, steps, wall s inside
    stepSimulation (``physics``) and physics steps. ``metering`` False turns the torque meter
    off (to measure what it costs)."""
    import gymnasium as gym

    from arm6r_gym.agents import PlannerPolicy

    env = gym.make(env_id, **env_kwargs)
    sim = env.unwrapped.sim
    sim.metering = metering
    policy = PlannerPolicy(env) if use_policy else None
    run_policy(env, 2, policy=policy)                           # warm-up
    sim.physics_wall = 0.0
    wall, sim_time, steps = run_policy(env, n, policy=policy)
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
    pose = arm.fk(q)
    parts = sim.time_primitives(repeat=2000)                  # control, read
    parts["ik"] = median_time(lambda: arm.ik_closest(pose, q), repeat=500)
    # the readings are cached until the physics changes: forget them, so each call reads anew
    parts["obs"] = median_time(lambda: (sim.scene.changed(), base.observe()), repeat=500)
    env.close()
    return {key: parts[key] for key in ("control", "read", "ik", "obs")}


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
    via-points are often unreachable and move nothing); the low-level modes random actions.
    References, measured in the same run: the wall time spent inside ``stepSimulation``
    (same scene, same physics steps: the rest is env logic, so ``wall / physics − 1`` is the
    overhead), and raw stepping of a fresh, resting scene for the same number of steps.
    """
    import arm6r_gym  # noqa: F401  (registers the ids)
    from arm6r_gym.apps.bench.ik_vs_pybullet import bench_ik_vs_pybullet

    rows = []
    budget = {"ViaPoint": 60, "ViaSequence": 20, "EEDelta": 2000, "JointDelta": 2000}
    for mode, n in budget.items():
        n = max(5, n // 5) if quick else n
        via = mode.startswith("Via")
        m = measure_mode(mode, n, use_policy=via)
        raw = raw_stepping(m["physics_steps"])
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


def bench_tasks(quick: bool = False) -> list[Row]:
    """Every task's cost beside the ball grasp's in the same mode, the same run: env steps per
    second of each id under its reference policy, and the wall time per simulated second (the
    tasks' steps last different simulated times, so that is the fair per-step comparison), each
    the fastest of three runs. A reference policy's workload differs between tasks (the place
    task's carries the ball in the fingers, a contact the solver works on, for longer), so the
    low-level modes also run the same seeded random actions in both ids (1,000 steps): the
    task's own cost at an equal workload."""
    from arm6r_gym.envs.registry import MAX_EPISODE_STEPS, TASKS

    n = {"ViaPoint": 20, "ViaSequence": 8, "EEDelta": 300, "JointDelta": 300}

    def best(env_id: str, steps: int, use_policy: bool = True) -> dict:
        # the fastest of three runs: this machine's speed wanders, the fastest run is the env's
        runs = [measure_env(env_id, steps, use_policy=use_policy) for _ in range(1 if quick else 3)]
        return min(runs, key=lambda r: r["wall"] / r["sim_time"])

    rows = []
    for mode in MAX_EPISODE_STEPS:
        steps = max(2, n[mode] // (4 if quick else 1))
        grasp = best(f"Arm6RBallGrasp{mode}-v0", steps)
        grasp_ms = 1e3 * grasp["wall"] / grasp["sim_time"]
        for task in TASKS:
            if task == "Grasp":
                continue
            m = best(f"Arm6RBall{task}{mode}-v0", steps)
            rows.append(Row(f"Arm6RBall{task}{mode}-v0: env steps per second, reference policy ({steps} steps)",
                            m["steps"] / m["wall"], "steps/s", f"Arm6RBallGrasp{mode}-v0, same run",
                            grasp["steps"] / grasp["wall"]))
            rows.append(Row(f"Arm6RBall{task}{mode}-v0: wall time per simulated second",
                            1e3 * m["wall"] / m["sim_time"], "ms", f"Arm6RBallGrasp{mode}-v0, same run", grasp_ms,
                            "at most 15% more (ratio ≥ 0.87)"))
            for part, inside in (("inside", True), ("outside", False)):
                rows.append(Row(f"Arm6RBall{task}{mode}-v0: µs per physics step {part} stepSimulation",
                                _per_physics_step(m, inside), "µs", f"Arm6RBallGrasp{mode}-v0, same run",
                                _per_physics_step(grasp, inside)))
        if mode.startswith("Via"):
            continue                       # random via-points are mostly unreachable: nothing moves
        steps = 250 if quick else 1000
        grasp = best(f"Arm6RBallGrasp{mode}-v0", steps, use_policy=False)
        grasp_ms = 1e3 * grasp["wall"] / grasp["sim_time"]
        for task in TASKS:
            if task == "Grasp":
                continue
            m = best(f"Arm6RBall{task}{mode}-v0", steps, use_policy=False)
            rows.append(Row(f"Arm6RBall{task}{mode}-v0: wall time per simulated second, the same random actions "
                            f"({steps} steps)", 1e3 * m["wall"] / m["sim_time"], "ms",
                            f"Arm6RBallGrasp{mode}-v0, same run", grasp_ms, "at most 15% more (ratio ≥ 0.87)"))
    return rows


def _per_physics_step(m: dict, inside: bool) -> float:
    """µs per physics step of a :func:`measure_env` result, inside stepSimulation or outside it."""
    wall = m["physics"] if inside else m["wall"] - m["physics"]
    return 1e6 * wall / m["physics_steps"]

"""The source's results reproduced (docs/mathematics.md#joint-trajectories,
docs/mathematics.md#the-simulator): the joint-3 figure of cubic beside quintic, and the
cubic-versus-quintic comparison measured in the physics.

A *scenario* is the source's ball-grasp path: the start pose, via-point 1 at 1 s, via-point 2
at 2 s and the ball at 3 s, as chosen by the planner-only reference policy for a ball drawn
with a given seed (or read from a YAML file), solved into joints with the closed-form IK and
the least-joint-change rule, point by point.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from arm6r_gym.robot import Arm6R
from arm6r_gym.trajectory import plan
from arm6r_gym.yamlfile import load_yaml

__all__ = ["Scenario", "compare_planners", "format_comparison", "plot_trajectory", "scenario_from_seed",
           "scenario_from_yaml"]


@dataclass
class Scenario:
    """Joint via-points q_via (K, 6) rad at times (K,) s, and where the ball is (m)."""

    q_via: np.ndarray
    times: np.ndarray
    ball: np.ndarray
    label: str = ""


def scenario_from_seed(seed: int, arm: Arm6R | None = None) -> Scenario:
    """The reference ViaSequence path for the ball that ``env.reset(seed=seed)`` places:
    start → via-point 1 → via-point 2 → ball at 1 s intervals (``reference_via_points``),
    solved into joints with the closed-form IK point by point. Pure: no simulator."""
    from gymnasium.utils import seeding

    from arm6r_gym.agents.planner import reference_via_points
    from arm6r_gym.envs.robot import chain_ik, home_joints, top_down_pose
    from arm6r_gym.envs.tasks.grasp import BALL, SpawnRegion

    arm = arm or Arm6R.default()
    rng, _ = seeding.np_random(seed)              # as Env.reset(seed=seed) seeds its np_random
    ball = SpawnRegion().sample(rng, BALL.radius)
    q0 = home_joints(arm)
    positions, yaws, durations = reference_via_points(arm.fk(q0)[:3, 3], ball)
    Q, _ = chain_ik(arm, [top_down_pose(p, y) for p, y in zip(positions, yaws)], q0)
    times = np.concatenate([[0.0], np.cumsum(durations)])
    return Scenario(np.vstack([q0, Q]), times, ball, f"seed {seed}")


_YAML_KEYS = {"times", "poses", "joints_deg"}


def scenario_from_yaml(path: str | Path, arm: Arm6R | None = None) -> Scenario:
    """Via-points from YAML: ``times: [...]`` and either ``joints_deg: [[6 angles], ...]`` or
    ``poses: [[x, y, z, roll_deg, pitch_deg, yaw_deg], ...]`` (the first pose is the start;
    poses are solved with the closed-form IK, point by point)."""
    path = Path(path)
    data = load_yaml(path, "via-points file")
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping with 'times' and 'joints_deg' or 'poses'")
    unknown = set(data) - _YAML_KEYS
    if unknown:
        raise ValueError(f"{path}: key '{sorted(unknown)[0]}': unknown key (known: {', '.join(sorted(_YAML_KEYS))})")
    if ("poses" in data) == ("joints_deg" in data):
        raise ValueError(f"{path}: give exactly one of 'poses' and 'joints_deg'")
    times = np.asarray(data.get("times", []), dtype=float)
    arm = arm or Arm6R.default()
    if "joints_deg" in data:
        q_via = np.radians(np.asarray(data["joints_deg"], dtype=float))
        if q_via.ndim != 2 or q_via.shape[1] != 6:
            raise ValueError(f"{path}: key 'joints_deg': expected a list of 6-angle lists")
    else:
        P = np.asarray(data["poses"], dtype=float)
        if P.ndim != 2 or P.shape[1] != 6:
            raise ValueError(f"{path}: key 'poses': expected a list of [x, y, z, roll, pitch, yaw]")
        T = arm.pose(P[:, 0], P[:, 1], P[:, 2], *np.radians(P[:, 3:]).T)
        q = [arm.ik_closest(T[0], np.zeros(6))]
        for Ti in T[1:]:
            q.append(arm.ik_closest(Ti, q[-1]))
        q_via = np.array(q)
    if times.shape != (len(q_via),):
        raise ValueError(f"{path}: key 'times': expected {len(q_via)} times, got {times.tolist()}")
    return Scenario(q_via, times, arm.fk(q_via[-1])[:3, 3], path.name)


# ------------------------------------------------------------------------------ figure

def plot_trajectory(scenario: Scenario, out: str | Path, joint: int = 3, dt: float = 0.05,
                    methods=("cubic", "quintic")) -> Path:
    """The source's figure: joint ``joint`` (1-based) angle, velocity and acceleration against
    time, one column per method (cubic beside quintic; ``"spline"`` may be added), through the
    same via-points; via-point times marked."""
    from arm6r_gym.plotting import pyplot, save_figure

    plt = pyplot()

    if not 1 <= joint <= 6:
        raise ValueError(f"joint must be 1..6, got {joint}")
    j = joint - 1
    fig, axes = plt.subplots(3, len(methods), figsize=(5 * len(methods), 7.5), sharex=True, sharey="row",
                             squeeze=False)
    names = [("angle", "deg"), ("velocity", "deg/s"), ("acceleration", "deg/s²")]
    for col, method in enumerate(methods):
        traj = plan(scenario.q_via, scenario.times, method=method, dt=dt)
        t_fine = np.linspace(scenario.times[0], scenario.times[-1], 1201)
        fine = traj.at(t_fine)
        samples = (traj.q, traj.qd, traj.qdd)
        for row, (name, unit) in enumerate(names):
            ax = axes[row, col]
            ax.plot(t_fine, np.degrees(fine[row][:, j]), color=f"C{col}", lw=1.6)
            ax.plot(traj.t, np.degrees(samples[row][:, j]), ".", color="k", ms=3,
                    label=f"samples every {int(round(dt * 1000))} ms")
            for t_i in scenario.times:
                ax.axvline(t_i, color="0.6", ls="--", lw=0.8)
            if row == 0:
                ax.plot(scenario.times, np.degrees(scenario.q_via[:, j]), "o", color="C3", label="via-points")
                ax.set_title(f"{method}: joint {joint}")
                ax.legend(loc="best", fontsize=8)
            if col == 0:
                ax.set_ylabel(f"{name} ({unit})")
            if row == 2:
                ax.set_xlabel("time (s)")
            ax.grid(alpha=0.3)
    fig.suptitle(f"Joint {joint} through start, via-point 1, via-point 2 and the ball "
                 f"({scenario.label}); dashed: via-point times", fontsize=10)
    return save_figure(fig, out)


# ------------------------------------------------------------------------ comparison

def planned_metrics(traj, times) -> dict:
    """Largest acceleration jump at the interior via-points (rad/s²) and peak sampled jerk."""
    jumps = [np.abs(traj.evaluate(t, "right")[2] - traj.evaluate(t, "left")[2]).max() for t in times[1:-1]]
    t_fine = np.linspace(times[0], times[-1], 3001)
    jerk = np.abs(traj.evaluate(t_fine)[3]).max()
    return {"accel_jump": float(max(jumps, default=0.0)), "peak_jerk": float(jerk)}


#: Window (s) around each interior via-point in which torque steps count as its "shock",
#: and the start-up transient (s) left out of the whole-motion torque step.
VIA_WINDOW, STARTUP = 0.03, 0.02
#: The physics agrees with the source when the cubic's torque step at the via-points is at
#: least this many times the quintic's (1.2: a 20% larger shock; below it the two are not
#: told apart against the controller's own step-to-step torque noise).
SHOCK_RATIO = 1.2


def torque_metrics(tau: np.ndarray, qd: np.ndarray, t: np.ndarray, via_times, dt: float) -> dict:
    """Peak torque, largest torque step near the interior via-points and over the whole motion
    (after STARTUP), and work, from per-physics-step torques (S, 6) at times t (S,)."""
    steps = np.abs(np.diff(tau, axis=0)).max(axis=1)              # (S-1,) largest over joints
    ts = t[1:]
    near_via = np.zeros(len(ts), dtype=bool)
    for t_i in via_times:
        near_via |= np.abs(ts - t_i) <= VIA_WINDOW
    return {
        "peak_torque": float(np.abs(tau).max()),
        "torque_step_at_vias": float(steps[near_via].max()) if near_via.any() else 0.0,
        "max_torque_step": float(steps[ts > t[0] + STARTUP].max()),
        "work": float(np.sum(np.abs(tau * qd)) * dt),
    }


def execute_metrics(sim, traj, q0, ball: int) -> dict:
    """Run ``traj`` in the physics from joints ``q0``, recording the motors every physics step;
    ``ball``: the ball's body in ``sim``'s world, put out of the way first."""
    from arm6r_gym.envs.robot import SETTLE_TIME
    from arm6r_gym.envs.tasks.grasp import BALL

    sim.reset(q0)
    sim.scene.place(ball, [2.0, 2.0, BALL.radius])                 # the ball out of the way
    sim.hold(SETTLE_TIME)                                          # as the envs start
    stats = sim.execute(traj, record_torques=True)
    t = traj.times[0] + sim.physics_dt * np.arange(1, len(stats.torques) + 1)
    return {**torque_metrics(stats.torques, stats.qd, t, traj.times[1:-1], sim.physics_dt),
            "rms_tracking_error": stats.rms_tracking_error}


def env_metrics(env, seed: int) -> dict:
    """One ViaSequence episode of the reference policy in ``env`` (as made, its defaults), the
    motors recorded every physics step: torque metrics over the path to the ball (the
    via-points at 1 s and 2 s, the ball at 3 s), and the episode's success."""
    from arm6r_gym.agents import PlannerPolicy

    base = env.unwrapped
    obs, _ = env.reset(seed=seed)
    action, _ = PlannerPolicy(env).predict(obs)
    poses, durations = base.action_mode.decode(action)
    via_times = np.cumsum(durations)[:-1]
    with base.sim.recording() as rec:
        _, _, _, _, info = env.step(action)
    dt = base.sim.physics_dt
    n_path = int(round(float(np.sum(durations)) / dt))
    t = dt * np.arange(1, n_path + 1)
    row = torque_metrics(rec["torques"][:n_path], rec["qd"][:n_path], t, via_times, dt)
    row.update(rms_tracking_error=info["tracking_error"], success=float(info["is_success"]))
    return row


METHODS = ("cubic", "quintic", "spline")
METRICS = (("accel_jump", "largest planned acceleration jump at via-points", "rad/s²"),
           ("peak_jerk", "peak planned jerk between via-points (the cubic's is a Dirac at them)", "rad/s³"),
           ("peak_torque", "peak joint torque", "N·m"),
           ("torque_step_at_vias", "largest torque change between physics steps, ±30 ms of via-points", "N·m"),
           ("max_torque_step", "largest torque change between physics steps, whole motion after 20 ms", "N·m"),
           ("rms_tracking_error", "RMS tracking error", "rad"),
           ("work", "mechanical work Σ|τ·q̇|Δt", "J"))
ENV_METRICS = METRICS[2:] + (("success", "grasp success", ""),)


def compare_planners(n: int = 100, seed: int = 0, setpoint_periods=(None, 0.05), progress: bool = True) -> dict:
    """Cubic vs quintic vs spline over ``n`` ball-grasp scenarios (seeds seed..seed+n-1).

    Each path is executed in PyBullet twice: with a setpoint every physics step (the servo
    rate, what the environments do) and with one every 50 ms (a staircase of setpoints, for
    comparison), in a world of the arm and the ball (put out of the way). Then, inside
    ``Arm6RBallGraspViaSequence-v0`` with its defaults, the reference policy's episode for
    each seed, the motors recorded. Returns per setting and method the mean and sd of the
    metrics, and cubic / quintic ratios."""
    from tqdm.auto import tqdm

    from arm6r_gym.envs.make import make_env
    from arm6r_gym.envs.tasks.grasp import BALL
    from arm6r_gym.sim import Simulator

    arm = Arm6R.default()
    scenarios = [scenario_from_seed(seed + i, arm) for i in range(n)]
    results: dict = {"n_scenarios": n, "seed": seed, "settings": {}}
    for period in setpoint_periods:
        key = "servo rate (a setpoint every physics step)" if period is None else \
            f"{1000 * period:.0f} ms setpoints"
        with Simulator(arm, setpoint_period=period) as sim:
            ball = BALL.build(sim)                    # the envs' world: floor, arm, ball
            per = {m: {k: [] for k, _, _ in METRICS} for m in METHODS}
            for sc in tqdm(scenarios, desc=key, disable=not progress):
                for method in METHODS:
                    traj = plan(sc.q_via, sc.times, method=method, dt=0.05)
                    row = {**planned_metrics(traj, sc.times), **execute_metrics(sim, traj, sc.q_via[0], ball)}
                    for k in per[method]:
                        per[method][k].append(row[k])
        results["settings"][key] = _summary(per, METRICS)
    key = "inside Arm6RBallGraspViaSequence-v0 (its defaults)"
    per = {m: {k: [] for k, _, _ in ENV_METRICS} for m in METHODS}
    for method in METHODS:
        env = make_env("Arm6RBallGraspViaSequence-v0", interpolation=method)
        for i in tqdm(range(n), desc=f"{key}, {method}", disable=not progress):
            for k, v in env_metrics(env, seed + i).items():
                per[method][k].append(v)
        env.close()
    results["settings"][key] = _summary(per, ENV_METRICS)
    results["verdict"] = _verdict(results)
    return results


def _summary(per: dict, metrics) -> dict:
    out = {m: {k: {"mean": float(np.mean(v)), "sd": float(np.std(v))} for k, v in per[m].items()} for m in per}
    out["ratios_cubic_over_quintic"] = {
        k: float(np.mean(per["cubic"][k]) / max(np.mean(per["quintic"][k]), 1e-12)) for k, _, _ in metrics}
    return out


def _verdict(results: dict) -> str:
    lines = []
    for key, s in results["settings"].items():
        r = s["ratios_cubic_over_quintic"]
        shock = r["torque_step_at_vias"]
        planned = "accel_jump" in s["cubic"]
        smoother = (not planned) or s["quintic"]["accel_jump"]["mean"] < 1e-6 < s["cubic"]["accel_jump"]["mean"]
        holds = smoother and shock > SHOCK_RATIO
        lines.append(
            f"{key}: the source's conclusion (quintic runs smoother) "
            f"{'holds' if holds else 'does not hold' if not smoother else 'holds for the plan only'}: "
            f"torque step at via-points cubic/quintic = {shock:.2f}× (spline "
            f"{s['spline']['torque_step_at_vias']['mean']:.3g} N·m vs quintic "
            f"{s['quintic']['torque_step_at_vias']['mean']:.3g}); peak torque cubic "
            f"{s['cubic']['peak_torque']['mean']:.2f}, quintic {s['quintic']['peak_torque']['mean']:.2f}, "
            f"spline {s['spline']['peak_torque']['mean']:.2f} N·m; work cubic/quintic {r['work']:.2f}×")
    return "\n".join(lines)


def format_comparison(results: dict) -> str:
    """Markdown table: per setting, metric rows, cubic and quintic mean ± sd, ratio."""
    out = [f"Cubic vs quintic over {results['n_scenarios']} ball-grasp scenarios "
           f"(seeds {results['seed']}..{results['seed'] + results['n_scenarios'] - 1})", ""]
    for key, s in results["settings"].items():
        out += [f"### {key}", "", "| metric | unit | cubic (mean ± sd) | quintic (mean ± sd) | spline (mean ± sd) "
                "| cubic / quintic |", "|---|---|---:|---:|---:|---:|"]
        for k, name, unit in (m for m in METRICS + ENV_METRICS[-1:] if m[0] in s["cubic"]):
            c, q, sp = s["cubic"][k], s["quintic"][k], s["spline"][k]
            ratio = ("∞ (quintic ≈ 0)" if q["mean"] < 1e-9 else f"{s['ratios_cubic_over_quintic'][k]:.3g}")
            out.append(f"| {name} | {unit} | {c['mean']:.4g} ± {c['sd']:.2g} | {q['mean']:.4g} ± {q['sd']:.2g} | "
                       f"{sp['mean']:.4g} ± {sp['sd']:.2g} | {ratio} |")
        out.append("")
    out.append(results["verdict"])
    return "\n".join(out)

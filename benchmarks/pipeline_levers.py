"""The measurements behind the pipeline's design choices
(docs/environments/ball-grasp.md#how-an-action-travels, docs/results.md#the-pipelines-levers).
Not a test; prints Markdown (results/pipeline_levers.md):

1. the low-level ramp (10 planner episodes per row, seeds 0-9);
2. what cheaper physics buys and costs: solver iterations and physics rate against speed,
   torque accuracy in free motion (against 960 Hz / 300 iterations, the same controller),
   the cubic/quintic torque-step ratio inside the env, the grasp (how far the fingers sink
   into the ball, how far it slips in the hand over a 0.10 m lift) and the planner's grasps;
3. setpoints every second physics step instead of every one;
4. the floor of the low-level modes' env overhead: the PyBullet calls and the IK that a
   servo-rate ramp with a torque meter cannot skip, against the time inside stepSimulation.

    python benchmarks/pipeline_levers.py [--quick]
"""

import sys
import time

import gymnasium as gym
import numpy as np

import arm6r_gym  # noqa: F401
from arm6r_gym.agents import PlannerPolicy
from arm6r_gym.apps.bench import measure_mode, overhead_floor, overhead_floor_parts
from arm6r_gym.apps.experiments import env_metrics

QUICK = "--quick" in sys.argv
#: (physics_hz, solver_iterations); the first is the envs' default, the last the accuracy reference
SETTINGS = [(240, 50), (240, 40), (240, 30), (240, 20), (240, 10), (120, 100), (120, 80), (120, 50)]
REFERENCE = (960, 300)


def planner_episodes(env_id, episodes=10, **kwargs):
    env = gym.make(env_id, **kwargs)
    policy = PlannerPolicy(env)
    steps, wins, t0, peaks = 0, 0, time.perf_counter(), []
    for ep in range(episodes):
        obs, _ = env.reset(seed=ep)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            peaks.append(info["peak_torque_step"])
            steps += 1
            done = term or trunc
        wins += info["is_success"]
    wall = time.perf_counter() - t0
    env.close()
    return {"wins": wins, "episodes": episodes, "steps_per_s": steps / wall, "mean_peak_step": float(np.mean(peaks))}


def ramp():
    planner_episodes("Arm6RBallGraspEEDelta-v0", episodes=1)             # warm-up: imports, caches
    print("| mode | setpoints within a control period | mean peak torque step (N·m) | planner grasps | steps/s |")
    print("|---|---|---:|---:|---:|")
    for mode in ("EEDelta", "JointDelta"):
        for on in (True, False):
            r = planner_episodes(f"Arm6RBallGrasp{mode}-v0", episodes=3 if QUICK else 10, servo_ramp=on)
            print(f"| {mode} | {'ramp' if on else 'jump'} | {r['mean_peak_step']:.1f} | {r['wins']}/{r['episodes']} | "
                  f"{r['steps_per_s']:.0f} |")


def torque_trace(hz, iters, seed):
    """Applied torques (S, 6) after every physics step of one ViaSequence reference path (cubic)."""
    env = gym.make("Arm6RBallGraspViaSequence-v0", interpolation="cubic", physics_hz=hz, solver_iterations=iters)
    base = env.unwrapped
    obs, _ = env.reset(seed=seed)
    action, _ = PlannerPolicy(env).predict(obs)
    with base.sim.recording() as rec:
        env.step(action)
    env.close()
    return rec["torques"]


def grasp_fidelity(hz, iters):
    """(mean mm the fingers' gap falls short of the ball's diameter once closed on it, largest
    mm the ball moves in the hand over a 1 s, 0.10 m lift) over three top-down grasps."""
    from arm6r_gym.envs.tasks.grasp import BALL
    from arm6r_gym.robot import Arm6R
    from arm6r_gym.sim import Simulator
    from arm6r_gym.trajectory import plan

    arm = Arm6R.default()
    sim = Simulator(arm, physics_hz=hz, solver_iterations=iters)
    ball = BALL.build(sim)                            # the envs' world: floor, arm, ball
    scene = sim.scene
    r = BALL.radius
    sink, slip = [], []
    for x, y, yaw in ((0.5, 0.05, 0.3), (0.48, -0.1, 0.0), (0.52, 0.12, -0.5)):
        T = arm.pose(x, y, r, np.pi, 0, yaw)
        q = arm.ik_closest(T, np.zeros(6))
        sim.reset(q)
        scene.place(ball, T[:3, 3])                   # the ball between the open fingers
        sim.hold(0.2)
        sim.set_gripper_opening(0.0)                  # close on it
        sim.hold(0.5)
        sink.append(2 * r - scene.gripper_opening())
        T_up = T.copy()
        T_up[2, 3] += 0.10
        before = scene.body_state(ball)[0] - scene.hand_pose()[:3, 3]
        sim.execute(plan(np.stack([q, arm.ik_closest(T_up, q)]), [0, 1.0], via_rule="rest"), settle=1.0)
        slip.append(np.linalg.norm(scene.body_state(ball)[0] - scene.hand_pose()[:3, 3] - before))
    sim.close()
    return 1e3 * float(np.mean(sink)), 1e3 * float(np.max(slip))


def speed(mode, n, use_policy, **kwargs):
    """(µs inside stepSimulation per physics step, real-time factor, env steps/s)."""
    m = measure_mode(mode, n, use_policy, **kwargs)
    return 1e6 * m["physics"] / m["physics_steps"], m["sim_time"] / m["wall"], m["steps"] / m["wall"]


def physics_settings():
    seeds = range(2 if QUICK else 3)
    reference = {s: torque_trace(*REFERENCE, s) for s in seeds}
    print("\n| physics Hz | solver iterations | µs per physics step | ViaPoint real-time factor | "
          "EEDelta steps/s | torque error at the path's start (first 50 ms), N·m | "
          "torque error in free motion (0.1-2.5 s), N·m | cubic / quintic torque step at via-points | "
          "fingers sunk into the ball, mm | ball slip in the hand over the lift, mm | "
          "planner grasps (ViaPoint, EEDelta, JointDelta) |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for hz, iters in SETTINGS:
        kw = {"physics_hz": hz, "solver_iterations": iters}
        # speed: the best of two runs (a machine's speed wanders from run to run)
        runs = [speed("ViaPoint", 15 if QUICK else 45, True, **kw) for _ in range(2)]
        us, rtf = min(r[0] for r in runs), max(r[1] for r in runs)
        eed = max(speed("EEDelta", 300 if QUICK else 1000, False, **kw)[2] for _ in range(2))
        onset, steady = [], []
        k = REFERENCE[0] // hz                        # reference steps per physics step of this row
        for s in seeds:
            tau = torque_trace(hz, iters, s)
            ref = reference[s][k - 1::k][:len(tau)]    # the reference at the same instants
            err = np.abs(tau[:len(ref)] - ref).max(axis=1)
            onset.append(err[:hz // 20].max())
            steady.append(err[hz // 10:int(2.5 * hz)].max())
        steps = {m: [] for m in ("cubic", "quintic")}
        for m in steps:
            env = gym.make("Arm6RBallGraspViaSequence-v0", interpolation=m, **kw)
            steps[m] = [env_metrics(env, s)["torque_step_at_vias"] for s in range(3 if QUICK else 5)]
            env.close()
        wins = [planner_episodes(f"Arm6RBallGrasp{mode}-v0", episodes=3 if QUICK else 10, **kw)["wins"]
                for mode in ("ViaPoint", "EEDelta", "JointDelta")]
        n_ep = 3 if QUICK else 10
        sink, slip = grasp_fidelity(hz, iters)
        print(f"| {hz} | {iters} | {us:.1f} | {rtf:.1f} | {eed:.0f} | {max(onset):.4f} | {max(steady):.4f} | "
              f"{np.mean(steps['cubic']) / np.mean(steps['quintic']):.1f}× | {sink:.2f} | {slip:.1f} | "
              f"{', '.join(f'{w}/{n_ep}' for w in wins)} |", flush=True)


def coarser_setpoints():
    """Setpoints every second physics step instead of every one: torque steps at the via-points
    of ViaSequence paths and the planner's grasps (the lever is open only if the in-env
    cubic/quintic result holds)."""
    print("\n| setpoints | cubic: torque step at via-points, N·m | quintic | spline | cubic / quintic | "
          "planner grasps |")
    print("|---|---:|---:|---:|---:|---:|")
    seeds = range(3 if QUICK else 6)
    for label, period in (("every physics step (240 Hz)", None), ("every second physics step (120 Hz)", 1 / 120)):
        steps, wins = {}, 0
        for m in ("cubic", "quintic", "spline"):
            env = gym.make("Arm6RBallGraspViaSequence-v0", interpolation=m, setpoint_period=period)
            rows = [env_metrics(env, s) for s in seeds]
            env.close()
            steps[m] = np.mean([r["torque_step_at_vias"] for r in rows])
            wins += sum(r["success"] for r in rows)
        print(f"| {label} | {steps['cubic']:.4f} | {steps['quintic']:.4f} | {steps['spline']:.4f} | "
              f"{steps['cubic'] / steps['quintic']:.1f}× | {wins:.0f}/{3 * len(seeds)} |")


def overhead_floor_table():
    """What one EEDelta step must spend outside stepSimulation with a servo-rate ramp and the
    torque meter (arm6r_gym.apps.bench.overhead_floor_parts), against the time inside it."""
    parts = overhead_floor_parts()
    print("\n| per EEDelta step | µs |")
    print("|---|---:|")
    for key, name in (("control", "setJointMotorControlArray, one call (a ramp setpoint: one per physics step)"),
                      ("read", "getJointStates, one call (the torque meter: one per physics step)"),
                      ("ik", "closed-form IK + least-joint-change selection, one pose (one per step)"),
                      ("obs", "observation, 31 floats from PyBullet's readings (one per step)")):
        print(f"| {name} | {1e6 * parts[key]:.1f} |")
    for hz, iters in ((240, 50), (120, 100)):
        n = round(0.05 * hz)
        floor = overhead_floor(parts, n)
        us = min(speed("EEDelta", 300 if QUICK else 1000, False, physics_hz=hz, solver_iterations=iters)[0]
                 for _ in range(2))
        print(f"| {hz} Hz / {iters} iterations: the floor ({n} setpoints and reads, IK, observation) "
              f"{1e6 * floor:.0f} µs against {n * us:.0f} µs inside stepSimulation = "
              f"{100 * floor / (n * us * 1e-6):.0f}% (goal ≤ 20%) | {1e6 * floor:.0f} |")


if __name__ == "__main__":
    ramp()
    physics_settings()
    coarser_setpoints()
    overhead_floor_table()

"""The measurements behind the pipeline's design choices (README "How an action travels" and
"Speed and accuracy"): the low-level ramp (10 planner episodes per row, seeds 0-9), and
what fewer solver iterations would buy (45 ViaPoint decisions). Not a test; prints Markdown.

    python benchmarks/pipeline_levers.py
"""

import time

import gymnasium as gym
import numpy as np

import arm6r_gym  # noqa: F401
from arm6r_gym.agents import PlannerPolicy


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
            r = planner_episodes(f"Arm6RBallGrasp{mode}-v0", servo_ramp=on)
            print(f"| {mode} | {'ramp' if on else 'jump'} | {r['mean_peak_step']:.1f} | {r['wins']}/{r['episodes']} | "
                  f"{r['steps_per_s']:.0f} |")


def solver_iterations(n_steps=45):
    print("\n| numSolverIterations | µs per physics step (ViaPoint reference policy) | real-time factor | grasps |")
    print("|---:|---:|---:|---:|")
    for iters in (50, 30, 20):
        env = gym.make("Arm6RBallGraspViaPoint-v0")
        sim = env.unwrapped.sim
        sim.client.setPhysicsEngineParameter(numSolverIterations=iters)
        policy = PlannerPolicy(env)
        obs, _ = env.reset(seed=0)
        sim.physics_wall, sim_time, wall, wins, episodes = 0.0, 0.0, 0.0, 0, 0
        for i in range(n_steps):
            t0 = time.perf_counter()
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            wall += time.perf_counter() - t0
            sim_time += info["sim_time"]
            if term or trunc:
                wins += info["is_success"]
                episodes += 1
                obs, _ = env.reset(seed=i)
        print(f"| {iters} | {1e6 * sim.physics_wall / (sim_time / sim.physics_dt):.1f} | {sim_time / wall:.1f} | "
              f"{wins}/{episodes} |")
        env.close()


if __name__ == "__main__":
    ramp()
    solver_iterations()

"""Where the intercept's episodes fail (issue 37): a policy on unseen episodes of an intercept
id, the hand and the rolling ball followed at every control period, each episode put in one
class, the classes counted (JSON to ``--json``, a table to stdout).

    python scripts/intercept_failures.py runs/levers/InterceptViaPointDense/today_s4/model.zip \
        --episodes 100 --seed 100000 --json results/levers/InterceptViaPointDense/today_s4/failures.json

The classes, in this order (the first that holds):

* ``success``: the task's own rule;
* ``missed, hand late``: the hand never came within 2 cm of the ball (the eval's "reached"), and
  where it came closest the ball had already passed it: along the ball's heading the hand was
  more than 1 cm behind the ball;
* ``missed, hand early``: as above, the hand more than 1 cm ahead of the ball along its heading
  (it was on the path before the ball and left, or closed, before it came);
* ``missed, off the path``: within 1 cm along the heading, but to the side or above by more than
  the 2 cm;
* ``reached, not held``: within 2 cm, the fingers never held it (closed too early or too late,
  or pushed it away);
* ``held, not lifted``: held, but the ball never rose 5 cm;
* ``lifted, off the goal``: lifted, not within the distance threshold of the goal at the end.

Beside the class, each episode records the hand's closest approach (m, s after reset), the
catch time the path was built for, when the fingers first closed, the decisions taken, and
(for ViaPoint with ``variable_duration``) the durations chosen. The hand position is the
simulated hand frame's origin; the ball's heading is its velocity's horizontal direction at the
moment of closest approach (its start heading while it is still).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter

import numpy as np

from arm6r_gym.envs.make import make_env
from arm6r_gym.provenance import provenance

#: the eval's "reached" (agents/evaluate.py STAGES) and the along-the-path tolerance, m
REACH_M = 0.02
ALONG_M = 0.01
CLASSES = ("success", "missed, hand late", "missed, hand early", "missed, off the path", "reached, not held",
           "held, not lifted", "lifted, off the goal")


def classify(e: dict) -> str:
    """The class of one episode's record (the module docstring's order)."""
    if e["success"]:
        return "success"
    if e["closest_m"] > REACH_M:
        if e["along_m"] < -ALONG_M:
            return "missed, hand late"
        if e["along_m"] > ALONG_M:
            return "missed, hand early"
        return "missed, off the path"
    if not e["held"]:
        return "reached, not held"
    if e["lift_max_m"] < 0.05:
        return "held, not lifted"
    return "lifted, off the goal"


def episode(env, policy, seed: int) -> dict:
    """Run one episode of ``policy`` on ``env`` (seeded ``seed``) and record it."""
    base = env.unwrapped
    obs, _ = env.reset(seed=seed)
    task, robot = base.task, base.robot
    period = float(base.sim.control_period)
    start_z = float(task.ball_start[2])
    track = {"t": [], "hand": [], "ball": [], "vel": [], "closed": [], "held": []}

    def sample() -> None:
        ball, vel = task.ball_state()
        track["t"].append(len(track["t"]) * period + period)
        track["hand"].append(np.asarray(robot.hand_pose())[:3, 3].copy())
        track["ball"].append(np.asarray(ball, dtype=float).copy())
        track["vel"].append(np.asarray(vel, dtype=float).copy())
        track["closed"].append(bool(robot.gripper_closed))
        track["held"].append(bool(task.ball_held()))

    decisions, durations, info, done = 0, [], {}, False
    with base.every_control_period(sample):
        while not done:
            action, _ = policy.predict(obs, deterministic=True)
            if getattr(base.action_mode, "variable_duration", False):
                durations.append(float(np.asarray(action).reshape(-1)[-1]))
            obs, _, terminated, truncated, info = env.step(action)
            decisions += 1
            done = terminated or truncated
    hand, ball, vel = (np.array(track[k]) for k in ("hand", "ball", "vel"))
    gap = np.linalg.norm(hand - ball, axis=1)
    i = int(np.argmin(gap))
    heading = vel[i, :2]
    if np.linalg.norm(heading) < 1e-6:
        heading = np.asarray(task.ball_velocity_start, dtype=float)[:2]
    heading = heading / max(np.linalg.norm(heading), 1e-12)
    rel = hand[i] - ball[i]
    along = float(rel[:2] @ heading)
    closed = [t for t, c in zip(track["t"], track["closed"], strict=True) if c]
    record = {
        "seed": seed, "success": bool(info.get("is_success", False)), "decisions": decisions,
        "closest_m": float(gap[i]), "t_closest_s": float(track["t"][i]),
        "catch_time_s": float(task.catch_time_drawn), "along_m": along,
        "side_m": float(np.linalg.norm(rel[:2] - along * heading)), "above_m": float(rel[2]),
        "t_first_close_s": float(closed[0]) if closed else None,
        "held": bool(any(track["held"])), "lift_max_m": float(ball[:, 2].max() - start_z),
        "durations_s": durations,
    }
    record["class"] = classify(record)
    return record


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("policy", help="planner, or a model zip")
    p.add_argument("--env", default="Arm6RBallInterceptViaPointDense-v0", help="an intercept id")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=100000, help="first seed (default 100000: the unseen episodes)")
    p.add_argument("--json", default=None, help="write the records and the counts here")
    a = p.parse_args()
    if "Intercept" not in a.env:
        p.error(f"--env must be an intercept id, got {a.env}")
    if a.episodes < 1:
        p.error("--episodes must be at least 1")
    from arm6r_gym.agents.evaluate import load_policy

    env = make_env(a.env)
    policy = load_policy(a.policy, env, seed=a.seed, env_id=a.env)
    rows = []
    for k in range(a.episodes):
        rows.append(episode(env, policy, a.seed + k))
        print(f"intercept_failures: {k + 1}/{a.episodes} {rows[-1]['class']}", file=sys.stderr, flush=True)
    env.close()
    counts = Counter(r["class"] for r in rows)
    result = {"policy": a.policy, "env_id": a.env, "episodes": a.episodes, "seed": a.seed,
              "counts": {c: counts.get(c, 0) for c in CLASSES}, "episodes_detail": rows,
              "provenance": provenance()}
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
    print(f"{a.policy}: " + ", ".join(f"{c} {counts.get(c, 0)}" for c in CLASSES if counts.get(c, 0)))
    failed = [r for r in rows if not r["success"]]
    late = [r["t_first_close_s"] - r["t_closest_s"] for r in failed if r["t_first_close_s"] is not None]
    if late:
        print(f"  failed episodes: fingers first closed {np.median(late):+.2f} s after the closest approach "
              f"(median); closest approach {np.median([r['t_closest_s'] - r['catch_time_s'] for r in failed]):+.2f} s "
              f"from the catch time (median)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""What a hidden rolling friction does to the ball intercept's one-shot ViaSequence reference
(docs/results.md, the planner under ``mild``): the roll model's arrival shift at the catch
point when the ball's rolling friction is a multiple of the model's, and the reference
planner's misses with the mild preset's rolling friction alone (x0.5..x1.5), split by whether
the episode's ball had less or more rolling friction than the model's, and its success at fixed
multiples (how wide a friction it tolerates). The table goes to results/intercept/friction.md
(and stdout).

    python scripts/intercept_friction.py [--episodes 200] [--fixed-episodes 60] [--seed 100000]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import arm6r_gym  # noqa: F401  (registers the ids)
from arm6r_gym.agents.evaluate import wilson_interval
from arm6r_gym.agents.intercept_planner import InterceptPlanner
from arm6r_gym.envs.tasks.intercept import ROLL

ROOT = Path(__file__).resolve().parents[1]
SCALES = (0.5, 1.5)
#: (catch speed m/s, catch time s) of the shifts shown: the middle of the task's default ranges
MIDDLE = (0.23, 2.1)
#: the fixed multiples of the model's rolling friction the reference is run at
FIXED = (0.5, 0.6, 0.7, 1.0, 1.3, 1.5, 1.7, 2.0)


def arrival_shift(scale: float, catch_speed: float, catch_time: float) -> float:
    """How much later (s; negative: earlier) a ball placed for the model to pass a point
    ``catch_time`` s later at ``catch_speed`` gets there when its rolling friction, the roll
    model's constant deceleration ``c0``, is ``scale`` times the model's."""
    placed, distance = ROLL.placement_for(catch_speed, catch_time)
    other = dataclasses.replace(ROLL, c0=scale * ROLL.c0)
    t_slide, d_slide, rolling = other.slide(placed)
    return t_slide + float(other.time_to_roll(rolling, distance - d_slide)) - catch_time


def misses(episodes: int, seed: int, scales=SCALES) -> dict:
    """The ViaSequence reference with the rolling friction drawn in ``scales`` (low, high)
    times the model's, every other factor fixed."""
    env = gym.make("Arm6RBallInterceptViaSequence-v0",
                   randomize={"ball_rolling_friction_scale": list(scales)})
    policy = InterceptPlanner(env)
    scale, success = [], []
    for i in range(episodes):
        obs, info = env.reset(seed=seed + i)
        scale.append(info["randomization"]["ball_rolling_friction_scale"])
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            done = term or trunc
        success.append(bool(info["is_success"]))
    env.close()
    scale, success = np.array(scale), np.array(success)
    return {"episodes": episodes, "successes": int(success.sum()),
            "missed_less": int((~success & (scale < 1.0)).sum()),
            "missed_more": int((~success & (scale >= 1.0)).sum()),
            "episodes_less": int((scale < 1.0).sum())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--fixed-episodes", type=int, default=60)
    parser.add_argument("--seed", type=int, default=100000)
    parser.add_argument("--out", default=str(ROOT / "results" / "intercept" / "friction.md"))
    args = parser.parse_args()
    speed, when = MIDDLE
    header = "| rolling friction (x the model's) | " + " | ".join(f"x{f}" for f in FIXED) + " |"
    shifts = " | ".join(f"{round(1000 * arrival_shift(f, speed, when)) or 0:+d} ms" for f in FIXED)
    rows = [header, "|---|" + "---:|" * len(FIXED),
            f"| arrival at the catch point, against the model's, of a ball that would pass it at {speed} m/s "
            f"{when} s after reset | {shifts} |"]
    cells = []
    for f in FIXED:
        k = misses(args.fixed_episodes, args.seed, (f, f))["successes"]
        cells.append(f"{100 * k / args.fixed_episodes:.0f}%")
        print(f"x{f}: {k} of {args.fixed_episodes}", file=sys.stderr, flush=True)
    rows.append(f"| ViaSequence reference's success ({args.fixed_episodes} episodes, seeds {args.seed}..) | "
                + " | ".join(cells) + " |")
    r = misses(args.episodes, args.seed)
    lo, hi = wilson_interval(r["successes"], r["episodes"])
    missed = r["episodes"] - r["successes"]
    text = "\n".join(rows) + (
        f"\n\nThe mild preset's rolling friction alone (x{SCALES[0]}-x{SCALES[1]}), seeds {args.seed}.."
        f"{args.seed + args.episodes - 1}: {r['successes']} of {r['episodes']} "
        f"({100 * r['successes'] / r['episodes']:.1f}%, 95% CI {100 * lo:.1f}-{100 * hi:.1f}); "
        + (f"of the {missed} misses {r['missed_less']} had less rolling friction than the model's "
           f"({r['episodes_less']} of the episodes did), {r['missed_more']} more.\n" if missed else "no misses.\n"))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()

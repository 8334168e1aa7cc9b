"""What a policy does to the arm beside the same mode's reference policy (the action-space
study's second table, agents/arm_effects.py): N unseen episodes of each, a row each to stdout
(Markdown), the per-episode records and the means to ``--json``.

    python scripts/arm_effects.py runs/levers/InterceptViaPointDense/today_s4/model.zip \
        --env Arm6RBallInterceptViaPointDense-v0 --episodes 100 --json effects.json
"""

from __future__ import annotations

import argparse
import json
import sys

from arm6r_gym.agents.arm_effects import FIGURES, episode_effects, summarize
from arm6r_gym.agents.evaluate import load_policy
from arm6r_gym.envs.make import make_env
from arm6r_gym.provenance import provenance


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("policy", help="a model zip, or planner / random")
    p.add_argument("--env", required=True, help="the env id the policy acts in")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=100000, help="first seed (default 100000: the unseen episodes)")
    p.add_argument("--json", default=None, help="write the records and the means here")
    a = p.parse_args()
    if a.episodes < 1:
        p.error("--episodes must be at least 1")
    env = make_env(a.env)
    result: dict = {"env_id": a.env, "episodes": a.episodes, "seed": a.seed, "policies": {},
                    "provenance": provenance()}
    for spec in dict.fromkeys([a.policy, "planner"]):
        policy = load_policy(spec, env, seed=a.seed, env_id=a.env)
        rows = []
        for k in range(a.episodes):
            rows.append(episode_effects(env, policy, a.seed + k))
            print(f"arm_effects: {spec}: {k + 1}/{a.episodes}", file=sys.stderr, flush=True)
        result["policies"][spec] = {"mean": summarize(rows), "episodes": rows}
    env.close()
    print("| policy | " + " | ".join(f"{label} ({unit})" if unit else label for _, unit, label in FIGURES) + " |")
    print("|---" * (len(FIGURES) + 1) + "|")
    for spec, r in result["policies"].items():
        cells = ["-" if r["mean"].get(k) is None else f"{r['mean'][k]:.3g}" for k, _, _ in FIGURES]
        print(f"| {spec} | " + " | ".join(cells) + " |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The reference policy on a UR5e (issue 36: ">= 98% of 500 unseen episodes in every task x
mode"): `arm6r eval --robot ur5e --policy planner` on every task's dense id in every mode, one
JSON per id in results/ur5e/ (planner_TASKMODEDense-v0.json), and the table of the kept JSONs
(results/ur5e/planner.md, on stdout with --table).

    python scripts/ur5e_check.py --episodes 500 --seed 300000     # every id (the pending check)
    python scripts/ur5e_check.py --episodes 100 --only OverWallViaPointDense-v0,...
    python scripts/ur5e_check.py --table > results/ur5e/planner.md

Each id runs as its own `nice -n 10 arm6r eval` process, one after another; an id whose JSON
is already there with at least --episodes episodes at --seed is skipped (--force reruns it).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "ur5e"
TASKS = ("Grasp", "Place", "OverWall", "Intercept")
MODES = ("ViaPoint", "ViaSequence", "EEDelta", "JointDelta")
IDS = tuple(f"{t}{m}Dense-v0" for t in TASKS for m in MODES)


def path_of(name: str) -> Path:
    return OUT / f"planner_{name}.json"


def run(name: str, episodes: int, seed: int, force: bool) -> None:
    path = path_of(name)
    if path.exists() and not force:
        kept = json.loads(path.read_text())
        if kept["episodes"] >= episodes and kept["seed"] == seed:
            print(f"ur5e_check: {name} kept ({kept['episodes']} episodes)", file=sys.stderr)
            return
    cmd = ["nice", "-n", "10", "arm6r", "eval", "--env", f"Arm6RBall{name}", "--robot", "ur5e", "--policy",
           "planner", "--episodes", str(episodes), "--seed", str(seed), "--no-progress", "--json", str(path),
           "--force"]
    print("ur5e_check: " + " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def table() -> str:
    """The kept JSONs as a Markdown table, every id in order (a row per id measured)."""
    lines = ["| id (robot ur5e) | episodes | seeds | success | 95% interval | IK failures / episode |",
             "|---|---:|---|---:|---|---:|"]
    for name in IDS:
        path = path_of(name)
        if not path.exists():
            lines.append(f"| Arm6RBall{name} | | | pending | | |")
            continue
        d = json.loads(path.read_text())
        lo, hi = d["success_ci95"]
        n, s = d["episodes"], d["seed"]
        lines.append(f"| Arm6RBall{name} | {n} | {s}-{s + n - 1} | {100 * d['success_rate']:.1f}% | "
                     f"{100 * lo:.1f}-{100 * hi:.1f}% | {d['ik_failures_per_episode']:.3f} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--seed", type=int, default=300000, help="first unseen seed (default 300000)")
    p.add_argument("--only", default=None, help="comma-separated ids without the Arm6RBall prefix")
    p.add_argument("--force", action="store_true", help="rerun ids whose JSON is kept")
    p.add_argument("--table", action="store_true", help="print the table of the kept JSONs, then stop")
    a = p.parse_args()
    if a.table:
        sys.stdout.write(table())
        return 0
    names = IDS if a.only is None else tuple(a.only.split(","))
    unknown = [n for n in names if n not in IDS]
    if unknown:
        p.error(f"unknown ids {unknown}; ids: {', '.join(IDS)}")
    OUT.mkdir(parents=True, exist_ok=True)
    for name in names:
        run(name, a.episodes, a.seed, a.force)
    (OUT / "planner.md").write_text(table())
    sys.stdout.write(table())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

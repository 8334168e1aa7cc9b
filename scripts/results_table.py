"""Print the README's results tables (Markdown) from results/*.json.

    python scripts/results_table.py
"""

import json
from pathlib import Path

R = Path(__file__).resolve().parents[1] / "results"


def load(name):
    p = R / f"{name}.json"
    return json.loads(p.read_text()) if p.exists() else None


def row(label, r):
    lo, hi = r["success_ci95"]
    return (f"| {label} | {r['episodes']} | {100 * r['success_rate']:.1f}% ({100 * lo:.1f}–{100 * hi:.1f}) | "
            f"{r['mean_return']:.3f} | {r['mean_decisions']:.2f} | {r['ik_failures_per_episode']:.3f} | "
            f"{1e3 * r['mean_planning_time_s']:.2f} | {r['sim_time_s'] / r['episodes']:.2f} |")


def main():
    print("| policy, environment | episodes | success (95% CI) | mean return | decisions / episode | "
          "IK failures / episode | planning ms / decision | simulated s / episode |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for mode in ("ViaPoint", "ViaSequence"):
        for interp in ("cubic", "quintic", "spline"):
            r = load(f"planner_{mode}_{interp}")
            if r:
                print(row(f"planner, {mode}, {interp}", r))
    for mode in ("EEDelta", "JointDelta"):
        r = load(f"planner_{mode}")
        if r:
            print(row(f"planner, {mode}", r))
    for name, label in (("published_sac_viapoint_dense_servo_rate",
                         "published SAC, ViaPointDense (quintic), on the servo-rate physics"),
                        ("trained_sac_viapoint_dense", "SAC, ViaPointDense (quintic), trained and evaluated at 50 ms"),
                        ("trained_sac_her_eedelta", "SAC + HER, EEDelta, 50 ms physics"),
                        ("trained_sac_her_jointdelta", "SAC + HER, JointDelta, 50 ms physics")):
        r = load(name)
        if r:
            print(row(label, r))


if __name__ == "__main__":
    main()

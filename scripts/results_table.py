"""Print the results tables of docs/results.md (Markdown) from results/*.json.

    python scripts/results_table.py                             # policies on 500 episodes
    python scripts/results_table.py --sweep viapoint_reliable   # a kept sweep, per seed
    python scripts/results_table.py --study study               # a kept sweep, per configuration
    python scripts/results_table.py --learner                   # SB3's SAC beside SBX's, per seed
"""

import json
from pathlib import Path

import numpy as np

R = Path(__file__).resolve().parents[1] / "results"


def load(name):
    p = R / f"{name}.json"
    return json.loads(p.read_text()) if p.exists() else None


def row(label, r):
    lo, hi = r["success_ci95"]
    return (f"| {label} | {r['episodes']} | {100 * r['success_rate']:.1f}% ({100 * lo:.1f}–{100 * hi:.1f}) | "
            f"{r['mean_return']:.3f} | {r['mean_decisions']:.2f} | {r['ik_failures_per_episode']:.3f} | "
            f"{1e3 * r['mean_planning_time_s']:.2f} | {r['sim_time_s'] / r['episodes']:.2f} |")


def sweep_table(name: str = "viapoint_reliable", checkpoint: int = 10_000) -> str:
    """Per seed: evaluations during training (decisions and minutes to 50%/90%, final) and the
    final model on 100 unseen episodes (results/sweeps/NAME/eval_unseen/*.json); where the
    sweep's checkpoints after ``checkpoint`` decisions were evaluated too
    (RUN_checkpoints_model_N_steps.json), a column with those and the minute they were taken;
    where the best models were evaluated (RUN_best_model.json), a column with those; and each
    run's whole training, decisions and minutes, from its kept summary.json (runs that shared
    the machine make fewer decisions in their minutes: the count says how much each learned)."""
    from arm6r_gym.agents.curves import load_curve

    folder = R / "sweeps" / name
    study = json.loads((folder / "study.json").read_text())
    unseen = folder / "eval_unseen"
    early = any(unseen.glob(f"*_checkpoints_model_{checkpoint}_steps.json"))
    head = ("| configuration | seed | decisions to 50% / 90% | minutes to 50% / 90% | final evaluation (30 ep.) "
            "| unseen: final model (100 ep.) | unseen: IK failures / episode | unseen: decisions / episode |")
    rule = "|---|---:|---:|---:|---:|---:|---:|---:|"
    if early:
        head += f" unseen: at {checkpoint:,} decisions (minute) |"
        rule += "---:|"
    best = any(unseen.glob("*_best_model.json"))
    if best:
        head += " unseen: best model (100 ep.) |"
        rule += "---:|"
    head += " trained: decisions (minutes) |"
    rule += "---:|"
    rows = [head, rule]
    extra = int(early) + int(best) + 1

    def fmt(v, scale=1.0, pattern="{:,.0f}"):
        return "never" if v is None else pattern.format(v / scale)

    for c in study["configurations"]:
        label = _label(c["env_id"])
        for seed, s in c["per_seed"].items():
            run = f"sac_{c['env_id']}_s{seed}"
            path = unseen / f"{run}_model.json"
            if s.get("final_success") is None or not path.exists():
                rows.append(f"| {label} | {seed} | not run yet | | | | | |" + " |" * extra)
                continue
            u = json.loads(path.read_text())
            row = (f"| {label} | {seed} | {fmt(s.get('decisions_to_50'))} / {fmt(s.get('decisions_to_90'))} | "
                   f"{fmt(s.get('wall_s_to_50'), 60, '{:.1f}')} / {fmt(s.get('wall_s_to_90'), 60, '{:.1f}')} | "
                   f"{100 * s['final_success']:.0f}% | {_success(u)} | "
                   f"{u['ik_failures_per_episode']:.2f} | {u['mean_decisions']:.2f} |")
            if early:
                cp = unseen / f"{run}_checkpoints_model_{checkpoint}_steps.json"
                if cp.exists():
                    curve = load_curve(folder / "runs" / run)      # the evaluation at the checkpoint's step
                    minute = float(np.interp(checkpoint, curve["steps"], curve["wall"])) / 60
                    row += f" {100 * json.loads(cp.read_text())['success_rate']:.0f}% ({minute:.1f}) |"
                else:
                    row += " |"
            if best:
                b = unseen / f"{run}_best_model.json"
                row += f" {_success(json.loads(b.read_text()))} |" if b.exists() else " |"
            summary = folder / "runs" / run / "summary.json"
            if summary.exists():
                t = json.loads(summary.read_text())
                row += f" {t['timesteps']:,} ({t['wall_time_s'] / 60:.1f}) |"
            else:
                row += " |"
            rows.append(row)
    return "\n".join(rows)


def _success(r: dict) -> str:
    """An `arm6r eval` JSON's success and its 95% interval, in whole percent."""
    lo, hi = r["success_ci95"]
    return f"{100 * r['success_rate']:.0f}% ({100 * lo:.0f}–{100 * hi:.0f})"


def _label(env_id: str) -> str:
    """A table's name for a SAC configuration: the mode and reward, "+ HER" on the sparse one."""
    from arm6r_gym.envs.registry import spec_of

    spec = spec_of(env_id)
    mode = ("" if spec.task == "Grasp" else f"{spec.task} ") + spec.mode + ("Dense" if spec.reward == "dense" else "")
    return f"SAC, {mode}" if spec.reward == "dense" else f"SAC + HER, {mode}"


def study_table(name: str = "study") -> str:
    """Per configuration: the final models on 100 unseen episodes (mean and 95% CI across the
    seeds run so far, each seed's figure), the training evaluations' decisions and minutes
    to 90% per seed, and the unseen episodes' IK failures and decisions per episode."""
    from arm6r_gym.agents.study import ci95  # the sweep's own interval, on the unseen figures

    folder = R / "sweeps" / name
    study = json.loads((folder / "study.json").read_text())
    rows = ["| configuration | seeds run | unseen success: mean (95% CI across seeds) | per seed | "
            "decisions to 90% (per seed) | minutes to 90% (per seed) | IK failures / episode | decisions / episode |",
            "|---|---:|---:|---|---|---|---:|---:|"]
    for c in study["configurations"]:
        label = _label(c["env_id"])
        done = {seed: json.loads(p.read_text()) for seed in c["per_seed"]
                if (p := folder / "eval_unseen" / f"sac_{c['env_id']}_s{seed}_model.json").exists()}
        if not done:
            rows.append(f"| {label} | 0 of {len(c['seeds'])} | not run yet | | | | | |")
            continue
        success = [u["success_rate"] for u in done.values()]
        ci = ci95(success)
        ci_text = f" ({100 * ci[0]:.0f}–{100 * ci[1]:.0f})" if ci else ""

        def per_seed(key, scale=1.0, pattern="{:.0f}", c=c, done=done):
            return ", ".join("never" if (v := c["per_seed"][seed].get(key)) is None else pattern.format(v / scale)
                             for seed in done)

        rows.append(f"| {label} | {len(done)} of {len(c['seeds'])} | {100 * np.mean(success):.0f}%{ci_text} | "
                    + ", ".join(f"{100 * v:.0f}%" for v in success) + " | "
                    f"{per_seed('decisions_to_90')} | {per_seed('wall_s_to_90', 60, '{:.1f}')} | "
                    f"{np.mean([u['ik_failures_per_episode'] for u in done.values()]):.2f} | "
                    f"{np.mean([u['mean_decisions'] for u in done.values()]):.2f} |")
    return "\n".join(rows)


#: The learner study's runs by env id: (backend, kept sweep, algorithm), the reference (SB3's
#: SAC, the published settings) first
_VIAPOINT = (("SB3 SAC, 256x256", "viapoint_demos300", "sac"), ("SBX SAC, 128x128", "learner_sbx_viapoint", "sbx_sac"))
LEARNERS = {"Arm6RBallGraspViaPointDense-v0": _VIAPOINT, "Arm6RBallGraspViaPoint-v0": _VIAPOINT,
            "Arm6RBallGraspEEDeltaDense-v0": (("SB3 SAC, 256x256", "study", "sac"),
                                              ("SBX SAC, 128x128", "learner_sbx_eedelta", "sbx_sac"))}


def learner_table(seeds: tuple[int, ...] = (1, 2, 3)) -> str:
    """Per env id, backend and seed (the seeds both backends ran): decisions per second over the
    run (its decisions over its wall time, demonstrations and evaluations included), success
    at equal decisions (the evaluations both have) and decisions and minutes to 90%."""
    from arm6r_gym.agents.curves import load_curve

    runs = {}
    for env_id, learners in LEARNERS.items():
        for backend, sweep, algo in learners:
            for seed in seeds:
                folder = R / "sweeps" / sweep / "runs" / f"{algo}_{env_id}_s{seed}"
                if (folder / "summary.json").exists():
                    summary = json.loads((folder / "summary.json").read_text())
                    runs[(env_id, backend, seed)] = (load_curve(folder), summary)
    rows = []
    for env_id, learners in LEARNERS.items():
        found = [(b, s) for (e, b, s) in runs if e == env_id]
        if not found:
            continue
        grids = [set(runs[(env_id, b, s)][0]["steps"].astype(int).tolist()) for b, s in found]
        common = sorted(set.intersection(*grids))[:4]
        rows += [f"**{env_id}**", "", "| backend | seed | decisions / s over the run | "
                 + " | ".join(f"success at {d:,}" for d in common) + " | decisions to 90% | minutes to 90% |",
                 "|---|---:|---:|" + "---:|" * len(common) + "---:|---:|"]
        for backend, seed in sorted(found, key=lambda bs: (bs[0] != learners[0][0], bs[0], bs[1])):
            curve, summary = runs[(env_id, backend, seed)]
            rate = summary["timesteps"] / (summary["wall_time_s"] + summary.get("demo_time_s", 0.0))
            at = dict(zip(curve["steps"].astype(int).tolist(), curve["success"].tolist()))
            hit = np.flatnonzero(curve["success"] >= 0.9)
            to90 = (f"{int(curve['steps'][hit[0]]):,} | {curve['wall'][hit[0]] / 60:.1f}" if len(hit)
                    else "never | never")
            rows.append(f"| {backend} | {seed} | {rate:.1f} | " + " | ".join(f"{100 * at[d]:.0f}%" for d in common)
                        + f" | {to90} |")
        rows.append("")
    return "\n".join(rows)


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
    for name, label in (("published_sac_viapoint_dense",
                         "published SAC, ViaPointDense (`models/sac_viapoint_dense.zip`)"),
                        ("published_sac_her_viapoint", "published SAC + HER, ViaPoint (`models/sac_her_viapoint.zip`)"),
                        ("published_sac_viapoint_dense_servo_rate",
                         "first published SAC, ViaPointDense, 50 ms-trained, on the servo-rate physics (history)"),
                        ("trained_sac_viapoint_dense", "SAC, ViaPointDense (quintic), trained and evaluated at 50 ms"),
                        ("trained_sac_her_eedelta", "SAC + HER, EEDelta, 50 ms physics"),
                        ("trained_sac_her_jointdelta", "SAC + HER, JointDelta, 50 ms physics")):
        r = load(name)
        if r:
            print(row(label, r))


if __name__ == "__main__":
    import sys

    if sys.argv[1:2] == ["--sweep"]:
        print(sweep_table(*sys.argv[2:3]))
    elif sys.argv[1:2] == ["--study"]:
        print(study_table(*sys.argv[2:3]))
    elif sys.argv[1:2] == ["--learner"]:
        print(learner_table())
    else:
        main()

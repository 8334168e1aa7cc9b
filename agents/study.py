"""The study of a sweep: each configuration's runs aggregated (final success over the seeds with
a 95% interval, decisions and minutes to 50% / 90%, IK failures), as ``study.json`` and the
Markdown table of ``study.md``."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np

from arm6r_gym.agents.sweep_spec import SweepSpec, Trial, trial_state
from arm6r_gym.yamlfile import load_yaml

__all__ = ["aggregate", "ci95", "format_study", "run_summary"]

def run_summary(run: Path) -> dict:
    """One run folder's evaluation record: final success, decisions and wall seconds to 50%
    and 90% (None when never reached), IK failures per episode at the last evaluation."""
    from arm6r_gym.agents.curves import load_curve

    try:
        c = load_curve(run)
    except FileNotFoundError:
        return {"error": "no evaluations"}
    out = {"timesteps": c["steps"].tolist(), "success": c["success"].tolist(),
           "final_success": float(c["success"][-1]) if len(c["success"]) else None,
           "final_ik_failures_per_episode": float(c["ik_failures"][-1]) if len(c["ik_failures"]) else None}
    for level in (50, 90):
        hit = np.flatnonzero(c["success"] >= level / 100)
        out[f"decisions_to_{level}"] = int(c["steps"][hit[0]]) if len(hit) else None
        out[f"wall_s_to_{level}"] = float(c["wall"][hit[0]]) if len(hit) else None
    return out


def ci95(values: list[float]) -> list[float] | None:
    """95% t-interval of the mean success across seeds, within [0, 1] (None for fewer than two)."""
    if len(values) < 2:
        return None
    from scipy import stats

    m, sd, n = float(np.mean(values)), float(np.std(values, ddof=1)), len(values)
    half = float(stats.t.ppf(0.975, n - 1)) * sd / math.sqrt(n)
    return [max(0.0, m - half), min(1.0, m + half)]


def _config_differences(run: Path, spec: SweepSpec) -> dict:
    """The keys the spec sets (``hp``, ``env_kwargs``) whose value in the run's own
    config.yml differs from the spec's: {key: the run's value}."""
    path = run / "config.yml"
    if not path.exists():
        return {}
    try:
        config = load_yaml(path, "run config", allow_aliases=False)
    except ValueError:
        return {}
    if not isinstance(config, dict):
        return {}
    want = dict(spec.hp or {})
    if spec.env_kwargs:
        want["env_kwargs"] = spec.env_kwargs
    return {k: config.get(k) for k, v in want.items() if config.get(k) != v}


def aggregate(out: str | Path, spec: SweepSpec) -> dict:
    """``study.json``: one entry per configuration (env id, algo, env_kwargs, seeds) with the
    final success mean and 95% CI across the seeds whose trial finished, per-seed figures
    (``complete`` says whether the trial finished), the final success so far of those that
    did not (``incomplete_seeds``, not in the mean), and any trial errors; at the top,
    ``complete`` and the ``failed_trials`` (with their errors) and ``interrupted_trials``
    (neither finished nor failed: stopped by a signal or a kill, or not run yet), and the
    ``unevaluated_trials`` (finished without a single evaluation, so with no success figure:
    the study is then not ``complete`` either)."""
    out = Path(out)
    errors = json.loads((out / "errors.json").read_text()) if (out / "errors.json").exists() else {}
    configs, failed, interrupted, unevaluated = [], {}, [], []
    for env, algo in itertools.product(spec.envs, spec.algos):
        per_seed = {}
        for seed in spec.seeds_of(env):
            trial = Trial(env, algo, int(seed))
            run = out / "runs" / trial.name
            summary = run_summary(run)
            summary["complete"] = trial_state(run, spec.timesteps, spec.max_minutes) == "done"
            if not summary["complete"]:
                summary.pop("error", None)               # "no evaluations" (yet) is no error of a run not done
                if trial.name in errors:
                    summary["error"] = failed[trial.name] = errors[trial.name]
                else:
                    interrupted.append(trial.name)
            elif summary.get("final_success") is None:   # finished, but never evaluated: no figure to give
                summary["error"] = "finished without an evaluation (eval_freq above its steps)"
                unevaluated.append(trial.name)
            differs = _config_differences(run, spec)
            if differs:
                summary["config_differs_from_spec"] = differs
            per_seed[str(seed)] = summary
        done = {k: v for k, v in per_seed.items() if v["complete"]}
        finals = [s["final_success"] for s in done.values() if s.get("final_success") is not None]
        iks = [s["final_ik_failures_per_episode"] for s in done.values()
               if s.get("final_ik_failures_per_episode") is not None]
        configs.append({
            "env_id": env, "algo": algo, "env_kwargs": spec.env_kwargs or {}, "seeds": spec.seeds_of(env),
            "final_success_mean": float(np.mean(finals)) if finals else None,
            "final_success_ci95": ci95(finals),
            "final_success_per_seed": {k: v.get("final_success") if v["complete"] else None
                                       for k, v in per_seed.items()},
            "incomplete_seeds": {k: v.get("final_success") for k, v in per_seed.items() if not v["complete"]},
            "ik_failures_per_episode": float(np.mean(iks)) if iks else None,
            "per_seed": per_seed,
            "errors": {k: v["error"] for k, v in per_seed.items() if "error" in v},
            "seeds_whose_config_differs_from_spec": [k for k, v in per_seed.items()
                                                     if "config_differs_from_spec" in v],
        })
    return {"spec": vars(spec), "complete": not failed and not interrupted and not unevaluated,
            "failed_trials": failed, "interrupted_trials": interrupted, "unevaluated_trials": unevaluated,
            "configurations": configs}


def format_study(study: dict) -> str:
    """The study as a Markdown table (a line after it lists what did not finish)."""
    def fmt(v, pattern="{:.0f}"):
        return "never" if v is None else pattern.format(v)

    rows = ["| configuration | seeds | final success (mean, 95% CI) | decisions to 90% (per seed) | "
            "minutes to 90% (per seed) | IK failures / episode | errors |", "|---|---:|---|---|---|---:|---|"]
    for c in study["configurations"]:
        ci = c["final_success_ci95"]
        mean = "—" if c["final_success_mean"] is None else f"{100 * c['final_success_mean']:.0f}%"
        ci_text = f" ({100 * ci[0]:.0f}–{100 * ci[1]:.0f})" if ci else ""
        d90 = ", ".join(fmt(s.get("decisions_to_90")) for s in c["per_seed"].values())
        w90 = ", ".join(fmt(None if s.get("wall_s_to_90") is None else s["wall_s_to_90"] / 60, "{:.1f}")
                        for s in c["per_seed"].values())
        ik = "—" if c["ik_failures_per_episode"] is None else f"{c['ik_failures_per_episode']:.2f}"
        errors = "; ".join(f"seed {k}: {v}" for k, v in c["errors"].items()) or ""
        unfinished = c.get("incomplete_seeds") or {}
        seeds = f"{len(c['seeds']) - len(unfinished)} of {len(c['seeds'])}" if unfinished else f"{len(c['seeds'])}"
        rows.append(f"| {c['algo']} {c['env_id']} | {seeds} | {mean}{ci_text} | {d90} | {w90} | {ik} | "
                    f"{errors} |")
    if study.get("unevaluated_trials"):
        rows += ["", f"No evaluation: {', '.join(study['unevaluated_trials'])} finished without one, so with no "
                     "success figure (the first evaluation comes at eval_freq steps)."]
    if study.get("failed_trials") or study.get("interrupted_trials"):
        by = f" (stopped by {study['interrupted_by']})" if study.get("interrupted_by") else ""
        rows += ["", f"Incomplete{by}: failed {', '.join(study['failed_trials']) or 'none'}; not finished "
                     f"{', '.join(study['interrupted_trials']) or 'none'} (not in the means; --resume continues "
                     "them)."]
    return "\n".join(rows)

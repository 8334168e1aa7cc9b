"""``arm6r sweep``: many ``arm6r train`` runs on Ray Tune, one CPU each, with an embedded
local Ray instance by default (bound to 127.0.0.1) or an existing cluster (``--address``).

A spec is a YAML mapping::

    envs: [Arm6RBallGraspViaPointDense-v0, Arm6RBallGraspEEDeltaDense-v0]
    algos: [sac]
    seeds: [1, 2, 3]
    timesteps: 20000          # per run, in total
    max_minutes: 15           # per run (optional)
    hp: {learning_rate: 0.0003}          # overrides for every run (optional)
    env_kwargs: {interpolation: quintic}  # for every run (optional)
    seeds_per_env: {Arm6RBallGraspViaPointDense-v0: [1, 2, 3, 4, 5]}   # (optional)

The grid is envs × algos × seeds (an env in ``seeds_per_env`` has its own seeds). Each trial
is one run folder ``DIR/runs/ALGO_ENV_sSEED`` exactly as ``arm6r train`` makes it; trials run
seed-major (every configuration's first seed before any second one). ``--resume`` skips
finished trials (their summary says they reached ``timesteps`` or used their
``max_minutes``) and resumes the others from their checkpoints. A trial that fails is
reported with its error; the others go on. Afterwards ``DIR/study.json`` and
``DIR/study.md`` aggregate the run folders (see :func:`aggregate`).

Ray stays out of the core install (``pip install -e ".[sweep]"``): nothing imports it until a
sweep runs.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from arm6r_gym.agents.hyperparams import ALGOS
from arm6r_gym.envs.make import check_env_id
from arm6r_gym.files import atomic_write_text
from arm6r_gym.yamlfile import load_yaml, short

__all__ = ["SweepSpec", "Trial", "aggregate", "ci95", "format_study", "load_spec", "run_sweep"]

_SPEC_KEYS = {"envs", "algos", "seeds", "timesteps", "max_minutes", "hp", "env_kwargs", "checkpoint_freq",
              "seeds_per_env"}


@dataclass(frozen=True)
class Trial:
    env: str
    algo: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.algo}_{self.env}_s{self.seed}"

    @property
    def config(self) -> str:
        return f"{self.algo}_{self.env}"


@dataclass
class SweepSpec:
    envs: list
    algos: list
    seeds: list
    timesteps: int
    max_minutes: float | None = None
    hp: dict | None = None
    env_kwargs: dict | None = None
    checkpoint_freq: int = 10_000
    seeds_per_env: dict | None = None

    def seeds_of(self, env: str) -> list[int]:
        return list((self.seeds_per_env or {}).get(env, self.seeds))

    def trials(self) -> list[Trial]:
        """Seed-major: every configuration's first seed runs before any second seed, so a
        sweep stopped part-way has covered every configuration."""
        seeds = sorted({s for e in self.envs for s in self.seeds_of(e)})
        return [Trial(e, a, int(s)) for s, e, a in itertools.product(seeds, self.envs, self.algos)
                if s in self.seeds_of(e)]


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec; errors name the file and the key."""
    data = load_yaml(path, "sweep spec")
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping with envs, algos, seeds, timesteps")
    for key in data:
        if key not in _SPEC_KEYS:
            raise ValueError(f"{path}: key {short(key)}: unknown (known: {', '.join(sorted(_SPEC_KEYS))})")
    for key in ("envs", "algos", "seeds", "timesteps"):
        if key not in data:
            raise ValueError(f"{path}: key '{key}': missing")
    for key in ("envs", "algos", "seeds"):
        if not isinstance(data[key], list) or not data[key]:
            raise ValueError(f"{path}: key '{key}': expected a non-empty list, got {short(data[key])}")
    for env in data["envs"]:
        check_env_id(env)
    for algo in data["algos"]:
        if algo not in ALGOS:
            raise ValueError(f"{path}: key 'algos': unknown algorithm {short(algo)} (known: {', '.join(ALGOS)})")
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in data["seeds"]):
        raise ValueError(f"{path}: key 'seeds': expected integers, got {short(data['seeds'])}")
    _check_seeds_per_env(path, data)
    if not isinstance(data["timesteps"], int) or data["timesteps"] < 1:
        raise ValueError(f"{path}: key 'timesteps': expected a positive integer, got {short(data['timesteps'])}")
    for key in ("hp", "env_kwargs"):
        if data.get(key) is not None and not isinstance(data[key], dict):
            raise ValueError(f"{path}: key '{key}': expected a mapping, got {short(data[key])}")
    return SweepSpec(**data)


def _check_seeds_per_env(path, data: dict) -> None:
    per_env = data.get("seeds_per_env")
    if per_env is None:
        return
    if not isinstance(per_env, dict):
        raise ValueError(f"{path}: key 'seeds_per_env': expected a mapping of env ids to seeds")
    for env, seeds in per_env.items():
        if env not in data["envs"]:
            raise ValueError(f"{path}: key 'seeds_per_env': {short(env)} is not one of the spec's envs")
        if (not isinstance(seeds, list) or not seeds
                or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)):
            raise ValueError(f"{path}: key 'seeds_per_env': {env}: expected a list of integers")


def _trial_args(trial: Trial, spec: SweepSpec, out: Path, resume: bool):
    from arm6r_gym.agents.train import TrainArgs

    hp = [f"{k}={json.dumps(v)}" for k, v in (spec.hp or {}).items()]          # JSON is YAML
    if spec.env_kwargs:
        hp.append(f"env_kwargs={json.dumps(spec.env_kwargs)}")
    return TrainArgs(env=trial.env, algo=trial.algo, out=str(out / "runs" / trial.name), timesteps=spec.timesteps,
                     seed=trial.seed, hp=[] if resume else hp, max_minutes=spec.max_minutes, resume=resume,
                     progress=False, log_every=0, checkpoint_freq=spec.checkpoint_freq,
                     interpolation=(spec.env_kwargs or {}).get("interpolation", "quintic"))


def trial_state(run: Path, timesteps: int, max_minutes: float | None = None) -> str:
    """"done" (reached timesteps, or used its whole wall-clock budget), "partial" (has
    checkpoints) or "new"."""
    summary = run / "summary.json"
    if summary.exists():
        try:
            s = json.loads(summary.read_text())
        except json.JSONDecodeError:
            s = {}
        if s.get("timesteps", 0) >= timesteps:
            return "done"
        if max_minutes and s.get("wall_time_s", 0.0) >= 0.99 * 60.0 * max_minutes:
            return "done"
    if (run / "config.yml").exists() and any((run / "checkpoints").glob("model_*_steps.zip")):
        return "partial"
    return "new"


def _run_trial(config: dict) -> None:
    """The Ray Tune trainable: one ``arm6r train`` run (one CPU, one torch thread)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from ray import tune

    from arm6r_gym.agents.train import train

    trial = Trial(**config["trial"])
    spec = SweepSpec(**config["spec"])
    out = Path(config["out"])
    run = out / "runs" / trial.name
    state = trial_state(run, spec.timesteps, spec.max_minutes)
    if state == "done":
        tune.report({"timesteps": spec.timesteps, "skipped": 1})
        return
    if state == "new" and run.exists():
        from arm6r_gym.files import remove_run_folder

        if any(run.iterdir()):
            remove_run_folder(run)          # a run that died before its first checkpoint
    train(_trial_args(trial, spec, out, resume=state == "partial"), argv=["arm6r", "sweep", trial.name])
    summary = json.loads((run / "summary.json").read_text())
    tune.report({"timesteps": summary["timesteps"], "skipped": 0})


def _init_ray(address: str | None, num_cpus: int):
    import ray

    os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")   # keep 127.0.0.1 as given
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if address:
        os.environ.setdefault("RAY_AUTH_MODE", "token")
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, _node_ip_address="127.0.0.1",
                 log_to_driver=False, configure_logging=False)
    return ray


def run_sweep(spec_path: str | Path, out: str | Path, address: str | None = None, resume: bool = False,
              max_concurrent: int | None = None, report: bool = False) -> dict:
    """Run every trial of the spec (skipping finished ones with ``resume``), then aggregate;
    ``report``: aggregate the run folders as they are, training nothing (kept small files)."""
    spec = load_spec(spec_path)
    out = Path(out)
    if report:
        if not (out / "runs").is_dir():
            raise FileNotFoundError(f"--report: {out} has no runs/ folder (not a sweep folder)")
        study = aggregate(out, spec)
        study["wall_time_s"] = 0.0
        atomic_write_text(out / "study.json", json.dumps(study, indent=2) + "\n")
        atomic_write_text(out / "study.md", format_study(study) + "\n")
        return study
    if out.exists() and any(out.iterdir()) and not resume:
        raise FileExistsError(f"sweep folder {out} exists; pass --resume to continue it (a sweep never "
                              "deletes runs)")
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "spec.yml", Path(spec_path).read_text())
    trials = spec.trials()
    todo = [t for t in trials if trial_state(out / "runs" / t.name, spec.timesteps, spec.max_minutes) != "done"]
    print(f"arm6r sweep: {len(trials)} trials, {len(trials) - len(todo)} already done", file=sys.stderr)
    t0 = time.perf_counter()
    if todo:
        _tune(todo, spec, out, address, max_concurrent or min(len(todo), os.cpu_count() or 1))
    study = aggregate(out, spec)
    study["wall_time_s"] = time.perf_counter() - t0
    atomic_write_text(out / "study.json", json.dumps(study, indent=2) + "\n")
    atomic_write_text(out / "study.md", format_study(study) + "\n")
    return study


def _tune(todo, spec, out, address, max_concurrent):
    ray = _init_ray(address, max_concurrent)
    from ray import tune

    errors = {}

    class _Progress(tune.Callback):
        done = 0

        def on_trial_complete(self, iteration, trials, trial, **info):
            _Progress.done += 1
            print(f"arm6r sweep: {_Progress.done}/{len(todo)} trials finished ({trial.config['trial']})",
                  file=sys.stderr, flush=True)

        def on_trial_error(self, iteration, trials, trial, **info):
            _Progress.done += 1
            errors[Trial(**trial.config["trial"]).name] = "failed"
            print(f"arm6r sweep: {_Progress.done}/{len(todo)}: trial {trial.config['trial']} FAILED",
                  file=sys.stderr, flush=True)

    try:
        trainable = tune.with_resources(_run_trial, {"cpu": 1})
        space = {"trial": tune.grid_search([vars(t) for t in todo]), "spec": vars(spec), "out": str(out.resolve())}
        tuner = tune.Tuner(trainable, param_space=space,
                           tune_config=tune.TuneConfig(max_concurrent_trials=max_concurrent),
                           run_config=tune.RunConfig(name="tune", storage_path=str((out / "ray").resolve()),
                                                     verbose=0, callbacks=[_Progress()],
                                                     failure_config=tune.FailureConfig(fail_fast=False)))
        with contextlib.redirect_stdout(sys.stderr):           # Tune's tables are progress, not results
            results = tuner.fit()
        for result in results:
            if result.error is not None:
                name = Trial(**result.config["trial"]).name
                lines = [line for line in str(result.error).splitlines() if line.strip()]
                errors[name] = lines[-1][:300] if lines else type(result.error).__name__
    finally:
        ray.shutdown()
    if errors:
        atomic_write_text(out / "errors.json", json.dumps(errors, indent=2) + "\n")


# ------------------------------------------------------------------------ aggregation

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


def aggregate(out: str | Path, spec: SweepSpec) -> dict:
    """``study.json``: one entry per configuration (env id, algo, env_kwargs, seeds) with the
    final success mean and 95% CI across seeds, per-seed figures and any trial errors."""
    out = Path(out)
    errors = json.loads((out / "errors.json").read_text()) if (out / "errors.json").exists() else {}
    configs = []
    for env, algo in itertools.product(spec.envs, spec.algos):
        per_seed = {}
        for seed in spec.seeds_of(env):
            trial = Trial(env, algo, int(seed))
            summary = run_summary(out / "runs" / trial.name)
            if trial.name in errors:
                summary["error"] = errors[trial.name]
            per_seed[str(seed)] = summary
        finals = [s["final_success"] for s in per_seed.values() if s.get("final_success") is not None]
        iks = [s["final_ik_failures_per_episode"] for s in per_seed.values()
               if s.get("final_ik_failures_per_episode") is not None]
        configs.append({
            "env_id": env, "algo": algo, "env_kwargs": spec.env_kwargs or {}, "seeds": spec.seeds_of(env),
            "final_success_mean": float(np.mean(finals)) if finals else None,
            "final_success_ci95": ci95(finals),
            "final_success_per_seed": {k: v.get("final_success") for k, v in per_seed.items()},
            "ik_failures_per_episode": float(np.mean(iks)) if iks else None,
            "per_seed": per_seed,
            "errors": {k: v["error"] for k, v in per_seed.items() if "error" in v},
        })
    return {"spec": vars(spec), "configurations": configs}


def format_study(study: dict) -> str:
    """The study as a Markdown table."""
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
        rows.append(f"| {c['algo']} {c['env_id']} | {len(c['seeds'])} | {mean}{ci_text} | {d90} | {w90} | {ik} | "
                    f"{errors} |")
    return "\n".join(rows)

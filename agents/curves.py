"""Learning curves from run folders: success rate of the periodic evaluations against agent
decisions (environment steps) and against wall time."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

__all__ = ["current_evaluations", "load_curve", "plot_learning_curves", "plot_study"]


def current_evaluations(steps) -> list[int]:
    """Indices of the records a curve keeps when a run was resumed from a checkpoint older
    than its last records: the re-run's records supersede the killed call's from the step it
    resumed at, so each timestep appears once, in order (later records win)."""
    keep, low = [], math.inf
    for i in range(len(steps) - 1, -1, -1):
        if steps[i] < low:
            keep.append(i)
            low = steps[i]
    return keep[::-1]


def load_curve(run: str | Path) -> dict:
    """timesteps, success rate, wall seconds at each evaluation, and the run's label; for a run
    that recorded its clock, also ``train_wall`` (the wall seconds without the evaluations) and
    ``robot`` (the training envs' simulated robot seconds) at each evaluation."""
    run = Path(run)
    ev = run / "eval" / "evaluations.npz"
    if not ev.is_file():
        raise FileNotFoundError(f"{run}: no eval/evaluations.npz (is this a run folder of `arm6r train`?)")
    with np.load(ev) as data:
        steps = data["timesteps"].astype(float)
        success = (data["successes"].mean(axis=1) if "successes" in data and data["successes"].size
                   else np.zeros(len(steps)))
        ik = data["ik_failures_per_episode"] if "ik_failures_per_episode" in data else np.zeros(0)
        # the run's clock at each evaluation, where it recorded it (runs since the learner issue)
        clock = {k: data[k] for k in ("wall_s", "eval_s", "robot_s") if k in data and len(data[k]) == len(steps)}
    keep = current_evaluations(steps)              # a resumed run's re-made evaluations once
    if len(ik) == len(steps):
        ik = ik[keep]
    clock = {k: v[keep] for k, v in clock.items()}
    steps, success = steps[keep], success[keep]
    # wall time at each evaluation, interpolated from SB3's progress.csv (time_elapsed per log line)
    # SB3 restarts time_elapsed at each --resume: later calls continue from the last reading
    # of the earlier one; the demonstrations' seconds (summary.json) come first
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    start = float(summary.get("demo_time_s", 0.0))
    t_steps, t_wall = [0.0], [start]
    offset, last = start, 0.0
    if (run / "progress.csv").exists():
        with open(run / "progress.csv") as f:
            for row in csv.DictReader(f):
                if row.get("time/total_timesteps") and row.get("time/time_elapsed"):
                    elapsed = float(row["time/time_elapsed"])
                    if elapsed < last:
                        offset += last
                    last = elapsed
                    t_steps.append(float(row["time/total_timesteps"]))
                    t_wall.append(offset + elapsed)
    # a call resumed from an older checkpoint logs its steps again: its rows supersede
    rows = current_evaluations(t_steps)
    wall = np.interp(steps, np.array(t_steps)[rows], np.array(t_wall)[rows])
    config = (run / "config.yml").read_text() if (run / "config.yml").exists() else ""
    env_id = next((line.split(":", 1)[1].strip() for line in config.splitlines() if line.startswith("env_id:")), "")
    algo = next((line.split(":", 1)[1].strip() for line in config.splitlines() if line.startswith("algo:")), "")
    label = f"{algo.upper()} {env_id}".strip()
    curve = {"steps": steps, "success": success, "wall": wall, "ik_failures": ik,
             "label": f"{label} [{run.name}]" if label else run.name}
    if len(clock) == 3 and not np.isnan(clock["wall_s"]).any():
        # exact readings: the training's wall seconds (demonstrations and learning, the
        # evaluations left out) and the training envs' simulated robot seconds
        curve["train_wall"] = clock["wall_s"] - clock["eval_s"]
        curve["robot"] = clock["robot_s"]
    return curve


def plot_learning_curves(runs: list[str | Path], out: str | Path) -> Path:
    """Two panels: success rate against agent decisions (log scale) and against wall minutes."""
    from arm6r_gym.plotting import pyplot

    plt = pyplot()

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    curves = [load_curve(run) for run in runs]
    # where every run recorded its clock, the wall panel is the training's minutes alone
    training = all("train_wall" in c for c in curves)
    for c in curves:
        a.plot(np.maximum(c["steps"], 1), 100 * c["success"], marker=".", label=c["label"])
        b.plot((c["train_wall"] if training else c["wall"]) / 60, 100 * c["success"], marker=".", label=c["label"])
    a.set_xscale("log")
    return _finish(fig, [(a, b)], out, "one core" + (", evaluations left out" if training else ""),
                   ["evaluation success rate (%)"])


def _finish(fig, rows, out, wall_note: str, ylabels: list[str], legend: str = "upper left",
            title: str | None = None, wall_limit: float | None = None) -> Path:
    """Axis labels, grid, limits and legends of rows of the two success panels (against
    decisions, against wall minutes), then save: each row's legend inside its left panel at
    ``legend``, or one legend below the figure when ``legend == "below"`` (many lines); the
    wall panels end at ``wall_limit`` minutes when it is given."""
    from arm6r_gym.plotting import save_figure

    rows[-1][0].set_xlabel("agent decisions (environment steps)")
    rows[-1][1].set_xlabel(f"wall time (min), {wall_note}")
    for (a, b), ylabel in zip(rows, ylabels):
        a.set_ylabel(ylabel)
        for ax in (a, b):
            ax.grid(alpha=0.3)
            ax.set_ylim(-2, 102)
        if wall_limit is not None:
            b.set_xlim(0, wall_limit)
        if legend != "below":
            a.legend(fontsize=8 if len(rows) == 1 else 7, loc=legend)
    if title:
        fig.suptitle(title, fontsize=10)
    if legend == "below":
        handles, labels = rows[0][0].get_legend_handles_labels()
        fig.legend(handles, labels, fontsize=8, loc="lower center", ncol=2, frameon=False)
        return save_figure(fig, out, rect=(0, 0.055 * ((len(labels) + 1) // 2), 1, 1))
    return save_figure(fig, out)


def _band(curves: list[tuple[np.ndarray, np.ndarray]], grid: np.ndarray):
    """Mean and 95% t-band across seeds of step curves (x, y) on a common grid (each curve
    holds its last value after its end)."""
    from scipy import stats

    Y = np.array([np.interp(grid, x, y) for x, y in curves])
    mean = Y.mean(axis=0)
    if len(Y) < 2:
        return mean, mean, mean
    half = stats.t.ppf(0.975, len(Y) - 1) * Y.std(axis=0, ddof=1) / np.sqrt(len(Y))
    return mean, np.clip(mean - half, 0, 1), np.clip(mean + half, 0, 1)


def plot_study(study_dir: str | Path, out: str | Path) -> Path:
    """A sweep's curves: success against decisions and against wall time, each configuration's
    mean across seeds with its 95% band (``DIR/study.json`` names the run folders; the seeds
    whose trial did not finish, its ``incomplete_seeds``, are left out as from its means).
    A study of several tasks gets a row of the two panels per task."""
    import json

    from arm6r_gym.envs.registry import spec_of
    from arm6r_gym.plotting import pyplot

    study_dir = Path(study_dir)
    if not (study_dir / "study.json").is_file():
        raise FileNotFoundError(f"--study {study_dir}: not a sweep folder (no study.json in it; arm6r sweep writes "
                                "one into its --out folder, and --report rewrites it)")
    study = json.loads((study_dir / "study.json").read_text())
    configurations = study["configurations"]
    tasks = list(dict.fromkeys(spec_of(c["env_id"]).task for c in configurations))
    plt = pyplot()
    fig, axes = plt.subplots(len(tasks), 2, figsize=(11, 4.5 if len(tasks) == 1 else 3.2 * len(tasks)),
                             sharey=True, squeeze=False)
    # one colour per action mode (the env id without its task and reward), the dense reward
    # solid and the sparse one dashed, so a study of modes x rewards reads at a glance
    modes = list(dict.fromkeys(spec_of(c["env_id"]).mode for c in configurations))
    for c in configurations:
        spec = spec_of(c["env_id"])
        a, b = axes[tasks.index(spec.task)]
        unfinished = c.get("incomplete_seeds") or {}          # not in the means: not in the bands either
        runs = [study_dir / "runs" / f"{c['algo']}_{c['env_id']}_s{seed}" for seed in c["seeds"]
                if str(seed) not in unfinished]
        curves = [load_curve(r) for r in runs if (r / "eval" / "evaluations.npz").exists()]
        if not curves:
            continue
        color = f"C{modes.index(spec.mode) % 10}"
        style = "-" if spec.reward == "dense" else "--"
        label = f"{c['algo'].upper()} {c['env_id']} ({len(curves)} seed{'s' * (len(curves) > 1)})"
        for ax, key in ((a, "steps"), (b, "wall")):
            xs = [np.concatenate([[0.0], cv[key]]) for cv in curves]
            ys = [np.concatenate([[0.0], cv["success"]]) for cv in curves]
            grid = np.linspace(0, max(x[-1] for x in xs), 200)
            mean, lo, hi = _band(list(zip(xs, ys)), grid)
            scale = 1 / 60 if key == "wall" else 1
            ax.plot(grid * scale, 100 * mean, color=color, linestyle=style, label=label)
            ax.fill_between(grid * scale, 100 * lo, 100 * hi, color=color, alpha=0.12)
    if not any(b.get_lines() for _, b in axes):
        plt.close(fig)
        raise ValueError(f"--study {study_dir}: no finished run of the study has an evaluation (its study.json lists "
                         "the unevaluated trials): no curve to plot")
    # a run far past the study's wall-clock budget (one trained to a decision budget on a slower
    # machine) would stretch the wall panels: they then end at the budget (a run that stopped at
    # the budget ends moments after it), the decisions panels do not
    budget = study.get("spec", {}).get("max_minutes")
    longest = max((line.get_xdata()[-1] for _, b in axes for line in b.get_lines()), default=0)
    wall_limit = budget if budget is not None and longest > 1.05 * budget else None
    wall_note = "one core per run" + (f", cut at the {budget:g}-minute budget" if wall_limit else "")
    if len(tasks) == 1:
        return _finish(fig, axes, out, wall_note, ["evaluation success (%), mean, 95% band"],
                       legend="below" if len(configurations) > 3 else "upper left", wall_limit=wall_limit)
    return _finish(fig, axes, out, wall_note, [f"{task}: success (%)" for task in tasks], legend="lower right",
                   title="evaluation success: mean across seeds, 95% band", wall_limit=wall_limit)

"""Learning curves from run folders: success rate of the periodic evaluations against agent
decisions (environment steps) and against wall time."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

__all__ = ["load_curve", "plot_learning_curves"]


def load_curve(run: str | Path) -> dict:
    """timesteps, success rate, wall seconds at each evaluation, and the run's label."""
    run = Path(run)
    ev = run / "eval" / "evaluations.npz"
    if not ev.is_file():
        raise FileNotFoundError(f"{run}: no eval/evaluations.npz (is this a run folder of `arm6r train`?)")
    data = np.load(ev)
    steps = data["timesteps"].astype(float)
    success = data["successes"].mean(axis=1) if "successes" in data and data["successes"].size else np.zeros(len(steps))
    # wall time at each evaluation, interpolated from SB3's progress.csv (time_elapsed per log line)
    t_steps, t_wall = [0.0], [0.0]
    with open(run / "progress.csv") as f:
        for row in csv.DictReader(f):
            if row.get("time/total_timesteps") and row.get("time/time_elapsed"):
                t_steps.append(float(row["time/total_timesteps"]))
                t_wall.append(float(row["time/time_elapsed"]))
    wall = np.interp(steps, t_steps, t_wall)
    config = (run / "config.yml").read_text() if (run / "config.yml").exists() else ""
    env_id = next((line.split(":", 1)[1].strip() for line in config.splitlines() if line.startswith("env_id:")), "")
    algo = next((line.split(":", 1)[1].strip() for line in config.splitlines() if line.startswith("algo:")), "")
    label = f"{algo.upper()} {env_id}".strip()
    return {"steps": steps, "success": success, "wall": wall, "label": f"{label} [{run.name}]" if label else run.name}


def plot_learning_curves(runs: list[str | Path], out: str | Path) -> Path:
    """Two panels: success rate against agent decisions (log scale) and against wall minutes."""
    from arm6r_gym.plotting import pyplot, save_figure

    plt = pyplot()

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for run in runs:
        c = load_curve(run)
        a.plot(np.maximum(c["steps"], 1), 100 * c["success"], marker=".", label=c["label"])
        b.plot(c["wall"] / 60, 100 * c["success"], marker=".", label=c["label"])
    a.set_xscale("log")
    a.set_xlabel("agent decisions (environment steps)")
    b.set_xlabel("wall time (min), one core")
    a.set_ylabel("evaluation success rate (%)")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.set_ylim(-2, 102)
    a.legend(fontsize=8, loc="upper left")
    return save_figure(fig, out)

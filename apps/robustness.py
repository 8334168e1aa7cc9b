"""The robustness table: the reference planner and the published models under domain
randomization, each factor alone at two magnitudes (its range in the "mild" and in the
"strong" preset) and all factors together, on unseen episodes, with 95% intervals.

    python -m arm6r_gym.apps.robustness --out results/robustness [--episodes 500] [--jobs 2]

Every (condition, policy) cell is a file under ``OUT/cells/`` written when it finishes, so an
interrupted run resumes where it stopped (``--force`` recomputes them). A cell records the
factor ranges it ran under and is reused only when they, and its number of episodes, are
those of the run: a preset that has changed since (as ``mild`` did in issue 34) is measured
again. With
``--planner-everywhere PRESET`` it measures the planner under a preset on every task and
action mode instead (``OUT/planner_PRESET.md``). ``OUT/robustness.md``
is the table, ``OUT/robustness.png`` the figure (success against magnitude, one line per
policy), ``OUT/robustness.json`` everything. The camera factors act on image observations
only, so the table, of state-vector policies, leaves them out.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import signal
import sys
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from pathlib import Path

__all__ = ["POLICIES", "conditions", "main", "planner_on_every_task", "run"]

_ROOT = Path(__file__).resolve().parents[1]          # the checkout (apps/ is arm6r_gym.apps)
#: The policies of the table: name -> (env id, policy spec of ``arm6r eval``).
POLICIES: dict[str, tuple[str, str]] = {
    "planner": ("Arm6RBallGraspViaPointDense-v0", "planner"),
    "sac_viapoint_dense": ("Arm6RBallGraspViaPointDense-v0", str(_ROOT / "models" / "sac_viapoint_dense.zip")),
    "sac_her_viapoint": ("Arm6RBallGraspViaPoint-v0", str(_ROOT / "models" / "sac_her_viapoint.zip")),
}
#: The first unseen episode's seed (the published evaluations').
SEED = 100_000


def _idle_noise() -> set[str]:
    """The action-noise factors that act on no table policy's action mode (the ViaPoint grasp
    has no joint entries and a fixed duration): a row of them would measure the fixed world."""
    from arm6r_gym.envs.actions import ACTION_MODES, NOISE_FACTORS
    from arm6r_gym.envs.registry import spec_of

    used = set()
    for env_id, _ in POLICIES.values():
        spec = spec_of(env_id)
        used |= {t.factor for t in ACTION_MODES[spec.mode](**spec.mode_kwargs).noise_terms()}
    return set(NOISE_FACTORS) - used


def conditions(factors: list[str] | None = None) -> list[tuple[str, str, int, object]]:
    """(name, factor, magnitude 0/1/2, randomize spec) of every condition: the fixed world,
    each factor alone at its mild and its strong range, and every factor together. The camera
    factors (image observations only) and action-noise factors that act on none of the
    policies' action modes are left out."""
    from arm6r_gym.envs.randomize import PRESETS

    idle = _idle_noise()
    state_factors = [f for f in PRESETS["strong"] if not f.startswith("camera_") and f not in idle]
    chosen = state_factors if factors is None else factors
    unknown = [f for f in chosen if f not in state_factors]
    if unknown:
        raise ValueError(f"--factors: no state factor {unknown[0]!r} (factors: {', '.join(state_factors)})")
    out = [("nominal", "nominal", 0, "none")]
    for f in chosen:
        for magnitude, preset in ((1, "mild"), (2, "strong")):
            if f in PRESETS[preset]:
                out.append((f"{f} {preset}", f, magnitude, {f: list(PRESETS[preset][f])}))
    out += [("all mild", "all", 1, "mild"), ("all strong", "all", 2, "strong")]
    return out


def _cell(job) -> dict:
    name, factor, magnitude, spec, policy, episodes = job
    from arm6r_gym.agents.evaluate import evaluate

    env_id, pol = POLICIES[policy]
    r = evaluate(env_id, policy=pol, episodes=episodes, seed=SEED, progress=False,
                 env_kwargs={"randomize": spec})
    return {"condition": name, "factor": factor, "magnitude": magnitude, "randomize": spec, "policy": policy,
            "ranges": _ranges(spec), "env_id": env_id, "episodes": r["episodes"], "success_rate": r["success_rate"],
            "success_ci95": r["success_ci95"], "mean_return": r["mean_return"],
            "ik_failures_per_episode": r["ik_failures_per_episode"], "seed": SEED,
            **({"interrupted": r["interrupted"]} if "interrupted" in r else {})}


def run(out: str | Path, episodes: int = 500, policies: list[str] | None = None, factors: list[str] | None = None,
        jobs: int = 1, force: bool = False, figure_path: str | Path | None = None) -> list[dict]:
    """Evaluate every (condition, policy) cell not yet in ``out/cells`` and write the table,
    the figure (``figure_path``, default ``out/robustness.png``) and the JSON; returns the cells."""
    from arm6r_gym import checks

    episodes = checks.integer("episodes", episodes, 1)
    jobs = checks.integer("jobs", jobs, 1)
    policies = list(POLICIES) if policies is None else policies
    for p in policies:
        checks.choice("policy", p, list(POLICIES))
    out = Path(out)
    cells_dir = out / "cells"
    cells_dir.mkdir(parents=True, exist_ok=True)
    todo, done = [], {}
    for name, factor, magnitude, spec in conditions(factors):
        for p in policies:
            path = cells_dir / f"{name.replace(' ', '_')}__{p}.json"
            if path.exists() and not force:
                cell = json.loads(path.read_text())
                if _reusable(cell, episodes, spec):
                    done[path] = cell
                    continue
            todo.append((path, (name, factor, magnitude, spec, p, episodes)))
    print(f"robustness: {len(todo)} cells to run, {len(done)} already done, {episodes} episodes each",
          file=sys.stderr, flush=True)
    for i, ((path, _), cell) in enumerate(zip(todo, _cells(todo, _cell, jobs, cells_dir)), 1):
        done[path] = cell
        print(f"robustness: [{i}/{len(todo)}] {cell['condition']:<34} {cell['policy']:<20} "
              f"{100 * cell['success_rate']:5.1f}%", file=sys.stderr, flush=True)
    order = {(c[0], p): i for i, (c, p) in enumerate((c, p) for c in conditions(factors) for p in policies)}
    cells = sorted(done.values(), key=lambda c: order.get((c["condition"], c["policy"]), len(order)))
    cells = [c for c in cells if (c["condition"], c["policy"]) in order]
    (out / "robustness.json").write_text(json.dumps({"episodes": episodes, "seed": SEED, "cells": cells},
                                                    indent=1) + "\n")
    (out / "robustness.md").write_text(table(cells, policies))
    figure(cells, policies, Path(figure_path) if figure_path else out / "robustness.png")
    return cells


def _ranges(spec) -> dict[str, list[float]]:
    """The factor ranges ``spec`` (a preset name, a dict, a file) stands for, as JSON keeps them."""
    from arm6r_gym.envs.randomize import Randomization

    return {name: [float(low), float(high)] for name, (low, high) in Randomization(spec).ranges.items()}


def _reusable(cell: dict, episodes: int, spec) -> bool:
    """Whether a kept cell is this run's: the same number of episodes and the same factor
    ranges. A cell kept before cells recorded their ranges counts by its ``randomize``: a
    dict of ranges, or ``"none"``, is what it ran under; a preset's name may have meant other
    ranges then, and a factor since retired (``action_noise``) means none of this run's."""
    if cell.get("episodes") != episodes:
        return False
    if "ranges" in cell:
        return cell["ranges"] == _ranges(spec)
    kept = cell.get("randomize")
    if not (isinstance(kept, dict) or kept == "none"):
        return False
    try:
        return _ranges(kept) == _ranges(spec)
    except ValueError:
        return False


def _cells(todo: list, fn, jobs: int, cells_dir: Path):
    """Run ``fn`` on every job of ``todo`` ((path, job) pairs), writing each finished cell
    whole to its path (a killed run leaves whole cells only) and yielding it. SIGINT or SIGTERM
    stops the run after the cell in progress, which is kept only if its evaluation was not cut
    short: :class:`~arm6r_gym.agents.evaluate.Interrupted` says how many were kept."""
    from arm6r_gym.agents.evaluate import Interrupted, SignalStop

    kept = 0
    with _pool(jobs) as pool, SignalStop() as stop:
        futures = [(path, pool.submit(fn, job)) for path, job in todo]
        for path, future in futures:
            try:
                cell = None if stop.signum else future.result()
            except Interrupted as inner:         # the signal came before the cell's first episode ended
                cell, stop.signum = None, stop.signum or inner.signum
            cut = cell is None or "interrupted" in cell
            if not cut:
                tmp = path.with_suffix(".tmp")
                tmp.write_text(json.dumps(cell, indent=1) + "\n")
                os.replace(tmp, path)
                kept += 1
            signum = stop.signum or (signal.Signals[cell["interrupted"]] if "interrupted" in cell else None)
            if signum:
                pool.shutdown(wait=False, cancel_futures=True)
                raise Interrupted(signum, f"interrupted by {signal.Signals(signum).name}: {kept} cells of this "
                                          f"run kept in {cells_dir}; the same command goes on from there")
            yield cell


class _Inline(Executor):
    """One job at a time in this process (``--jobs 1``): no child to fork. A job runs when its
    result is asked for, so each cell is written as soon as it is done."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        return _Deferred(fn, args, kwargs)


class _Deferred(Future):
    """A future whose call runs, here, at the first :meth:`result`."""

    def __init__(self, fn, args, kwargs):
        super().__init__()
        self._call = (fn, args, kwargs)

    def result(self, timeout=None):
        if self._call is not None:
            fn, args, kwargs = self._call
            self._call = None
            try:
                self.set_result(fn(*args, **kwargs))
            except BaseException as err:
                self.set_exception(err)
        return super().result(timeout)


def _pool(jobs: int) -> Executor:
    """``jobs`` worker processes, started by spawn (a fork of a process holding torch's or
    PyBullet's threads can deadlock), or this process alone for one job."""
    if jobs == 1:
        return _Inline()
    return ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))


def planner_on_every_task(out: str | Path, preset: str = "mild", episodes: int = 100, jobs: int = 1,
                          force: bool = False) -> str:
    """The reference planner under ``preset`` on every task and action mode (the sparse ids:
    the reward does not change what the planner does), ``episodes`` unseen episodes each;
    writes ``out/planner_<preset>.md`` and ``.json`` and returns the table."""
    from arm6r_gym.envs.registry import MODES, TASKS

    out = Path(out)
    cells_dir = out / "cells"
    cells_dir.mkdir(parents=True, exist_ok=True)
    results, todo = {}, []
    for task in TASKS:
        for mode in MODES:
            path = cells_dir / f"planner_{preset}__{task}_{mode}.json"
            if path.exists() and not force and _reusable(json.loads(path.read_text()), episodes, preset):
                results[(task, mode)] = json.loads(path.read_text())
            else:
                todo.append((path, (task, mode, preset, episodes)))
    print(f"robustness: the planner under {preset!r}: {len(todo)} ids to run", file=sys.stderr, flush=True)
    for cell in _cells(todo, _planner_cell, jobs, cells_dir):
        results[(cell["task"], cell["mode"])] = cell
        print(f"robustness: {cell['env_id']:<36} {100 * cell['success_rate']:5.1f}%", file=sys.stderr, flush=True)
    lines = [f"The reference planner under the {preset!r} preset: success on {episodes} unseen episodes "
             f"(seeds {SEED}-{SEED + episodes - 1}), 95% Wilson intervals.", "",
             "| task | " + " | ".join(MODES) + " |", "|---|" + "---|" * len(MODES)]
    for task in TASKS:
        row = [f"{100 * c['success_rate']:.1f}% [{100 * c['success_ci95'][0]:.0f}, {100 * c['success_ci95'][1]:.0f}]"
               for c in (results[(task, m)] for m in MODES)]
        lines.append(f"| {task} | " + " | ".join(row) + " |")
    text = "\n".join(lines) + "\n"
    (out / f"planner_{preset}.md").write_text(text)
    (out / f"planner_{preset}.json").write_text(json.dumps(list(results.values()), indent=1) + "\n")
    return text


def _planner_cell(job) -> dict:
    task, mode, preset, episodes = job
    from arm6r_gym.agents.evaluate import evaluate

    env_id = f"Arm6RBall{task}{mode}-v0"
    r = evaluate(env_id, policy="planner", episodes=episodes, seed=SEED, progress=False,
                 env_kwargs={"randomize": preset})
    return {"task": task, "mode": mode, "env_id": env_id, "preset": preset, "ranges": _ranges(preset),
            "episodes": r["episodes"],
            "success_rate": r["success_rate"], "success_ci95": r["success_ci95"], "seed": SEED,
            **({"interrupted": r["interrupted"]} if "interrupted" in r else {})}


def table(cells: list[dict], policies: list[str]) -> str:
    """Markdown: one row per condition, success (95% interval) per policy."""
    by = {(c["condition"], c["policy"]): c for c in cells}
    names = list(dict.fromkeys(c["condition"] for c in cells))
    n = cells[0]["episodes"] if cells else 0
    lines = [f"Success on {n} unseen episodes (seeds {SEED}-{SEED + n - 1}), 95% Wilson intervals; a factor's "
             "range is the preset's (mild, strong), the others fixed.", "",
             "| condition | range | " + " | ".join(policies) + " |", "|---|---|" + "---|" * len(policies)]
    for name in names:
        first = next(by[(name, p)] for p in policies if (name, p) in by)
        spec = first["randomize"]
        rng = (f"[{spec[first['factor']][0]:g}, {spec[first['factor']][1]:g}]" if isinstance(spec, dict)
               else ("fixed world" if spec == "none" else f"preset {spec}"))
        row = []
        for p in policies:
            c = by.get((name, p))
            row.append("" if c is None else
                       f"{100 * c['success_rate']:.1f}% [{100 * c['success_ci95'][0]:.0f}, "
                       f"{100 * c['success_ci95'][1]:.0f}]")
        lines.append(f"| {name} | {rng} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def figure(cells: list[dict], policies: list[str], path: Path) -> None:
    """Success against magnitude (fixed, mild, strong), one panel per factor, one line per policy."""
    from arm6r_gym.plotting import pyplot

    plt = pyplot()
    nominal = {c["policy"]: c for c in cells if c["factor"] == "nominal"}
    factors = list(dict.fromkeys(c["factor"] for c in cells if c["factor"] != "nominal"))
    cols = 4
    rows = max(1, -(-len(factors) // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.4 * rows), sharey=True, squeeze=False)
    for ax, factor in zip(axes.ravel(), factors):
        for p in policies:
            pts = sorted([(0, nominal[p])] if p in nominal else [], key=lambda t: t[0])
            pts += sorted((c["magnitude"], c) for c in cells if c["factor"] == factor and c["policy"] == p)
            if not pts:
                continue
            x = [m for m, _ in pts]
            y = [100 * c["success_rate"] for _, c in pts]
            lo = [100 * c["success_ci95"][0] for _, c in pts]
            hi = [100 * c["success_ci95"][1] for _, c in pts]
            ax.plot(x, y, marker="o", label=p)
            ax.fill_between(x, lo, hi, alpha=0.15)
        ax.set_title(factor, fontsize=9)
        ax.set_xticks([0, 1, 2], ["fixed", "mild", "strong"], fontsize=8)
        ax.set_ylim(-2, 102)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(factors):]:
        ax.axis("off")
    axes[0, 0].set_ylabel("success, %")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _split(text: str | None) -> list[str] | None:
    return None if text is None else [x.strip() for x in text.split(",") if x.strip()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m arm6r_gym.apps.robustness", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="folder of the cells, table, figure and JSON")
    parser.add_argument("--episodes", type=int, default=500, help="unseen episodes per cell")
    parser.add_argument("--policies", default=None, help=f"comma-separated, of {', '.join(POLICIES)} (default all)")
    parser.add_argument("--factors", default=None, help="comma-separated state factors (default all)")
    parser.add_argument("--jobs", type=int, default=1, help="cells evaluated at once, one process each")
    parser.add_argument("--force", action="store_true", help="recompute cells already in OUT/cells")
    parser.add_argument("--figure", default=None, metavar="PNG",
                        help="where the figure goes (default OUT/robustness.png)")
    parser.add_argument("--planner-everywhere", default=None, metavar="PRESET",
                        help="instead: the planner under PRESET on every task and action mode")
    args = parser.parse_args(argv)
    if args.planner_everywhere is not None:
        from arm6r_gym.envs.randomize import PRESETS

        if args.planner_everywhere not in PRESETS:
            print(f"robustness: --planner-everywhere must be one of {list(PRESETS)}", file=sys.stderr)
            return 2
    from arm6r_gym.agents.evaluate import Interrupted

    try:
        if args.planner_everywhere is not None:
            print(planner_on_every_task(args.out, args.planner_everywhere, args.episodes, args.jobs, args.force),
                  end="")
            return 0
        cells = run(args.out, args.episodes, _split(args.policies), _split(args.factors), args.jobs, args.force,
                    args.figure)
    except Interrupted as stopped:
        print(f"robustness: {stopped}", file=sys.stderr)
        return stopped.exit_code
    except ValueError as err:
        print(f"robustness: {err}", file=sys.stderr)
        return 2
    print(table(cells, _split(args.policies) or list(POLICIES)), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())

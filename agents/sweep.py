"""``arm6r sweep``: many ``arm6r train`` runs on Ray Tune, one CPU each, with an embedded
local Ray instance by default (every Ray process bound to 127.0.0.1) or an existing cluster
(``--address``).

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
seed-major (every configuration's first seed before any second one).

Before Ray starts, every configuration's hyperparameters are resolved and checked as its
trials will resolve them, and its environment is made with its ``env_kwargs``
(:func:`~arm6r_gym.agents.sweep_spec.check_configurations`): a typo fails in seconds, naming the file, the configuration
and the key, not inside every trial. ``--resume`` skips finished trials (their summary says
they reached ``timesteps`` or used their ``max_minutes``) and resumes the others from their
checkpoints (their evaluations after that checkpoint are dropped first, so the re-run's
curve holds each timestep once); it refuses a spec that differs from the sweep's own
``spec.yml`` unless ``force_spec``. A trial that fails is reported with its error; the
others go on. SIGINT or SIGTERM stops the trials, each saving its model and a checkpoint at
its current step as ``arm6r train`` does (the driver tells them through the stop file
:data:`STOP_FILE`, since a signal never reaches the thread a Ray trial trains in; a second
signal, or trials still running :data:`GRACE_S` later, stops them at once, at their last
checkpoints), and still writes the study.
Afterwards ``DIR/study.json`` and ``DIR/study.md`` aggregate the run folders (see
:func:`~arm6r_gym.agents.study.aggregate`); ``study["complete"]`` says whether every trial finished.

Ray stays out of the core install (``pip install -e ".[sweep]"``): nothing imports it until a
sweep runs. The embedded instance is torn down when the driver exits, and by a watchdog
process (:func:`~arm6r_gym.agents.ray_local.watch_driver`) when the driver is killed.
"""

from __future__ import annotations

import _thread
import contextlib
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np

from arm6r_gym import interrupts
from arm6r_gym.agents.ray_local import init_ray, stop_watchdog
from arm6r_gym.agents.study import aggregate, format_study
from arm6r_gym.agents.sweep_spec import (
    SweepSpec,
    Trial,
    check_configurations,
    load_spec,
    spec_difference,
    train_command,
    trial_args,
    trial_state,
)
from arm6r_gym.files import atomic_write_text
from arm6r_gym.provenance import provenance
from arm6r_gym.yamlfile import short

__all__ = ["GRACE_S", "STOP_FILE", "run_sweep"]

#: The file in the sweep folder by which the driver asks its trials to stop (it holds the
#: signal's name): each running trial saves at its current step and ends, one not started
#: yet does not start.
STOP_FILE = ".stop"
#: How long the driver waits for its trials to save and end after a signal, s.
GRACE_S = 120.0

def _check_spec(spec_path, spec: SweepSpec, out: Path, force_spec: bool) -> Path | None:
    """Refuse (ValueError) a spec that differs from the sweep's own ``spec.yml`` unless
    ``force_spec``; with it, return where the old spec is to be kept."""
    kept = out / "spec.yml"
    if not kept.exists():
        return None
    diff = spec_difference(load_spec(kept), spec)
    if diff is None:
        return None
    key, was, now = diff
    if not force_spec:
        raise ValueError(f"{spec_path}: key '{key}' differs from the sweep's {kept}: was {short(was)}, now "
                         f"{short(now)}; the runs made so far hold the old value: pass --force-spec to "
                         "continue with the new spec (their study entries then say where a run's "
                         "config.yml differs from it) or use a new --out")
    n = 1
    while (out / f"spec.{n}.yml").exists():
        n += 1
    print(f"arm6r sweep: --force-spec: key '{key}' was {short(was)}, now {short(now)}; the old spec is kept "
          f"as {out / f'spec.{n}.yml'}", file=sys.stderr)
    return out / f"spec.{n}.yml"


def _drop_evaluations_after(run: Path, step: int) -> None:
    """Before a resume from the checkpoint at ``step``: drop the evaluations after it (the
    killed call's, which the re-run makes again), and any an earlier re-run superseded."""
    from arm6r_gym.agents.curves import current_evaluations
    from arm6r_gym.files import atomic_path

    path = run / "eval" / "evaluations.npz"
    if not path.exists():
        return
    with np.load(path) as data:
        arrays = dict(data)
    steps = arrays["timesteps"]
    keep = [i for i in current_evaluations(steps) if steps[i] <= step]
    if len(keep) == len(steps):
        return
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez(tmp, **{k: (v[keep] if v.ndim and len(v) == len(steps) else v) for k, v in arrays.items()})
    print(f"arm6r sweep: {run.name}: resuming from step {step}: dropped {len(steps) - len(keep)} evaluations "
          "it will make again", file=sys.stderr)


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
    if (out / STOP_FILE).exists():                  # the sweep is stopping: not started
        tune.report({"timesteps": 0, "skipped": 1, "stopped": 1})
        return
    if state == "new" and run.exists():
        from arm6r_gym.files import remove_run_folder

        if any(run.iterdir()):
            remove_run_folder(run)          # a run that died before its first checkpoint
    if state == "partial":
        from arm6r_gym.agents.callbacks import checkpoint_steps, list_checkpoints

        _drop_evaluations_after(run, checkpoint_steps(list_checkpoints(run / "checkpoints")[-1]))
    from arm6r_gym.agents.evaluate import Interrupted

    stopped = 0
    with interrupts.scope(), _stop_requests(out / STOP_FILE):
        try:
            args = trial_args(trial, spec, out, resume=state == "partial")
            train(args, argv=train_command(args))
        except Interrupted as stop:                 # saved at its current step (or had nothing to save)
            print(f"arm6r sweep: {trial.name}: {stop}", file=sys.stderr, flush=True)
            stopped = 1
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    tune.report({"timesteps": summary.get("timesteps", 0), "skipped": 0, "stopped": stopped})


@contextlib.contextmanager
def _stop_requests(stop_file: Path, period_s: float = 0.2):
    """While a trial trains: once the driver writes ``stop_file``, the trial's ``train`` stops
    as a signal would stop it (:func:`arm6r_gym.interrupts.request`), saving at its current step."""
    done = threading.Event()

    def watch() -> None:
        while not done.wait(period_s):
            if stop_file.exists():
                try:
                    name = stop_file.read_text().strip()
                except OSError:
                    name = ""
                interrupts.request(signal.Signals.__members__.get(name, signal.SIGTERM))
                return

    watcher = threading.Thread(target=watch, name="arm6r-sweep-stop", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        done.set()
        watcher.join(5)


# ------------------------------------------------------------------------ Ray, signals, teardown

class _Signals:
    """SIGINT and SIGTERM while a sweep runs. While trials run (:attr:`stop_file` set), the
    first one writes the stop file: each trial saves at its current step and ends, then the
    driver shuts Ray down and writes the study; a second one, or trials still running
    :data:`GRACE_S` later, raises KeyboardInterrupt in the driver, which shuts Ray down at once
    (the trials keep their last checkpoints). Before the trials start, the first one raises.
    The signal is remembered for the exit code."""

    def __init__(self):
        self.signum: int | None = None
        self.previous: dict = {}
        self.stop_file: Path | None = None
        self.hurried = False
        self.late = False

    def __enter__(self):
        return self.install()

    def install(self):
        """(Re)install the handlers: ``ray.init`` puts its own on SIGTERM (its core worker's
        failure handler, which ends the driver at once, no study written)."""
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                previous = signal.signal(sig, self.handle)
                self.previous.setdefault(sig, previous)
        return self

    def __exit__(self, *exc):
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        return False

    def handle(self, signum, frame) -> None:
        retry = interrupts.retried()
        interrupts.note(signum)
        name = signal.Signals(signum).name
        if retry:                                    # one an import held back, offered again
            interrupts.interrupt(signum, frame, retry)
            return
        if self.signum is None:
            self.signum = signum
            if self.stop_file is not None:
                atomic_write_text(self.stop_file, f"{name}\n")
                print(f"arm6r sweep: {name}: stopping the trials: each saves its model and a checkpoint at its "
                      "current step (a second signal stops them at once, at their last checkpoints); the study is "
                      "still written; --resume continues them", file=sys.stderr, flush=True)
                timer = threading.Timer(GRACE_S, self.too_late)
                timer.daemon = True
                timer.start()
                return
            print(f"arm6r sweep: {name}: stopping the trials (the study is still written; --resume continues "
                  "them)", file=sys.stderr, flush=True)
            interrupts.interrupt(signum, frame)      # after the running import, if one runs
            return
        if self.hurried or self.stop_file is None:
            return                                   # already on the way out
        self.hurried = True
        why = f"the trials did not stop within {GRACE_S:g} s" if self.late else f"{name} again"
        print(f"arm6r sweep: {why}: stopping them at once (each keeps its last checkpoint)", file=sys.stderr,
              flush=True)
        interrupts.interrupt(signum, frame)

    def too_late(self) -> None:
        """The grace period is over (a timer's thread): stop at once, as a second signal would."""
        if self.stop_file is not None and not self.hurried:
            self.late = True
            _thread.interrupt_main(self.signum)


def run_sweep(spec_path: str | Path, out: str | Path, address: str | None = None, resume: bool = False,
              max_concurrent: int | None = None, report: bool = False, force_spec: bool = False) -> dict:
    """Run every trial of the spec (skipping finished ones with ``resume``), then aggregate;
    ``report``: aggregate the run folders as they are, training nothing (kept small files).

    The returned study (also ``DIR/study.json``) says ``complete`` (every trial finished),
    lists the ``failed_trials`` and ``interrupted_trials``, and ``interrupted_by`` names the
    signal (SIGINT, SIGTERM) that stopped the sweep, if one did."""
    spec = load_spec(spec_path)
    out = Path(out)
    if report:
        if not (out / "runs").is_dir():
            raise FileNotFoundError(f"--report: {out} has no runs/ folder (not a sweep folder)")
        return _write_study(out, spec, 0.0, None)
    if out.exists() and any(out.iterdir()) and not resume:
        raise FileExistsError(f"sweep folder {out} exists; pass --resume to continue it (a sweep never "
                              "deletes runs)")
    keep_old_spec = _check_spec(spec_path, spec, out, force_spec) if resume else None
    check_configurations(spec, spec_path)
    out.mkdir(parents=True, exist_ok=True)
    if keep_old_spec is not None:
        atomic_write_text(keep_old_spec, (out / "spec.yml").read_text())
    atomic_write_text(out / "spec.yml", Path(spec_path).read_text())
    trials = spec.trials()
    todo = [t for t in trials if trial_state(out / "runs" / t.name, spec.timesteps, spec.max_minutes) != "done"]
    print(f"arm6r sweep: {len(trials)} trials, {len(trials) - len(todo)} already done", file=sys.stderr)
    (out / STOP_FILE).unlink(missing_ok=True)          # a stopped sweep's request is not this run's
    t0 = time.perf_counter()
    with _Signals() as signals:
        try:
            if todo:
                _tune(todo, spec, out, address, max_concurrent or min(len(todo), os.cpu_count() or 1), signals)
        except KeyboardInterrupt:
            signals.signum = signals.signum or signal.SIGINT
    return _write_study(out, spec, time.perf_counter() - t0, signals.signum)


def _write_study(out: Path, spec: SweepSpec, wall_time_s: float, signum: int | None) -> dict:
    study = aggregate(out, spec)
    study["interrupted_by"] = signal.Signals(signum).name if signum else None
    study["wall_time_s"] = wall_time_s
    study["provenance"] = provenance()
    atomic_write_text(out / "study.json", json.dumps(study, indent=2) + "\n")
    atomic_write_text(out / "study.md", format_study(study) + "\n")
    if study.get("unevaluated_trials"):
        print(f"arm6r sweep: no success figures for {len(study['unevaluated_trials'])} finished trials: they made no "
              f"evaluation (the first comes at eval_freq steps; lower hp.eval_freq below timesteps "
              f"{spec.timesteps}, or give them more time)", file=sys.stderr)
    if study["failed_trials"] or study["interrupted_trials"]:
        print(f"arm6r sweep: incomplete: {len(study['failed_trials'])} trials failed, "
              f"{len(study['interrupted_trials'])} did not finish (--resume continues them)", file=sys.stderr)
    return study


def _tune(todo, spec, out, address, max_concurrent, signals: _Signals):
    errors = {}
    ray = watchdog = None
    try:
        ray, watchdog = init_ray(address, max_concurrent)
        signals.install()
        from ray import tune

        class _Progress(tune.Callback):
            done = 0

            def on_trial_complete(self, iteration, trials, trial, **info):
                _Progress.done += 1
                how = "stopped by the signal" if (trial.last_result or {}).get("stopped") else "finished"
                print(f"arm6r sweep: {_Progress.done}/{len(todo)} trials {how} ({trial.config['trial']})",
                      file=sys.stderr, flush=True)

            def on_trial_error(self, iteration, trials, trial, **info):
                _Progress.done += 1
                errors[Trial(**trial.config["trial"]).name] = "failed"
                print(f"arm6r sweep: {_Progress.done}/{len(todo)}: trial {trial.config['trial']} FAILED",
                      file=sys.stderr, flush=True)

        trainable = tune.with_resources(_run_trial, {"cpu": 1})
        space = {"trial": tune.grid_search([vars(t) for t in todo]), "spec": vars(spec), "out": str(out.resolve())}
        tuner = tune.Tuner(trainable, param_space=space,
                           tune_config=tune.TuneConfig(max_concurrent_trials=max_concurrent),
                           run_config=tune.RunConfig(name="tune", storage_path=str((out / "ray").resolve()),
                                                     verbose=0, callbacks=[_Progress()],
                                                     failure_config=tune.FailureConfig(fail_fast=False)))
        signals.stop_file = out / STOP_FILE                 # from here a signal lets the trials save first
        try:
            with contextlib.redirect_stdout(sys.stderr):       # Tune's tables are progress, not results
                results = tuner.fit()
        finally:
            signals.stop_file = None
        for result in results:
            if result.error is not None:
                name = Trial(**result.config["trial"]).name
                lines = [line for line in str(result.error).splitlines() if line.strip()]
                errors[name] = lines[-1][:300] if lines else type(result.error).__name__
    finally:
        try:
            if ray is not None:
                ray.shutdown()
        finally:
            stop_watchdog(watchdog)
            (out / STOP_FILE).unlink(missing_ok=True)
            _record_errors(out, spec, todo, errors)


def _record_errors(out: Path, spec: SweepSpec, todo: list[Trial], errors: dict) -> None:
    """``DIR/errors.json``: each trial's error from its latest attempt; a trial run again
    loses its earlier error, and a finished trial has none."""
    path = out / "errors.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    ran = {t.name for t in todo}
    merged = {k: v for k, v in old.items() if k not in ran} | errors
    merged = {k: v for k, v in merged.items()
              if trial_state(out / "runs" / k, spec.timesteps, spec.max_minutes) != "done"}
    if merged or path.exists():
        atomic_write_text(path, json.dumps(merged, indent=2) + "\n")


# ------------------------------------------------------------------------ aggregation


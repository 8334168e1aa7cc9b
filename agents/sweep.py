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
(:func:`check_configurations`): a typo fails in seconds, naming the file, the configuration
and the key, not inside every trial. ``--resume`` skips finished trials (their summary says
they reached ``timesteps`` or used their ``max_minutes``) and resumes the others from their
checkpoints (their evaluations after that checkpoint are dropped first, so the re-run's
curve holds each timestep once); it refuses a spec that differs from the sweep's own
``spec.yml`` unless ``force_spec``. A trial that fails is reported with its error; the
others go on. SIGINT or SIGTERM stops the trials (resumable) and still writes the study.
Afterwards ``DIR/study.json`` and ``DIR/study.md`` aggregate the run folders (see
:func:`aggregate`); ``study["complete"]`` says whether every trial finished.

Ray stays out of the core install (``pip install -e ".[sweep]"``): nothing imports it until a
sweep runs. The embedded instance is torn down when the driver exits, and by a watchdog
process (:func:`watch_driver`) when the driver is killed.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from arm6r_gym.agents.hyperparams import ALGOS
from arm6r_gym.envs.make import check_env_id
from arm6r_gym.files import atomic_write_text
from arm6r_gym.yamlfile import load_yaml, short

__all__ = ["SweepSpec", "Trial", "aggregate", "check_configurations", "ci95", "format_study", "load_spec",
           "run_sweep", "spec_difference", "watch_driver"]

_SPEC_KEYS = {"envs", "algos", "seeds", "timesteps", "max_minutes", "hp", "env_kwargs", "checkpoint_freq",
              "seeds_per_env"}
#: The address every process of the embedded Ray instance binds to and talks to.
LOOPBACK = "127.0.0.1"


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
    _check_envs_and_algos(path, data)
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in data["seeds"]):
        raise ValueError(f"{path}: key 'seeds': expected integers, got {short(data['seeds'])}")
    _check_seeds_per_env(path, data)
    if not isinstance(data["timesteps"], int) or data["timesteps"] < 1:
        raise ValueError(f"{path}: key 'timesteps': expected a positive integer, got {short(data['timesteps'])}")
    for key in ("hp", "env_kwargs"):
        if data.get(key) is not None and not isinstance(data[key], dict):
            raise ValueError(f"{path}: key '{key}': expected a mapping, got {short(data[key])}")
    return SweepSpec(**data)


def _check_envs_and_algos(path, data: dict) -> None:
    for env in data["envs"]:
        try:
            check_env_id(env)
        except ValueError as err:
            raise ValueError(f"{path}: key 'envs': {err}") from None
    for algo in data["algos"]:
        if algo not in ALGOS:
            raise ValueError(f"{path}: key 'algos': unknown algorithm {short(algo)} (known: {', '.join(ALGOS)})")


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


def check_configurations(spec: SweepSpec, path: str | Path) -> None:
    """Resolve every configuration's hyperparameters as a new trial of it will (the
    algorithm's YAML entry, the spec's ``hp`` and ``env_kwargs`` on top, the trainer's
    checks) and make its environment with its ``env_kwargs``, before Ray starts; a mistake
    raises ValueError naming the spec file, the key and the configuration."""
    from arm6r_gym.agents.hyperparams import algo_class, check_hyperparams, resolve_hyperparams
    from arm6r_gym.envs.make import make_env

    for env_id, algo in itertools.product(spec.envs, spec.algos):
        config = f"configuration {algo}_{env_id}"
        cls = algo_class(algo)
        check_hyperparams(cls, spec.hp or {}, f"{path}: key 'hp'", config)
        args = _trial_args(Trial(env_id, algo, 0), spec, Path("."), resume=False)
        try:
            hp = resolve_hyperparams(args, cls, Path(args.out))
        except ValueError as err:
            raise ValueError(f"{path}: {config}: {err}") from None
        env_kwargs = {"interpolation": args.interpolation, **hp.get("env_kwargs", {})}
        try:
            make_env(env_id, **env_kwargs).close()
        except (TypeError, ValueError, KeyError) as err:
            message = " ".join(str(err).split()) or type(err).__name__
            raise ValueError(f"{path}: key 'env_kwargs': {config}: {message}") from None


def spec_difference(old: SweepSpec, new: SweepSpec) -> tuple[str, object, object] | None:
    """The first key (``hp.learning_rate`` for a nested one) where two specs differ, with
    its old and new values (``None`` where a key is absent); None when they are the same."""
    def normal(spec):
        d = dict(vars(spec))
        for key in ("hp", "env_kwargs", "seeds_per_env"):
            d[key] = d[key] or {}
        return d

    def first(a, b, prefix):
        if isinstance(a, dict) and isinstance(b, dict):
            for key in [*a, *(k for k in b if k not in a)]:
                found = first(a.get(key), b.get(key), f"{prefix}{key}.")
                if found:
                    return found
            return None
        return None if a == b else (prefix[:-1], a, b)

    return first(normal(old), normal(new), "")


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
    if state == "new" and run.exists():
        from arm6r_gym.files import remove_run_folder

        if any(run.iterdir()):
            remove_run_folder(run)          # a run that died before its first checkpoint
    if state == "partial":
        from arm6r_gym.agents.callbacks import checkpoint_steps, list_checkpoints

        _drop_evaluations_after(run, checkpoint_steps(list_checkpoints(run / "checkpoints")[-1]))
    train(_trial_args(trial, spec, out, resume=state == "partial"), argv=["arm6r", "sweep", trial.name])
    summary = json.loads((run / "summary.json").read_text())
    tune.report({"timesteps": summary["timesteps"], "skipped": 0})


# ------------------------------------------------------------------------ Ray, signals, teardown

def _is_loopback(address: str) -> bool:
    host = address.split("://")[-1].rsplit(":", 1)[0].strip("[]")
    return host in ("127.0.0.1", "localhost", "::1")


def _init_ray(address: str | None, num_cpus: int):
    """Start the embedded instance on 127.0.0.1 (or join ``address``); returns the ray
    module and the watchdog process (None when joining a cluster)."""
    # Ray reads RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER when it is imported: set before the import,
    # "0" makes its node address the given 127.0.0.1 (with "1", Linux's default, Ray swaps
    # 127.0.0.1 for the machine's interface address and every process listens there)
    if not address or _is_loopback(address):
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")          # nothing talks to the outside
    os.environ["TUNE_DISABLE_SIGINT_HANDLER"] = "1"                  # ours stops the sweep (_Signals)
    import ray
    import ray.util

    if address:
        os.environ.setdefault("RAY_AUTH_MODE", "token")
        ray.init(address=address, log_to_driver=False)
        return ray, None
    if ray.util.get_node_ip_address() != LOOPBACK:
        raise RuntimeError(f"Ray was imported before the sweep could keep it on {LOOPBACK}: an embedded instance "
                           f"would listen on {ray.util.get_node_ip_address()}; set "
                           "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 in the environment")
    watchdog = _start_watchdog()
    try:
        ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, _node_ip_address=LOOPBACK,
                 log_to_driver=False, configure_logging=False)
    except BaseException:
        _stop_watchdog(watchdog)
        raise
    return ray, watchdog


def _start_watchdog() -> subprocess.Popen | None:
    """A small process outside the driver's session that stops the Ray processes the driver
    started when the driver dies, even by SIGKILL (see :func:`watch_driver`)."""
    code = "import sys; from arm6r_gym.agents.sweep import watch_driver; watch_driver(int(sys.argv[1]))"
    try:
        proc = subprocess.Popen([sys.executable, "-c", code, str(os.getpid())], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, start_new_session=True)
    except OSError as err:
        print(f"arm6r sweep: warning: no watchdog ({err}): a killed driver leaves Ray's agents for a minute",
              file=sys.stderr)
        return None
    proc.stdout.readline()                         # "ready": its first look at the driver's children
    return proc


def _stop_watchdog(proc: subprocess.Popen | None) -> None:
    """Close the watchdog's pipe: it stops whatever Ray left (nothing, normally) and exits."""
    if proc is None:
        return
    with contextlib.suppress(OSError):
        proc.stdin.close()
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)
    proc.stdout.close()


def watch_driver(driver_pid: int, period_s: float = 0.25) -> None:
    """The sweep's watchdog: while its stdin is open, note every descendant of the driver
    (the Ray processes: GCS, raylet, agents, workers, and their children); at end of file
    (the driver closed it after ``ray.shutdown()``, or died) stop those still running,
    each by its PID (SIGTERM, then SIGKILL after 3 s). A killed driver's GCS and raylet die
    with it (Ray's own parent-death signal), its workers within seconds, but Ray's
    dashboard and runtime-env agents would otherwise keep running, and listening, for
    about a minute."""
    import psutil

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        driver = psutil.Process(driver_pid)
    except psutil.Error:
        return
    seen: dict[int, psutil.Process] = {}

    def look() -> None:
        with contextlib.suppress(psutil.Error):
            for child in driver.children(recursive=True):
                if child.pid != os.getpid():
                    seen.setdefault(child.pid, child)

    closed = threading.Event()

    def wait_for_eof() -> None:
        with contextlib.suppress(OSError):
            while sys.stdin.buffer.read(4096):
                pass
        closed.set()

    threading.Thread(target=wait_for_eof, daemon=True).start()
    look()
    print("ready", flush=True)
    while not closed.wait(period_s):
        look()
    look()
    died = not driver.is_running() or driver.status() == psutil.STATUS_ZOMBIE
    left = [p for p in seen.values() if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
    for p in left:
        with contextlib.suppress(psutil.Error):
            p.terminate()
    _, alive = psutil.wait_procs(left, timeout=3)
    for p in alive:
        with contextlib.suppress(psutil.Error):
            p.kill()
    if left and died:
        with contextlib.suppress(OSError):
            print(f"arm6r sweep: watchdog: the driver {driver_pid} died; stopped the {len(left)} Ray processes it "
                  "left", file=sys.stderr, flush=True)


class _Signals:
    """SIGINT and SIGTERM while a sweep runs: the first one raises KeyboardInterrupt in the
    driver, which shuts Ray down (its trials stop where they are, resumable from their
    checkpoints) and writes the study; the signal is remembered for the exit code."""

    def __init__(self):
        self.signum: int | None = None
        self.previous: dict = {}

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
        if self.signum is not None:
            return                                   # already on the way out
        self.signum = signum
        print(f"arm6r sweep: {signal.Signals(signum).name}: stopping the trials (the study is still written; "
              f"--resume continues them)", file=sys.stderr, flush=True)
        raise KeyboardInterrupt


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
    atomic_write_text(out / "study.json", json.dumps(study, indent=2) + "\n")
    atomic_write_text(out / "study.md", format_study(study) + "\n")
    if not study["complete"]:
        print(f"arm6r sweep: incomplete: {len(study['failed_trials'])} trials failed, "
              f"{len(study['interrupted_trials'])} did not finish (--resume continues them)", file=sys.stderr)
    return study


def _tune(todo, spec, out, address, max_concurrent, signals: _Signals):
    errors = {}
    ray = watchdog = None
    try:
        ray, watchdog = _init_ray(address, max_concurrent)
        signals.install()
        from ray import tune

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
        try:
            if ray is not None:
                ray.shutdown()
        finally:
            _stop_watchdog(watchdog)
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
    (neither finished nor failed: stopped by a signal or a kill, or not run yet)."""
    out = Path(out)
    errors = json.loads((out / "errors.json").read_text()) if (out / "errors.json").exists() else {}
    configs, failed, interrupted = [], {}, []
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
    return {"spec": vars(spec), "complete": not failed and not interrupted, "failed_trials": failed,
            "interrupted_trials": interrupted, "configurations": configs}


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
    if not study.get("complete", True):
        by = f" (stopped by {study['interrupted_by']})" if study.get("interrupted_by") else ""
        rows += ["", f"Incomplete{by}: failed {', '.join(study['failed_trials']) or 'none'}; not finished "
                     f"{', '.join(study['interrupted_trials']) or 'none'} (not in the means; --resume continues "
                     "them)."]
    return "\n".join(rows)

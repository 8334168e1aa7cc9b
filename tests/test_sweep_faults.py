"""`arm6r sweep` when things go wrong: a typo refused before Ray starts, a failed trial, a
trial killed half-way and resumed, SIGINT/SIGTERM of the driver, a changed spec on --resume,
and every socket of the embedded Ray instance on 127.0.0.1 (a SIGKILLed driver:
tests/test_sweep.py, where its sweep is resumed).

Each test is named after the item it checks. Sweeps run as subprocesses in their own session
(``start_new_session``); whatever a test leaves is stopped by its PID, never by name.
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import yaml

pytest.importorskip("ray")
pytestmark = [pytest.mark.timeout(600),
              pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::FutureWarning")]

TINY_HP = {"learning_starts": 12, "eval_freq": 20, "eval_episodes": 1, "buffer_size": 1000, "batch_size": 16,
           "policy_kwargs": {"net_arch": [16]}, "demos": 0}
ENV = "Arm6RBallGraspViaPoint-v0"
#: What a socket of the sweep may be bound to or connected to: 127.0.0.1, also in the
#: IPv4-mapped form a dual-stack (AF_INET6) socket bound to 127.0.0.1 shows (gRPC's servers
#: in the GCS, the raylet and the workers). Nothing else; no Ray component needed an exception.
LOOPBACK = ("127.0.0.1", "::ffff:127.0.0.1")


def _spec(folder: Path, name: str = "spec.yml", **overrides) -> Path:
    spec = {"envs": [ENV], "algos": ["sac"], "seeds": [1, 2], "timesteps": 60, "checkpoint_freq": 20,
            "hp": TINY_HP, **overrides}
    path = folder / name
    path.write_text(yaml.safe_dump(spec))
    return path


def _command(*args) -> list[str]:
    return [sys.executable, "-m", "arm6r_gym.apps.cli", "sweep", *map(str, args)]


def _sweep(*args, cwd, timeout=300):
    return subprocess.run(_command(*args), cwd=cwd, capture_output=True, text=True, timeout=timeout)


def _start(*args, cwd: Path) -> subprocess.Popen:
    """The sweep in its own session, its output in files (a pipe nobody reads could fill)."""
    with open(cwd / "sweep.out", "w") as out, open(cwd / "sweep.err", "w") as err:
        return subprocess.Popen(_command(*args), cwd=cwd, start_new_session=True, stdout=out, stderr=err)


def _finish(p: subprocess.Popen, cwd: Path, timeout: float = 300) -> tuple[str, str]:
    p.wait(timeout)
    return (cwd / "sweep.out").read_text(), (cwd / "sweep.err").read_text()


def _tree(pid: int) -> dict[int, psutil.Process]:
    """The sweep's processes: the driver's descendants (Ray's GCS, raylet, agents, workers,
    the watchdog) and whatever else is in its session (a worker whose parent died)."""
    procs = {}
    with contextlib.suppress(psutil.Error):
        root = psutil.Process(pid)
        procs[pid] = root
        for child in root.children(recursive=True):
            procs[child.pid] = child
    for proc in psutil.process_iter():
        with contextlib.suppress(psutil.Error, OSError):
            if os.getsid(proc.pid) == pid:
                procs.setdefault(proc.pid, proc)
    return procs


def _alive(procs) -> list[psutil.Process]:
    out = []
    for p in procs:
        with contextlib.suppress(psutil.Error):
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
    return out


def _stop(procs) -> None:
    """Whatever a test's sweep left, by PID."""
    for p in _alive(procs):
        with contextlib.suppress(psutil.Error):
            p.kill()


def _describe(p: psutil.Process) -> str:
    with contextlib.suppress(psutil.Error):
        return f"{p.pid} {' '.join(p.cmdline())[:100]}"
    return str(p.pid)


def _evaluations(run: Path) -> np.ndarray:
    with contextlib.suppress(OSError, ValueError, KeyError, EOFError):
        with np.load(run / "eval" / "evaluations.npz") as d:
            return d["timesteps"]
    return np.zeros(0)


def _checkpoint_steps(run: Path) -> list[int]:
    return sorted(int(p.name.split("_")[1]) for p in (run / "checkpoints").glob("model_*_steps.zip"))


# ------------------------------------------------------------------- item 5: a typo before Ray

@pytest.mark.parametrize("change,key,names", [
    ({"hp": {**TINY_HP, "learnin_rate": 0.001}}, "key 'hp'", "did you mean 'learning_rate'"),
    ({"env_kwargs": {"interpolaton": "quintic"}}, "key 'env_kwargs'", "interpolaton"),
])
def test_a_hyperparameter_typo_fails_before_ray_starts_naming_file_configuration_and_key(tmp_path, change, key,
                                                                                         names):
    """Before: Ray started, every trial failed inside it, and the sweep exited 0."""
    spec = _spec(tmp_path, **change)
    t0 = time.perf_counter()
    r = _sweep(spec, "--out", tmp_path / "out", cwd=tmp_path)
    assert r.returncode == 2, r.stderr[-2000:]
    line = r.stderr.strip().splitlines()[-1]
    assert str(spec) in line and key in line and f"configuration sac_{ENV}" in line and names in line, line
    assert not (tmp_path / "out").exists(), "refused before anything was made (no Ray, no run folder)"
    assert time.perf_counter() - t0 < 60


# ------------------------------------------------------------------- item 5: a trial killed half-way

@pytest.fixture(scope="module")
def killed_trial(tmp_path_factory):
    """Seed 1's trial is killed (its Ray worker, SIGKILL) between two checkpoints, after
    evaluations past the first; seed 2 finishes. Then ``--resume``."""
    folder = tmp_path_factory.mktemp("killed_trial")
    spec = _spec(folder, timesteps=120, checkpoint_freq=40)
    out = folder / "out"
    run1 = out / "runs" / f"sac_{ENV}_s1"
    p = _start(spec, "--out", out, "--max-concurrent", 1, cwd=folder)
    seen = {}
    try:
        t0 = time.time()
        killed = None
        while p.poll() is None and time.time() - t0 < 240 and killed is None:
            seen.update(_tree(p.pid))
            steps, checkpoints = _evaluations(run1), _checkpoint_steps(run1)
            if checkpoints and len(steps) and steps[-1] > checkpoints[-1] and not (run1 / "summary.json").exists():
                workers = [q for q in _alive(seen.values()) if "ImplicitFunc" in " ".join(q.cmdline())]
                if workers:
                    for w in workers:
                        w.kill()
                    killed = {"evaluations": _evaluations(run1).tolist(), "checkpoints": _checkpoint_steps(run1)}
            time.sleep(0.05)
        first_out, first_err = _finish(p, folder)
    finally:
        _stop(seen.values())
    assert killed, f"the trial was never caught between checkpoints: {p.returncode} {first_err[-2000:]}"
    first = {"returncode": p.returncode, "stderr": first_err, "stdout": first_out, "killed": killed,
             "study": json.loads((out / "study.json").read_text()),
             "errors_json": json.loads((out / "errors.json").read_text())}
    second = _sweep(spec, "--out", out, "--resume", cwd=folder)
    return {"spec": spec, "out": out, "run1": run1, "first": first, "second": second,
            "study": json.loads((out / "study.json").read_text())}


def test_a_failed_trial_makes_the_sweep_exit_1_with_the_study_marked_incomplete(killed_trial):
    """Before: exit 0, and study.json said nothing of it."""
    first = killed_trial["first"]
    assert first["returncode"] == 1, first["stderr"][-3000:]
    study = first["study"]
    assert study["complete"] is False and study["interrupted_by"] is None
    assert list(study["failed_trials"]) == [f"sac_{ENV}_s1"] and study["interrupted_trials"] == []
    assert study["failed_trials"][f"sac_{ENV}_s1"], "the error is recorded"
    assert '"complete": false' in first["stdout"] and "Incomplete" in first["stdout"]


def test_a_failed_half_run_does_not_count_toward_final_success_mean(killed_trial):
    """Before: the killed run's last evaluation was averaged with the finished seed's."""
    config = killed_trial["first"]["study"]["configurations"][0]
    with np.load(killed_trial["out"] / "runs" / f"sac_{ENV}_s2" / "eval" / "evaluations.npz") as d:
        finished = float(d["successes"][-1].mean())
    assert config["final_success_mean"] == pytest.approx(finished), "the mean is seed 2's alone"
    assert config["final_success_ci95"] is None, "one finished seed: no interval"
    assert config["final_success_per_seed"] == {"1": None, "2": pytest.approx(finished)}
    assert list(config["incomplete_seeds"]) == ["1"], "the half-run is reported on its own"
    assert config["per_seed"]["1"]["complete"] is False and config["per_seed"]["2"]["complete"] is True


def test_a_trial_that_failed_then_completed_on_resume_has_no_error_left(killed_trial):
    """Before: errors.json was never cleared, so study.json kept the error of a finished trial."""
    assert f"sac_{ENV}_s1" in killed_trial["first"]["errors_json"]
    second = killed_trial["second"]
    assert second.returncode == 0, second.stderr[-3000:]
    study = killed_trial["study"]
    assert study["complete"] is True and study["failed_trials"] == {} and study["interrupted_trials"] == []
    config = study["configurations"][0]
    assert config["errors"] == {} and "error" not in config["per_seed"]["1"]
    assert json.loads((killed_trial["out"] / "errors.json").read_text()) == {}
    assert set(config["final_success_per_seed"]) == {"1", "2"} and None not in config["final_success_per_seed"].values()
    assert len((killed_trial["run1"] / "command.txt").read_text().splitlines()) == 2, "resumed, not restarted"


def test_a_rerun_trial_curve_holds_each_timestep_once(killed_trial):
    """Before: the evaluations after the checkpoint the resume started from were made twice
    and appeared twice in evaluations.npz and in study.json's curve."""
    killed = killed_trial["first"]["killed"]
    assert killed["evaluations"][-1] > killed["checkpoints"][-1], "the kill left evaluations past the checkpoint"
    expected = list(range(20, 121, 20))
    assert _evaluations(killed_trial["run1"]).tolist() == expected
    per_seed = killed_trial["study"]["configurations"][0]["per_seed"]["1"]
    assert per_seed["timesteps"] == expected and len(per_seed["success"]) == len(expected)


# ------------------------------------------------------------------- item 5: a changed spec on --resume

def test_a_changed_spec_on_resume_is_refused_unless_force_spec(killed_trial, tmp_path):
    """Before: accepted, spec.yml overwritten, and study.json labelled the runs with an
    eval_episodes their config.yml did not hold."""
    out = tmp_path / "out"
    shutil.copytree(killed_trial["out"], out, ignore=shutil.ignore_patterns("ray"))
    old_text = (out / "spec.yml").read_text()
    changed = _spec(tmp_path, "changed.yml", timesteps=120, checkpoint_freq=40,
                    hp={**TINY_HP, "eval_episodes": 2})
    r = _sweep(changed, "--out", out, "--resume", cwd=tmp_path)
    assert r.returncode == 2, r.stderr[-2000:]
    line = r.stderr.strip().splitlines()[-1]
    assert "key 'hp.eval_episodes'" in line and "was 1, now 2" in line and "--force-spec" in line, line
    assert (out / "spec.yml").read_text() == old_text, "the sweep's spec is untouched"

    r = _sweep(changed, "--out", out, "--resume", "--force-spec", cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    assert (out / "spec.1.yml").read_text() == old_text and (out / "spec.yml").read_text() == changed.read_text()
    config = json.loads((out / "study.json").read_text())["configurations"][0]
    assert config["seeds_whose_config_differs_from_spec"] == ["1", "2"]
    for seed in ("1", "2"):
        run_config = yaml.safe_load((out / "runs" / f"sac_{ENV}_s{seed}" / "config.yml").read_text())
        assert config["per_seed"][seed]["config_differs_from_spec"] == {"eval_episodes": run_config["eval_episodes"]}
        assert run_config["eval_episodes"] == 1


# ------------------------------------------------------------------- item 5: SIGINT, SIGTERM; item 6

def _signalled_sweep(folder: Path, sig: int, to_group: bool) -> dict:
    """A sweep of two trials, one at a time, sent ``sig`` while its first trial trains (no
    periodic checkpoint yet: ``checkpoint_freq`` is past the point it gets to): as Ctrl-C
    sends it (to the whole foreground process group) or as `kill` does (to the driver).
    Every socket of its processes is noted on the way."""
    spec = _spec(folder, timesteps=20_000, checkpoint_freq=10_000)
    out = folder / "out"
    p = _start(spec, "--out", out, "--max-concurrent", 1, cwd=folder)
    seen, sockets, names = {}, set(), {}
    try:
        t0, evaluated = time.time(), None
        while p.poll() is None and time.time() - t0 < 240 and (evaluated is None or time.time() - evaluated < 2):
            seen.update(_tree(p.pid))
            for proc in _alive(seen.values()):
                with contextlib.suppress(psutil.Error):
                    cmd = proc.cmdline()           # the program's own name first, wherever it is installed
                    names[proc.pid] = " ".join([Path(cmd[0]).name, *cmd[1:]] if cmd else [proc.name()])[:80]
                    for c in proc.net_connections(kind="inet"):
                        sockets.add((proc.pid, c.status, c.laddr, c.raddr or None))
            if evaluated is None and glob.glob(str(out / "runs/*/eval/evaluations.npz")):
                evaluated = time.time()
            time.sleep(0.1)
        workers = [q for q in _alive(seen.values()) if "ImplicitFunc" in " ".join(q.cmdline())]
        running = p.poll() is None
        evaluated_to = int(_evaluations(out / "runs" / f"sac_{ENV}_s1")[-1:].sum())
        if running:
            (os.killpg if to_group else os.kill)(p.pid, sig)
        stdout, stderr = _finish(p, folder, 120)
        left = [_describe(q) for q in _alive(seen.values())]
    finally:
        _stop(seen.values())
    assert running and workers, f"a trial was training when the signal came: {stderr[-3000:]}"
    study = json.loads((out / "study.json").read_text()) if (out / "study.json").exists() else None
    return {"returncode": p.returncode, "stdout": stdout, "stderr": stderr, "workers_left": _alive(workers),
            "left": left, "study": study, "sockets": sockets, "names": names, "out": out,
            "evaluated_to": evaluated_to}


def _check_stopped(result: dict, sig: int, code: int) -> None:
    assert result["returncode"] == code, result["stderr"][-3000:]
    assert result["workers_left"] == [], "the trials were stopped"
    assert result["left"] == [], "nothing of the sweep is left"
    study = result["study"]
    assert study is not None, "the study is written"
    assert study["complete"] is False and study["interrupted_by"] == sig.name
    assert study["interrupted_trials"] == [f"sac_{ENV}_s1", f"sac_{ENV}_s2"] and study["failed_trials"] == {}
    assert f"stopped by {sig.name}" in result["stdout"]
    # the running trial saved its model and a checkpoint at the step it had reached (before: it
    # was killed with the driver's Ray, losing every step since its last checkpoint: here, all)
    run = result["out"] / "runs" / f"sac_{ENV}_s1"
    assert f"{sig.name}: stopping the trials: each saves" in result["stderr"], result["stderr"][-3000:]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["interrupted"] == sig.name
    steps = summary["timesteps"]
    assert 20 <= result["evaluated_to"] <= steps < 10_000, (result["evaluated_to"], steps)
    assert _checkpoint_steps(run) == [steps] and (run / "model.zip").is_file()
    assert (run / "checkpoints" / f"model_replay_buffer_{steps}_steps.pkl").is_file()
    assert not (result["out"] / "runs" / f"sac_{ENV}_s2").exists(), "the trial not started yet did not start"
    assert not (result["out"] / ".stop").exists()


@pytest.fixture(scope="module")
def sigterm_sweep(tmp_path_factory):
    return _signalled_sweep(tmp_path_factory.mktemp("sigterm"), signal.SIGTERM, to_group=False)


def test_sigint_of_ctrl_c_stops_the_trials_writes_an_incomplete_study_and_exits_130(tmp_path):
    """Before: exit 0 (Tune took the Ctrl-C), the study not marked incomplete."""
    _check_stopped(_signalled_sweep(tmp_path, signal.SIGINT, to_group=True), signal.SIGINT, 130)


def test_sigterm_stops_the_trials_writes_an_incomplete_study_and_exits_143(sigterm_sweep):
    """Before: Ray's SIGTERM handler ended the driver at once: no study written."""
    _check_stopped(sigterm_sweep, signal.SIGTERM, 143)


def test_every_socket_of_an_embedded_sweep_is_on_loopback(sigterm_sweep):
    """Before: the GCS, the raylet, the driver and the workers listened on every interface
    (``*:PORT``), the runtime-env agent on the machine's interface address, and they talked
    to each other over it. (The dashboard agent of this install, Ray's minimal one, listens
    on nothing; the dashboard itself is off.)"""
    sockets, names = sigterm_sweep["sockets"], sigterm_sweep["names"]
    listening = {names.get(pid, pid) for pid, status, laddr, raddr in sockets if status == psutil.CONN_LISTEN}
    for component in ("gcs_server", "raylet", "arm6r_gym.apps.cli", "ray::RuntimeEnvAgent", "ray::ImplicitFunc"):
        assert any(component in str(n) for n in listening), f"{component} listens (the check sees it): {listening}"
    outside = sorted(f"{names.get(pid, pid)}: {status} {laddr.ip}:{laddr.port} -> {raddr}"
                     for pid, status, laddr, raddr in sockets
                     if laddr.ip not in LOOPBACK or (raddr is not None and raddr.ip not in LOOPBACK))
    assert outside == [], "\n".join(outside)


# ------------------------------------------------------------------- a sweep with no evaluation

def test_a_spec_whose_trials_could_never_evaluate_is_refused_before_ray_starts(tmp_path):
    """Before: the trials ran to the end without an evaluation and the study said
    ``complete: true`` with no success figure at all."""
    spec = _spec(tmp_path, hp={**TINY_HP, "eval_freq": 100})
    r = _sweep(spec, "--out", tmp_path / "out", cwd=tmp_path)
    assert r.returncode == 2, r.stderr[-2000:]
    line = r.stderr.strip().splitlines()[-1]
    assert "eval_freq 100 is above timesteps 60" in line and f"configuration sac_{ENV}" in line, line
    assert not (tmp_path / "out").exists()


def test_a_study_whose_finished_trials_made_no_evaluation_says_so(tmp_path, capsys):
    """Before: ``complete: true``, an empty success column and an empty figure (a budget in
    minutes can end a trial before its first evaluation)."""
    from arm6r_gym.agents.study import aggregate, format_study
    from arm6r_gym.agents.sweep_spec import load_spec
    from arm6r_gym.apps import cli

    spec = load_spec(_spec(tmp_path, seeds=[1]))
    out = tmp_path / "out"
    run = out / "runs" / f"sac_{ENV}_s1"
    run.mkdir(parents=True)
    (run / "summary.json").write_text(json.dumps({"timesteps": 60, "wall_time_s": 1.0}))
    study = aggregate(out, spec)
    assert study["complete"] is False and study["unevaluated_trials"] == [f"sac_{ENV}_s1"]
    assert study["failed_trials"] == {} and study["interrupted_trials"] == []
    assert study["configurations"][0]["final_success_mean"] is None
    assert f"No evaluation: sac_{ENV}_s1 finished without one" in format_study(study)
    (out / "study.json").write_text(json.dumps(study))
    assert cli.main(["plot", "curves", "--study", str(out), "--out", str(tmp_path / "c.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "no finished run of the study has an evaluation" in err, err
    assert not (tmp_path / "c.png").exists()

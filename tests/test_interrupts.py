"""Ctrl-C and SIGTERM from a command's first moment (arm6r_gym/interrupts.py): while JAX,
torch or Minari import, inside a library that swallows the KeyboardInterrupt, during train's
planner demonstrations, and asked for from another thread (a sweep's trial). Each stops with
the command's one line and 130 or 143, writes nothing as if complete, and never prints a
traceback or "Exception ignored".

Commands run as subprocesses in their own session and get the signal by their PID, once a
marker shows they are where the test wants them (a native library mapped, a file written):
no fixed sleeps before a signal."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/PID/maps")

CLI = [sys.executable, "-m", "arm6r_gym.apps.cli"]
ROOT = Path(__file__).resolve().parents[1]
TINY = ["learning_starts=12", "eval_freq=20", "eval_episodes=1", "buffer_size=1000", "batch_size=16",
        "policy_kwargs={net_arch: [16]}"]


def _start(cmd: list[str], cwd: Path, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env)


def _wait_until(ready, proc: subprocess.Popen, what: str, timeout: float = 240.0) -> None:
    t0 = time.monotonic()
    while not ready():
        if proc.poll() is not None:
            pytest.fail(f"the process ended (rc {proc.returncode}) before {what}: {proc.stderr.read()[-3000:]}")
        if time.monotonic() - t0 > timeout:
            proc.kill()
            proc.communicate()
            pytest.fail(f"no {what} in {timeout} s")
        time.sleep(0.02)


def _maps(proc: subprocess.Popen, library: str):
    """Whether the process has mapped a native library whose path holds ``library`` (the
    import that loads it is running, or has just run)."""
    def ready() -> bool:
        try:
            return library in Path(f"/proc/{proc.pid}/maps").read_text()
        except OSError:
            return False
    return ready


def _stop(proc: subprocess.Popen, sig: int) -> tuple[int, str, str]:
    proc.send_signal(sig)                        # its PID only
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"the process went on for 120 s after signal {sig}: {err[-3000:]}")
    return proc.returncode, out, err


def _one_line(err: str) -> str:
    assert "Traceback" not in err and "Exception ignored" not in err, err
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1, err
    return lines[0]


# ------------------------------------------------------------------ while the libraries import

@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_dataset_stopped_while_jax_imports_exits_with_its_line_and_writes_nothing(tmp_path, sig):
    """Before: SIGINT then was swallowed by JAX's gc callback (the whole dataset written, exit
    0) or a raw traceback; SIGTERM killed it outright."""
    pytest.importorskip("minari")
    root = tmp_path / "datasets"
    proc = _start([*CLI, "dataset", "--episodes", "2", "--ref-episodes", "1", "--out", str(root), "--no-progress"],
                  tmp_path)
    _wait_until(_maps(proc, "jaxlib"), proc, "JAX loading")
    rc, out, err = _stop(proc, sig)
    assert rc == 128 + sig, err
    assert _one_line(err) == (f"arm6r dataset: interrupted by {sig.name} after 0 of 2 episodes; no dataset was "
                              "written")
    assert out == ""
    assert not list(root.rglob("arm6r_dataset.json")) and not list(root.rglob("*.tmp")), "nothing written"


def test_eval_stopped_while_torch_loads_the_model_exits_with_its_line(tmp_path):
    """Before: a raw KeyboardInterrupt traceback from inside torch's import."""
    pytest.importorskip("torch")
    proc = _start([*CLI, "eval", "--env", "Arm6RBallGraspViaPointDense-v0", "--policy",
                   str(ROOT / "models" / "sac_viapoint_dense.zip"), "--episodes", "3", "--no-progress"], tmp_path)
    _wait_until(_maps(proc, "libtorch"), proc, "torch loading")
    rc, out, err = _stop(proc, signal.SIGINT)
    assert rc == 130, err
    assert _one_line(err) == "arm6r eval: interrupted by SIGINT before the first episode ended; nothing to report"
    assert "success rate" not in out


_SLOW_IMPORT = '''
import os, pathlib, time
folder = pathlib.Path(os.environ["ARM6R_TEST_DIR"])
(folder / "import-started").write_text("")
t0 = time.monotonic()
while not (folder / "release").exists() and time.monotonic() - t0 < 60:
    time.sleep(0.01)
(folder / "import-finished").write_text("")
'''

_HARNESS = '''
import gc, os, signal, sys
sys.path.insert(0, os.environ["ARM6R_TEST_DIR"])
from arm6r_gym.agents import dataset
from arm6r_gym.apps.cli import main

real = dataset.import_minari


def patched(recording=False):
    if os.environ.get("ARM6R_TEST_SLOW_IMPORT"):
        import slow_import  # noqa: F401   a library whose import takes a while
    if os.environ.get("ARM6R_TEST_SWALLOW"):
        fired = []

        def callback(phase, info):             # Python code the garbage collector runs, as JAX's
            if not fired:
                fired.append(1)
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):          # the handler runs here; gc drops its exception
                    pass

        gc.callbacks.append(callback)
        gc.collect()
        gc.callbacks.remove(callback)
    return real(recording)


dataset.import_minari = patched
sys.exit(main(sys.argv[1:]))
'''


def _harness(tmp_path: Path, **env) -> tuple[list[str], dict]:
    (tmp_path / "slow_import.py").write_text(_SLOW_IMPORT)
    cmd = [sys.executable, "-c", _HARNESS, "dataset", "--episodes", "1", "--ref-episodes", "1", "--out",
           str(tmp_path / "datasets"), "--no-progress"]
    return cmd, {**os.environ, "ARM6R_TEST_DIR": str(tmp_path), **env}


def test_a_signal_during_an_import_is_raised_once_the_import_has_returned(tmp_path):
    """Before: KeyboardInterrupt inside the import (a traceback, the module half-imported)."""
    pytest.importorskip("minari")
    cmd, env = _harness(tmp_path, ARM6R_TEST_SLOW_IMPORT="1")
    proc = _start(cmd, tmp_path, env)
    _wait_until((tmp_path / "import-started").exists, proc, "the slow import")
    proc.send_signal(signal.SIGINT)
    time.sleep(0.3)                              # the import is still running: the signal waits for it
    assert proc.poll() is None and not (tmp_path / "import-finished").exists()
    (tmp_path / "release").write_text("")
    try:
        _, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail(f"the process went on for 120 s after the import: {proc.communicate()[1][-3000:]}")
    rc = proc.returncode
    assert rc == 130, err
    assert (tmp_path / "import-finished").exists(), "the import ran to its end"
    assert _one_line(err) == "arm6r dataset: interrupted by SIGINT after 0 of 1 episodes; no dataset was written"
    assert not list((tmp_path / "datasets").rglob("arm6r_dataset.json"))


def test_a_keyboard_interrupt_a_library_swallows_still_stops_the_command(tmp_path):
    """Before: gc printed "Exception ignored in: <function callback ...> KeyboardInterrupt"
    and dropped it; the dataset was recorded and written, exit 0."""
    pytest.importorskip("minari")
    cmd, env = _harness(tmp_path, ARM6R_TEST_SWALLOW="1")
    r = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 130, r.stderr
    assert _one_line(r.stderr) == ("arm6r dataset: interrupted by SIGINT after 0 of 1 episodes; no dataset was "
                                   "written")
    assert not list((tmp_path / "datasets").rglob("arm6r_dataset.json")), "no dataset written as if complete"


# ------------------------------------------------------------------ train's demonstrations

def test_train_stopped_during_its_planner_demonstrations_says_so_and_leaves_no_run_folder(tmp_path):
    """Before: "arm6r train: interrupted by SIGINT after 3 of 50 episodes; no dataset was
    written" (the user asked for a training), the empty run folder left behind, and now and
    then the interrupt swallowed by JAX's gc callback."""
    pytest.importorskip("minari")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    run = tmp_path / "run"
    proc = _start([*CLI, "train", "--out", str(run), "--timesteps", "60", "--hp", *TINY, "demos=50", "--no-progress",
                   "--log-every", "0"], tmp_path, {**os.environ, "TMPDIR": str(tmp)})
    # the demonstrations' recording has begun: its temporary dataset's staging folder exists
    _wait_until(lambda: bool(list(tmp.glob("arm6r-demos-*/arm6r/*/.demos-v0.*.tmp"))), proc, "the recording")
    rc, _, err = _stop(proc, signal.SIGINT)
    assert rc == 130, err
    assert _one_line(err) == ("arm6r train: interrupted by SIGINT while recording the planner's demonstrations "
                              "(demos: 50), before training started; nothing to save; run the same command again")
    assert not run.exists(), "the run folder this call made is gone: the same command starts the run"
    assert not list(tmp.glob("arm6r-demos-*")), "the demonstrations' temporary dataset is removed"


# ------------------------------------------------------------------ a stop asked for from another thread

def test_a_stop_requested_from_another_thread_saves_a_training_at_its_current_step(tmp_path):
    """What a sweep's trial gets (it trains in a thread a signal never reaches): the stop
    reaches train(), which saves its model and a checkpoint where it is and says so."""
    from arm6r_gym import interrupts
    from arm6r_gym.agents.evaluate import Interrupted
    from arm6r_gym.agents.train import TrainArgs, train

    run = tmp_path / "run"
    result = {}

    def trial():
        with interrupts.scope():
            try:
                train(TrainArgs(env="Arm6RBallGraspViaPoint-v0", algo="sac", out=str(run), timesteps=100_000,
                                hp=[*TINY, "demos=0"], progress=False, checkpoint_freq=100_000, log_every=0),
                      argv=["arm6r", "train"])
            except Interrupted as stop:
                result["stop"] = stop

    thread = threading.Thread(target=trial)
    thread.start()
    t0 = time.monotonic()
    while not (run / "eval" / "evaluations.npz").exists() and thread.is_alive() and time.monotonic() - t0 < 240:
        time.sleep(0.02)
    interrupts.request(signal.SIGTERM)
    thread.join(120)
    assert not thread.is_alive() and "stop" in result, "the training stopped"
    stop = result["stop"]
    assert stop.exit_code == 143 and str(stop).startswith("interrupted by SIGTERM at ")
    steps = json.loads((run / "summary.json").read_text())["timesteps"]
    assert steps >= 20, "past its first evaluation"
    assert (run / "checkpoints" / f"model_{steps}_steps.zip").is_file(), "a checkpoint at its current step"
    assert json.loads((run / "summary.json").read_text())["interrupted"] == "SIGTERM"


def test_a_stop_block_adopts_a_signal_that_arrived_before_it_and_hands_its_own_outwards():
    from arm6r_gym import interrupts
    from arm6r_gym.agents.evaluate import SignalStop

    with interrupts.scope():
        interrupts.note(signal.SIGTERM)          # arrived while the command started (or was swallowed)
        with SignalStop(mode="raise") as stop:
            assert stop.signum == signal.SIGTERM
            with pytest.raises(KeyboardInterrupt):
                stop.check()
    with interrupts.scope():
        assert interrupts.arrived() is None, "a new scope starts with no record"
        with SignalStop(mode="hold") as outer:
            with SignalStop(mode="flag") as inner:
                inner.request(signal.SIGINT)
            assert outer.signum == signal.SIGINT, "the inner block's signal is the outer one's too"

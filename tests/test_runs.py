"""Runs that survive people and schedulers: one writer per run folder and output file,
SIGINT/SIGTERM saving what was done, resumes that neither keep nor redo logs twice, one
command for the first call and every requeue, and one-line refusals of bad values. One test
per case, named after it; commands run for real (subprocesses where signals or locks need a
second process) on tiny budgets."""

from __future__ import annotations

import csv
import json
import os
import shlex
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from arm6r_gym.agents.train import TrainArgs, train
from arm6r_gym.apps import cli

TINY = ["learning_starts=12", "eval_freq=20", "eval_episodes=1", "buffer_size=1000", "batch_size=16",
        "policy_kwargs={net_arch: [16]}", "demos=0"]
CLI = [sys.executable, "-m", "arm6r_gym.apps.cli"]
pytestmark = pytest.mark.filterwarnings("ignore:The last trajectory in the replay buffer will be truncated")


def _train_cmd(out: Path, *extra: str, timesteps: int = 60) -> list[str]:
    return [*CLI, "train", "--out", str(out), "--timesteps", str(timesteps), "--hp", *TINY, "--no-progress",
            "--log-every", "0", *extra]


def _start(cmd: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    t0 = time.time()
    while not path.exists():
        if proc.poll() is not None:
            pytest.fail(f"the process ended (rc {proc.returncode}) before {path.name} appeared: "
                        f"{proc.stderr.read()[-2000:]}")
        if time.time() - t0 > timeout:
            proc.kill()
            pytest.fail(f"{path} did not appear in {timeout} s")
        time.sleep(0.05)


def _stop(proc: subprocess.Popen, sig: int) -> tuple[int, str, str]:
    proc.send_signal(sig)                          # its PID only, never the group
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:              # it ignored the signal: fail, leaving nothing running
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"the process went on for 60 s after signal {sig}: {err[-2000:]}")
    return proc.returncode, out, err


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    return err


def _eval_steps(run: Path) -> list[int]:
    with np.load(run / "eval" / "evaluations.npz") as d:
        return d["timesteps"].tolist()


def _resume_and_check_the_total(run: Path, err: str, total: int, cwd: Path) -> None:
    """The line the trainer printed names the command that resumes it: run it to the total."""
    last = err.strip().splitlines()[-1]
    command = shlex.split(last.split("resume with ", 1)[1])
    assert command[:2] == ["arm6r", "train"] and command[-1] == "--resume", last
    r = subprocess.run([*CLI, *command[1:]], cwd=cwd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["timesteps"] == total and summary["resumes"] == 1 and "interrupted" not in summary
    steps = _eval_steps(run)
    assert steps == sorted(set(steps)), f"each evaluation once: {steps}"


# ------------------------------------------------------------------------ 1. one writer

def test_two_trainings_into_one_out_the_second_exits_2_naming_the_pid(tmp_path):
    run = tmp_path / "shared_run"
    first = _start(_train_cmd(run, "--seed", "1", "--hp", "gamma=0.95", timesteps=100_000), tmp_path)
    _wait_for(run / "config.yml", first)
    for extra in ([], ["--force"]):
        second = subprocess.run(_train_cmd(run, "--seed", "2", "--hp", "gamma=0.5", *extra), cwd=tmp_path,
                                capture_output=True, text=True, timeout=120)
        assert second.returncode == 2, second.stderr
        last = second.stderr.strip().splitlines()[-1]
        assert f"in use by process {first.pid}" in last and "shared_run" in last, last
    rc, _, _ = _stop(first, signal.SIGTERM)
    assert rc == 143
    assert yaml.safe_load((run / "args.yml").read_text())["seed"] == 1
    assert yaml.safe_load((run / "config.yml").read_text())["gamma"] == 0.95
    with zipfile.ZipFile(run / "model.zip") as z:
        data = json.loads(z.read("data"))
    assert data["gamma"] == 0.95 and data["seed"] == 1, "the model is the first trainer's"
    rows = list(csv.reader((run / "progress.csv").read_text().splitlines()))
    assert all(len(row) == len(rows[0]) for row in rows), "no interleaved half-lines"
    assert not (tmp_path / ".shared_run.lock").exists(), "the lock goes when its holder ends"


def test_two_evals_into_one_json_the_second_exits_2_naming_the_pid(tmp_path):
    out = tmp_path / "same.json"
    cmd = [*CLI, "eval", "--episodes", "10000000", "--json", str(out), "--no-progress"]
    first = _start(cmd, tmp_path)
    _wait_for(tmp_path / ".same.json.lock", first)
    second = subprocess.run([*CLI, "eval", "--episodes", "1", "--seed", "5", "--json", str(out), "--no-progress"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert second.returncode == 2 and f"in use by process {first.pid}" in second.stderr, second.stderr
    assert not out.exists(), "the second wrote nothing"
    rc, _, _ = _stop(first, signal.SIGTERM)
    assert rc == 143
    assert json.loads(out.read_text())["seed"] == 1000, "the file is the first evaluation's"


def test_a_stale_lock_of_a_dead_pid_is_taken_over_with_a_note(tmp_path, capsys):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "r.json"
    (tmp_path / ".r.json.lock").write_text(f"{dead.pid}\n{os.uname().nodename}\narm6r eval --json r.json\n")
    assert cli.main(["eval", "--episodes", "1", "--json", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert f"stale lock {tmp_path / '.r.json.lock'} of process {dead.pid} (no longer running)" in err, err
    assert json.loads(out.read_text())["episodes"] == 1
    assert not (tmp_path / ".r.json.lock").exists()


# --------------------------------------------------------------- 2. signals save the run

def test_sigint_before_the_first_checkpoint_saves_the_model_and_resume_continues_to_the_total(tmp_path):
    run = tmp_path / "run"                       # the default --checkpoint-freq: 10,000 steps
    proc = _start(_train_cmd(run), tmp_path)
    _wait_for(run / "eval" / "evaluations.npz", proc)
    rc, _, err = _stop(proc, signal.SIGINT)
    assert rc == 130 and "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("arm6r train: interrupted by SIGINT at ") and " --resume" in last, err
    steps = int(last.split(" at ")[1].split()[0])
    assert 20 <= steps < 60
    assert (run / "model.zip").is_file()
    assert (run / "checkpoints" / f"model_{steps}_steps.zip").is_file()
    assert (run / "checkpoints" / f"model_replay_buffer_{steps}_steps.pkl").is_file()
    assert json.loads((run / "summary.json").read_text())["interrupted"] == "SIGINT"
    _resume_and_check_the_total(run, err, 60, tmp_path)


def test_sigterm_after_a_checkpoint_saves_model_zip_checkpoint_and_buffer_and_exits_143(tmp_path):
    run = tmp_path / "run"
    proc = _start(_train_cmd(run, "--checkpoint-freq", "20"), tmp_path)
    _wait_for(run / "checkpoints" / "model_20_steps.zip", proc)
    rc, _, err = _stop(proc, signal.SIGTERM)
    assert rc == 143 and "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("arm6r train: interrupted by SIGTERM at "), err
    steps = int(last.split(" at ")[1].split()[0])
    assert (run / "model.zip").is_file()
    with zipfile.ZipFile(run / "model.zip") as z:
        assert json.loads(z.read("data"))["num_timesteps"] == steps
    assert (run / "checkpoints" / f"model_{steps}_steps.zip").is_file()
    assert (run / "checkpoints" / f"model_replay_buffer_{steps}_steps.pkl").is_file()
    _resume_and_check_the_total(run, err, 60, tmp_path)


# ------------------------------------------------------------- 3. resume cuts the logs

def _progress_eval_steps(run: Path) -> list[int]:
    rows = list(csv.DictReader((run / "progress.csv").read_text().splitlines()))
    return [int(float(r["time/total_timesteps"])) for r in rows if r.get("eval/mean_reward")]


def test_resume_after_a_kill_cuts_the_logs_back_to_the_checkpoint_and_counts_resumes(tmp_path):
    run = tmp_path / "run"
    args = dict(env="Arm6RBallGraspViaPoint-v0", algo="sac", out=str(run), progress=False, checkpoint_freq=20,
                log_every=0)
    train(TrainArgs(timesteps=40, hp=[*TINY, "eval_freq=10"], **args), argv=["arm6r", "train"])
    # what a kill while the checkpoint at 40 was written leaves (before atomic writes, a damaged
    # zip; now no zip): the checkpoint at 20, the logs up to 40, no final model or summary
    for name in ("checkpoints/model_40_steps.zip", "checkpoints/model_replay_buffer_40_steps.pkl", "model.zip",
                 "summary.json"):
        (run / name).unlink(missing_ok=True)
    assert _eval_steps(run) == [10, 20, 30, 40]
    train(TrainArgs(timesteps=60, resume=True, **args), argv=["arm6r", "train", "--resume"])
    assert _eval_steps(run) == [10, 20, 30, 40, 50, 60], "the evaluations at 30 and 40 are kept once, not twice"
    assert _progress_eval_steps(run) == [10, 20, 30, 40, 50, 60]
    steps = [int(float(r["time/total_timesteps"])) for r in csv.DictReader(
        (run / "progress.csv").read_text().splitlines()) if r["time/total_timesteps"]]
    assert steps == sorted(steps)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["timesteps"] == 60 and summary["resumes"] == 1


# -------------------------------------------------- 4. an unchanged command resumes

def _cli_train(run: Path, *extra: str, timesteps: int = 40) -> list[str]:
    return ["train", "--out", str(run), "--timesteps", str(timesteps), "--checkpoint-freq", "20", "--seed", "1",
            "--hp", *TINY, "gamma=0.95", "--no-progress", "--log-every", "0", *extra]


def test_resume_accepts_the_unchanged_command_and_refuses_a_changed_value_naming_both(tmp_path, capsys):
    run = tmp_path / "run"
    assert cli.main(_cli_train(run)) == 0
    assert cli.main(_cli_train(run, "--resume", timesteps=60)) == 0, capsys.readouterr().err
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 60
    capsys.readouterr()
    for extra, key, recorded, given in (
            (["--interpolation", "cubic"], "--interpolation", "'quintic'", "'cubic'"),
            (["--seed", "77"], "--seed", "1", "77"),
            (["--n-envs", "2"], "--n-envs", "1", "2"),
            (["--config", "/nonexistent.yml"], "--config", "None", "'/nonexistent.yml'"),
            (["--hp", "gamma=0.5"], "--hp gamma", "0.95", "0.5"),
            (["--env", "Arm6RBallGraspEEDelta-v0"], "--env", "'Arm6RBallGraspViaPoint-v0'",
             "'Arm6RBallGraspEEDelta-v0'")):
        assert cli.main(["train", "--out", str(run), "--resume", "--timesteps", "80", "--no-progress", *extra]) == 2
        err = _one_line_error(capsys)
        assert key in err and recorded in err and given in err, err
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 60, "nothing ran"


def test_resume_or_start_starts_then_resumes_with_the_same_command(tmp_path, capsys):
    run = tmp_path / "run"
    command = _cli_train(run, "--resume-or-start")
    assert cli.main(command) == 0
    assert json.loads((run / "summary.json").read_text())["resumes"] == 0
    assert cli.main(command) == 0                  # the requeue: the same command resumes
    assert "resuming" in capsys.readouterr().err
    assert json.loads((run / "summary.json").read_text())["resumes"] == 1
    assert len((run / "command.txt").read_text().splitlines()) == 2
    # killed before its first checkpoint: nothing to resume, so the same command starts again
    for f in (run / "checkpoints").iterdir():
        f.unlink()
    assert cli.main(command) == 0
    assert len((run / "command.txt").read_text().splitlines()) == 1
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 40


# ------------------------------------------------------------- 7. values and reports

@pytest.mark.parametrize("minutes", ["0", "-1", "nan", "inf"])
def test_max_minutes_must_be_a_positive_finite_number(tmp_path, capsys, minutes):
    run = tmp_path / "run"
    assert cli.main(["train", "--out", str(run), "--timesteps", "10", "--hp", *TINY, "--no-progress",
                     "--max-minutes", minutes]) == 2
    assert "--max-minutes must be a positive finite number" in _one_line_error(capsys)
    assert not run.exists()


@pytest.mark.parametrize("seed", ["-5", str(2**32)])
def test_seeds_have_one_range_everywhere(tmp_path, capsys, seed):
    for command in (["train", "--out", str(tmp_path / "run"), "--timesteps", "10", "--hp", *TINY],
                    ["eval", "--episodes", "1"], ["plot", "trajectory", "--out", str(tmp_path / "t.png")],
                    ["demo", "--out", str(tmp_path / "d.gif")], ["compare-planners", "--n", "1"]):
        assert cli.main([*command, "--seed", seed]) == 2, command
        err = _one_line_error(capsys)
        assert f"--seed must be in [0, 4294967295] (0 to 2**32 - 1), got {seed}" in err, err
    assert cli.main(["eval", "--episodes", "1", "--seed", str(2**32 - 1), "--no-progress"]) == 0


def test_bench_n_must_be_a_positive_integer(capsys):
    assert cli.main(["bench", "--n", "0"]) == 2
    assert "--n must be a positive integer, got 0" in _one_line_error(capsys)


def test_eval_video_on_a_full_disk_prints_the_results_then_one_line(tmp_path):
    # a file size limit fails a write as a full disk does (EFBIG instead of ENOSPC): the JSON
    # (about 1 kB) fits, the GIF does not
    code = ("import resource, sys\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (8000, 8000))\n"
            "from arm6r_gym.apps.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    r = subprocess.run([sys.executable, "-c", code, "eval", "--episodes", "2", "--video", str(tmp_path / "v.gif"),
                        "--json", str(tmp_path / "r.json"), "--no-progress"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "success rate" in r.stdout, "the results are printed"
    err = r.stderr.strip()
    assert "\n" not in err and "Traceback" not in err, err
    assert "v.gif: cannot write the video (File too large)" in err
    assert json.loads((tmp_path / "r.json").read_text())["episodes"] == 2
    assert not (tmp_path / "v.gif").exists() and [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_eval_sigint_prints_the_partial_table_and_exits_130(tmp_path):
    out = tmp_path / "r.json"
    proc = _start([*CLI, "eval", "--episodes", "10000000", "--json", str(out), "--no-progress"], tmp_path)
    t0 = time.time()                               # the lock appears once the policy is loaded
    while not (tmp_path / ".r.json.lock").exists() and time.time() - t0 < 30:
        time.sleep(0.05)
    time.sleep(1.0)
    rc, stdout, err = _stop(proc, signal.SIGINT)
    assert rc == 130 and "Traceback" not in err, err
    assert "of 10000000 (interrupted by SIGINT)" in stdout and "success rate" in stdout
    assert err.strip().splitlines()[-1].startswith("arm6r eval: interrupted by SIGINT after ")
    report = json.loads(out.read_text())
    assert report["interrupted"] == "SIGINT" and report["episodes_requested"] == 10_000_000
    assert 0 < report["episodes"] < 10_000_000


def test_eval_refuses_a_model_trained_on_another_env_unless_allowed(tmp_path, capsys):
    run = tmp_path / "run"
    train(TrainArgs(env="Arm6RBallGraspViaPoint-v0", algo="sac", out=str(run), timesteps=20, hp=TINY,
                    progress=False, checkpoint_freq=20, log_every=0), argv=["arm6r", "train"])
    with zipfile.ZipFile(run / "model.zip") as z:
        assert json.loads(z.read("data"))["env_id"] == "Arm6RBallGraspViaPoint-v0", "the zip records its env"
    base = ["eval", "--env", "Arm6RBallGraspEEDelta-v0", "--policy", str(run / "model.zip"), "--episodes", "1",
            "--no-progress"]
    capsys.readouterr()
    assert cli.main(base) == 2
    err = _one_line_error(capsys)
    assert "trained on Arm6RBallGraspViaPoint-v0, not Arm6RBallGraspEEDelta-v0" in err and \
        "--allow-env-mismatch" in err, err
    assert cli.main([*base, "--allow-env-mismatch"]) == 0
    assert cli.main(["eval", "--policy", str(run / "model.zip"), "--episodes", "1", "--no-progress"]) == 0


def test_eval_json_records_seed_interpolation_and_env_kwargs(tmp_path):
    out = tmp_path / "r.json"
    kwargs = "{action_mode_kwargs: {unreachable: stay}}"
    assert cli.main(["eval", "--episodes", "1", "--seed", "7", "--interpolation", "cubic", "--env-kwargs", kwargs,
                     "--json", str(out), "--no-progress"]) == 0
    report = json.loads(out.read_text())
    assert report["seed"] == 7 and report["interpolation"] == "cubic"
    assert report["env_kwargs"] == {"action_mode_kwargs": {"unreachable": "stay"}}


def test_env_kwargs_contradicting_an_explicit_flag_is_refused_naming_both(tmp_path, capsys):
    base = ["eval", "--episodes", "1", "--no-progress"]
    assert cli.main([*base, "--interpolation", "cubic", "--env-kwargs", "{interpolation: quintic}"]) == 2
    err = _one_line_error(capsys)
    assert "--env-kwargs interpolation 'quintic' contradicts --interpolation 'cubic'" in err, err
    assert cli.main([*base, "--video", str(tmp_path / "v.gif"), "--env-kwargs", "{render_mode: human}"]) == 2
    assert "render_mode 'human' contradicts --video" in _one_line_error(capsys)
    assert cli.main(["train", "--out", str(tmp_path / "run"), "--timesteps", "10", "--interpolation", "cubic",
                     "--hp", *TINY, "env_kwargs={interpolation: quintic}", "--no-progress"]) == 2
    assert "env_kwargs interpolation 'quintic' (from --hp or the config) contradicts --interpolation 'cubic'" \
        in _one_line_error(capsys)
    assert not (tmp_path / "run").exists()
    # without the flag, env_kwargs names the interpolation, and the report says which ran
    out = tmp_path / "r.json"
    assert cli.main([*base, "--env-kwargs", "{interpolation: cubic}", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["interpolation"] == "cubic"


def test_the_lock_api_names_the_holder_and_releases_at_exit(tmp_path):
    from arm6r_gym.files import PathLocked, hold_lock

    target = tmp_path / "out.json"
    with hold_lock(target) as lock:
        assert lock.read_text().splitlines()[0] == str(os.getpid())
        r = subprocess.run([sys.executable, "-c", "from arm6r_gym.files import hold_lock\n"
                            f"with hold_lock({str(target)!r}): pass"], capture_output=True, text=True)
        assert r.returncode != 0 and f"in use by process {os.getpid()}" in r.stderr
        with pytest.raises(PathLocked):
            with hold_lock(target):
                pass
    assert not lock.exists()
    # a holder killed outright (no cleanup) leaves a file but no flock: taken over
    r = subprocess.run([sys.executable, "-c", "import os\nfrom arm6r_gym.files import hold_lock\n"
                        f"with hold_lock({str(target)!r}): os._exit(9)"])
    assert r.returncode == 9 and lock.exists()
    with hold_lock(target):
        pass


@pytest.mark.parametrize("command,name", [(["urdf", "--out"], "arm.urdf"),
                                          (["compare-planners", "--n", "1", "--no-progress", "--json"], "cmp.json")])
def test_an_output_locked_by_another_process_is_refused_naming_it(tmp_path, command, name):
    """urdf and compare-planners hold their output's lock as eval does: while another process
    holds it, the command exits 2 naming that process and writes nothing."""
    from arm6r_gym.files import hold_lock

    out = tmp_path / name
    with hold_lock(out):
        r = subprocess.run([*CLI, *command, str(out)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and f"in use by process {os.getpid()}" in r.stderr, r.stderr
    assert not out.exists()

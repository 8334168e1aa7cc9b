"""Nothing lost, nothing silently wrong: one regression test per known fault,
named after the case. Files are checked on disk, errors by their one line."""

from __future__ import annotations

import copy
import json
import pickle
import subprocess
import sys
import tracemalloc
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import arm6r_gym  # noqa: F401
from arm6r_gym import Arm6R, UnreachablePose
from arm6r_gym.agents.train import TrainArgs, train
from arm6r_gym.apps import cli
from arm6r_gym.envs.tasks.grasp import BallGraspTask
from arm6r_gym.files import atomic_path, atomic_write_text, remove_run_folder
from arm6r_gym.trajectory import MIN_SEGMENT, plan

TINY = ["learning_starts=12", "eval_freq=20", "eval_episodes=1", "buffer_size=1000", "batch_size=16",
        "policy_kwargs={net_arch: [16]}", "demos=0"]
pytestmark = pytest.mark.filterwarnings("ignore:The last trajectory in the replay buffer will be truncated")


def _train(run: Path, timesteps: int, resume: bool = False, **kw) -> Path:
    args = TrainArgs(env="Arm6RBallGraspViaPoint-v0", algo="sac", out=str(run), timesteps=timesteps,
                     hp=[] if resume else TINY, progress=False, checkpoint_freq=20, resume=resume,
                     log_every=0, **kw)
    return train(args, argv=["arm6r", "train", "--resume"] if resume else ["arm6r", "train"])


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    return err


# ------------------------------------------------------------------------- data loss

@pytest.mark.parametrize("where", [".", "..", "~", "/"])
def test_force_never_removes_the_current_folder_a_parent_home_or_root(tmp_path, monkeypatch, capsys, where):
    home = tmp_path / "home"
    cwd = home / "work"
    cwd.mkdir(parents=True)
    (cwd / "precious.txt").write_text("keep me")
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(cwd)
    out = {"~": str(home)}.get(where, where)
    assert cli.main(["train", "--out", out, "--force", "--timesteps", "10", "--no-progress"]) == 2
    assert "--force will not remove" in _one_line_error(capsys)
    assert (cwd / "precious.txt").read_text() == "keep me"


def test_force_removes_only_run_folders_it_made(tmp_path, capsys):
    foreign = tmp_path / "notes"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("x")
    assert cli.main(["train", "--out", str(foreign), "--force", "--timesteps", "10", "--no-progress"]) == 2
    assert "not a run folder" in _one_line_error(capsys) and (foreign / "thesis.tex").exists()
    # a run folder with something else in it is not removed either
    run = tmp_path / "run"
    for name in ("args.yml", "command.txt", "config.yml"):
        (run / name).parent.mkdir(exist_ok=True)
        (run / name).write_text("x")
    (run / "my_analysis.ipynb").write_text("x")
    with pytest.raises(ValueError, match="my_analysis.ipynb"):
        remove_run_folder(run)
    (run / "my_analysis.ipynb").unlink()
    remove_run_folder(run)
    assert not run.exists()
    # the other --force commands overwrite files, never folders
    (tmp_path / "fig.png").mkdir()
    assert cli.main(["plot", "trajectory", "--out", str(tmp_path / "fig.png"), "--force"]) == 2
    assert "is a folder" in _one_line_error(capsys)


def test_resume_trains_to_the_total_and_appends_every_log(tmp_path):
    run = tmp_path / "run"
    _train(run, 40)
    rows_before = (run / "progress.csv").read_text().splitlines()
    with np.load(run / "eval" / "evaluations.npz") as d:
        evals_before = d["timesteps"].tolist()
    args_before = (run / "args.yml").read_text()
    _train(run, 80, resume=True)
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 80, "--timesteps is the total"
    rows_after = (run / "progress.csv").read_text().splitlines()
    assert len(rows_after) > len(rows_before)
    assert rows_after[1:len(rows_before)] == rows_before[1:], "earlier rows kept"
    steps = [float(r.split(",")[rows_after[0].split(",").index("time/total_timesteps")])
             for r in rows_after[1:] if r.split(",")[rows_after[0].split(",").index("time/total_timesteps")]]
    assert steps == sorted(steps) and max(steps) >= 60
    with np.load(run / "eval" / "evaluations.npz") as d:
        assert d["timesteps"].tolist()[:len(evals_before)] == evals_before
        assert d["timesteps"].tolist() == [20, 40, 60, 80]
    assert (run / "args.yml").read_text() == args_before
    assert len((run / "command.txt").read_text().splitlines()) == 2
    assert len(yaml.safe_load((run / "resumes.yml").read_text())) == 1


def test_resume_keeps_the_best_model_found_before(tmp_path):
    run = tmp_path / "run"
    _train(run, 40)
    # make the earlier best unbeatable (sparse rewards are <= 0): the resume must keep its model
    path = run / "eval" / "evaluations.npz"
    with np.load(path) as d:
        data = dict(d)
    data["results"] = data["results"] * 0 + 1.0
    np.savez(path, **data)
    best = (run / "best_model.zip").read_bytes()
    _train(run, 80, resume=True)
    assert (run / "best_model.zip").read_bytes() == best


def test_resume_refuses_a_missing_buffer_unless_allowed(tmp_path, capsys):
    run = tmp_path / "run"
    _train(run, 40)
    for buffer in (run / "checkpoints").glob("*.pkl"):
        buffer.unlink()
    with pytest.raises(FileNotFoundError, match="allow-empty-buffer"):
        _train(run, 60, resume=True)
    _train(run, 60, resume=True, allow_empty_buffer=True)
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 60


def test_resume_refuses_empty_checkpoints(tmp_path, capsys):
    run = tmp_path / "run"
    _train(run, 40)
    for f in (run / "checkpoints").iterdir():
        f.unlink()
    assert cli.main(["train", "--env", "Arm6RBallGraspViaPoint-v0", "--out", str(run), "--resume",
                     "--timesteps", "60", "--no-progress"]) == 2
    assert "no checkpoint" in _one_line_error(capsys)


def test_damaged_checkpoint_falls_back_to_the_previous_one(tmp_path, capsys):
    run = tmp_path / "run"
    _train(run, 40)
    latest = run / "checkpoints" / "model_40_steps.zip"
    latest.write_bytes(latest.read_bytes()[:100])            # what a kill mid-write used to leave
    _train(run, 60, resume=True)
    err = capsys.readouterr().err
    assert "model_40_steps.zip is damaged" in err and "from model_20_steps.zip" in err
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 60


def test_checkpoint_write_killed_midway_leaves_the_old_file(tmp_path):
    target = tmp_path / "model_20_steps.zip"
    target.write_bytes(b"good")
    # a process killed while writing (os._exit: no cleanup runs) leaves only a temporary file
    code = ("import os, sys; from arm6r_gym.files import atomic_path\n"
            f"with atomic_path({str(target)!r}, suffix='.zip') as tmp:\n"
            "    tmp.write_bytes(b'half'); os._exit(9)\n")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 9
    assert target.read_bytes() == b"good"
    from arm6r_gym.agents.callbacks import list_checkpoints
    assert list_checkpoints(tmp_path) == [target], "temporary files are never taken for checkpoints"


def test_full_disk_leaves_no_truncated_file(tmp_path):
    target = tmp_path / "report.json"

    def write_half_then_fail(tmp: Path):
        tmp.write_text("{ half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"), atomic_path(target) as tmp:
        write_half_then_fail(tmp)
    assert not target.exists() and list(tmp_path.iterdir()) == []
    atomic_write_text(target, "{}")
    assert target.read_text() == "{}"


def test_eval_refuses_existing_outputs_without_force(tmp_path, capsys):
    out = tmp_path / "r.json"
    out.write_text("old")
    args = ["eval", "--env", "Arm6RBallGraspViaSequence-v0", "--episodes", "1", "--no-progress"]
    assert cli.main([*args, "--json", str(out)]) == 2
    assert "--force" in _one_line_error(capsys) and out.read_text() == "old"
    assert cli.main([*args, "--json", str(out), "--force"]) == 0
    assert json.loads(out.read_text())["episodes"] == 1


def test_eval_unwritable_output_fails_before_any_episode(tmp_path, capsys, monkeypatch):
    import arm6r_gym.agents.evaluate as evaluate_module

    monkeypatch.setattr(evaluate_module, "evaluate", lambda *a, **k: pytest.fail("episodes ran"))
    blocker = tmp_path / "file"
    blocker.write_text("")
    for flag, path in (("--json", blocker / "r.json"), ("--video", blocker / "v.gif")):
        assert cli.main(["eval", flag, str(path), "--no-progress"]) == 2
        assert "cannot write there" in _one_line_error(capsys)


# ------------------------------------------------------------------ bad input: YAML

def _billion_laughs(levels: int = 9) -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + f"\nname: *a{levels - 1}\n"


@pytest.mark.timeout(30)
def test_yaml_billion_laughs_is_refused_at_once(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(_billion_laughs())
    with pytest.raises(ValueError, match="aliases") as err:
        Arm6R.from_yaml(path)
    assert len(str(err.value)) < 400 and str(path) in str(err.value)
    # training configs may share defaults with aliases, but not expand without bound
    train_cfg = tmp_path / "sac.yml"
    train_cfg.write_text(_billion_laughs().replace("name:", "Arm6RBallGraspViaPoint-v0:"))
    with pytest.raises(ValueError, match="expands to more than"):
        train(TrainArgs(out=str(tmp_path / "run"), config=str(train_cfg), progress=False))
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("case", ["too_large", "not_utf8", "folder", "deep", "duplicate_keys"])
def test_yaml_bad_files_give_one_line_naming_the_file(tmp_path, case):
    path = tmp_path / "robot.yaml"
    good = Path(arm6r_gym.robot.default_config_path()).read_text()
    if case == "too_large":
        path.write_text(good + "#" + "x" * 2_000_000 + "\n")
    elif case == "not_utf8":
        path.write_bytes(good.encode() + b"# \xff\xfe\n")
    elif case == "folder":
        path.mkdir()
    elif case == "deep":
        path.write_text("name: " + "[" * 5000 + "]" * 5000 + "\n")
    else:
        path.write_text(good + "\nscale: 0.05\n")
    with pytest.raises(ValueError) as err:
        Arm6R.from_yaml(path)
    message = str(err.value)
    assert message.startswith(str(path)) and "\n" not in message and len(message) < 400
    expected = {"too_large": "larger than", "not_utf8": "UTF-8", "folder": "folder", "deep": "nested",
                "duplicate_keys": "duplicate key"}[case]
    assert expected in message


def test_robot_name_cannot_break_the_urdf(tmp_path):
    cfg = yaml.safe_load(Path(arm6r_gym.robot.default_config_path()).read_text())
    cfg["name"] = 'a"/><evil/>'
    with pytest.raises(ValueError, match="'name'"):
        Arm6R.from_dict(cfg)
    # built directly, the name is escaped: PyBullet loads it and reads the same name back
    from arm6r_gym.sim import Simulator

    arm = Arm6R(lengths=Arm6R.default().lengths, limits=Arm6R.default().limits, name='a"/><evil/>&')
    with Simulator(arm) as sim:
        assert sim.scene.client.getBodyInfo(sim.scene.arm_body)[1].decode() == 'a"/><evil/>&'


# --------------------------------------------------------------- bad input: planner

def test_plan_memory_is_linear_in_samples_and_via_points():
    rng = np.random.default_rng(0)
    K = 10_000
    times = np.cumsum(rng.uniform(0.01, 0.02, K))
    q_via = rng.uniform(-1, 1, (K, 6))
    tracemalloc.start()
    traj = plan(q_via, times, method="quintic", dt=0.005)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 100 * 2**20, f"peak {peak / 2**20:.0f} MB"       # was 14.9 GiB
    assert np.isin(times, traj.t).all(), "every via-point time is sampled exactly"
    np.testing.assert_allclose(traj.at(times)[0], q_via, atol=1e-9)


def test_plan_refuses_segments_below_the_minimum_and_huge_sample_counts():
    with pytest.raises(ValueError, match="shorter than the minimum"):
        plan([[0.0], [1.0], [0.5]], [0.0, 1e-8, 1.0], method="quintic", via_rule="source")
    # at the minimum the end points are still hit
    traj = plan([[0.0], [1.0], [0.5]], [0.0, MIN_SEGMENT, 1.0], method="quintic", via_rule="source", dt=1e-4)
    np.testing.assert_allclose(traj.at([MIN_SEGMENT, 1.0])[0][:, 0], [1.0, 0.5], atol=1e-9)
    with pytest.raises(ValueError, match="samples"):
        plan([[0.0], [1.0]], [0.0, 1e4], dt=1e-4)


# ------------------------------------------------------------ bad input: make kwargs

@pytest.mark.parametrize("kwargs,name", [
    ({"render_width": -5}, "render_width"), ({"render_height": 0}, "render_height"),
    ({"render_width": 10**6}, "render_width"), ({"physics_hz": -240, "control_period": -0.05}, "control_period"),
    ({"control_period": float("nan")}, "control_period"), ({"physics_hz": float("inf")}, "physics_hz"),
    ({"physics_hz": 1e9}, "physics_hz"), ({"ik_penalty": -1.0}, "ik_penalty"), ({"n_points": 0}, "n_points"),
    ({"control_period": "0.05"}, "control_period"), ({"timing_info": "yes"}, "timing_info"),
    ({"render_width": 2.5}, "render_width"), ({"solver_iterations": 0}, "solver_iterations"),
    ({"solver_iterations": 12.5}, "solver_iterations"), ({"solver_iterations": True}, "solver_iterations"),
])
def test_make_kwargs_are_validated_naming_the_argument(kwargs, name):
    with pytest.raises((ValueError, TypeError), match=name):
        gym.make("Arm6RBallGraspViaPoint-v0", **kwargs)


def test_env_copies_and_pickles_are_refused_not_shared():
    env = gym.make("Arm6RBallGraspEEDelta-v0")
    env.reset(seed=0)
    for attempt in (copy.deepcopy, pickle.dumps):
        with pytest.raises(TypeError, match="pass a constructor"):
            attempt(env)
    obs, *_ = env.step(env.action_space.sample())               # the original is untouched
    assert np.isfinite(obs["observation"]).all()
    env.close()


def test_reset_options_must_be_a_dict_and_actions_real():
    env = gym.make("Arm6RBallGraspJointDelta-v0")
    with pytest.raises(TypeError, match="options"):
        env.reset(options=[("seed", 1)])
    env.reset(seed=0, options={})
    for bad in (np.full(7, 0.5 + 1j), np.array(["a"] * 7), np.array([None] * 7)):
        with pytest.raises(ValueError, match="real numbers"):
            env.step(bad)
    env.close()


def test_pose_bottom_row_and_huge_positions(arm):
    T = np.eye(4)
    T[3] = [0.0, 0.0, 0.1, 1.0]
    for f in (arm.ik, lambda t: arm.ik_batch(t[None])):
        with pytest.raises(ValueError, match="bottom row"):
            f(T)
    far = arm.pose(1e300, 0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(UnreachablePose) as err:
        arm.ik_closest(far, np.zeros(6))
    assert err.value.reason == "out_of_reach"
    assert not arm.ik_batch(far[None])[1].any()


def test_vectorised_reward_refuses_info_of_the_wrong_length():
    task = BallGraspTask(reward_type="dense")
    goals = np.zeros((4, 3))
    with pytest.raises(ValueError, match="3 dicts for 4"):
        task.compute_reward(goals, goals, [{}] * 3)
    assert task.compute_reward(goals, goals, [{}] * 4).shape == (4,)


# --------------------------------------------------------- bad input: trainer, models

def test_hyperparameter_typo_fails_before_the_run_folder(tmp_path):
    cfg = tmp_path / "sac.yml"
    cfg.write_text("Arm6RBallGraspViaPoint-v0:\n  policy: MultiInputPolicy\n  n_timesteps: 100\n"
                   "  lerning_rate: 0.001\n")
    run = tmp_path / "run"
    with pytest.raises(ValueError) as err:
        train(TrainArgs(out=str(run), config=str(cfg), progress=False))
    message = str(err.value)
    assert str(cfg) in message and "Arm6RBallGraspViaPoint-v0" in message and "'lerning_rate'" in message
    assert "did you mean 'learning_rate'" in message
    with pytest.raises(ValueError, match="--hp.*'gama'"):
        train(TrainArgs(out=str(run), hp=["gama=0.9"], progress=False))
    assert not run.exists(), "nothing written, so the corrected rerun needs no --force"


def test_model_zip_without_its_data_entry(tmp_path, capsys):
    bad = tmp_path / "model.zip"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("policy.pth", b"")
    assert cli.main(["eval", "--policy", str(bad), "--episodes", "1", "--no-progress"]) == 2
    assert "not a Stable-Baselines3 model" in _one_line_error(capsys)


class _FailsOnSecondStep(gym.Wrapper):
    def __init__(self, env):
        super().__init__(env)
        self.calls = 0

    def step(self, action):
        self.calls += 1
        if self.calls == 2:
            raise KeyError("the ball fell through the floor")
        return super().step(action)


def _failing_env():
    return _FailsOnSecondStep(gym.make("Arm6RBallGraspJointDelta-v0"))


@pytest.mark.timeout(120)
def test_subproc_worker_error_is_reported_and_close_does_not_hang():
    from arm6r_gym.agents.vec import ReportingSubprocVecEnv

    venv = ReportingSubprocVecEnv([_failing_env, lambda: gym.make("Arm6RBallGraspJointDelta-v0")],
                                  start_method="spawn", close_timeout=5.0)
    venv.reset()
    actions = np.zeros((2, 7), dtype=np.float32)
    venv.step(actions)
    with pytest.raises(RuntimeError, match="env worker 0 failed: KeyError: 'the ball fell through the floor'"):
        venv.step(actions)
    venv.close()
    assert all(not p.is_alive() for p in venv.processes)


# ----------------------------------------------------- IK at the wrist singularity

def test_ik_wrist_singularity_example(arm):
    q = np.array([0, 0, 0, np.pi / 2 - 1e-6, 1e-9, 0])
    T = arm.fk(q)
    Q = arm.ik(T)
    assert len(Q) >= 1 and arm.within_limits(Q).all()
    np.testing.assert_allclose(arm.fk(Q), np.broadcast_to(T, (len(Q), 4, 4)), atol=1e-9)
    np.testing.assert_allclose(arm.fk(arm.ik_closest(T, np.zeros(6))), T, atol=1e-9)


@pytest.mark.parametrize("q5", [1e-9, -1e-9, 0.0])
def test_ik_near_singular_grid_with_joints_on_their_limits(arm, q5):
    # joints 2-4 on a grid that includes their limits; q_ref = 0 (the family's choice must
    # respect the limits even where the reference's q234 would break one)
    g = np.linspace(-np.pi / 2, np.pi / 2, 9)
    q2, q3, q4 = (x.ravel() for x in np.meshgrid(g, g, g))
    n = len(q2)
    q = np.column_stack([np.full(n, 0.3), q2, q3, q4, np.full(n, q5), np.full(n, -0.7)])
    T = arm.fk(q)
    Q, valid = arm.ik_batch(T, q_ref=np.zeros(6))
    assert valid.any(axis=1).all(), f"{(~valid.any(axis=1)).sum()} in-limit poses got no solution"
    err = np.abs(arm.fk(Q) - T[:, None]).max(axis=(2, 3))
    err = np.where(valid, err, np.inf)
    assert err.min(axis=1).max() <= 1e-9
    assert err[valid].max() <= 2e-9            # the others: limit clipping (LIMIT_TOL) included
    for i in range(0, n, 37):                  # the scalar twin agrees
        assert len(arm.ik(T[i], q_ref=np.zeros(6))) == valid[i].sum()


def test_ik_singular_family_respects_limits_with_a_zero_reference(arm):
    rng = np.random.default_rng(3)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (300, 6))
    q[:, 4] = 0.0
    for qi in q:
        T = arm.fk(qi)
        sel = arm.ik_closest(T, np.zeros(6))
        assert arm.within_limits(sel)
        np.testing.assert_allclose(arm.fk(sel), T, atol=1e-9)

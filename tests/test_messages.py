"""Messages that said something else than what was wrong: each case of issue 33's list, the
one line it gives now (and, where a value was misread, the value it is read as)."""

from __future__ import annotations

import json
import warnings

import pytest

from arm6r_gym.apps import cli

TINY = ["learning_starts=12", "eval_freq=20", "eval_episodes=1", "buffer_size=1000", "batch_size=16",
        "policy_kwargs={net_arch: [16]}", "demos=0"]
EVAL = ["eval", "--episodes", "1", "--no-progress"]


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    return err


def test_a_preset_given_as_a_list_is_named_not_unhashable(tmp_path, capsys):
    """Before: "unhashable type: 'list'"."""
    (tmp_path / "r.yml").write_text("preset: [mild]\n")
    assert cli.main([*EVAL, "--randomize", str(tmp_path / "r.yml")]) == 2
    assert "randomize preset must be one of ['none', 'mild', 'strong'] (one name), got ['mild']" in _one_line(capsys)


def test_env_kwargs_read_an_exponent_as_a_number_as_hp_and_the_yaml_files_do(tmp_path):
    """Before: ``1e-3`` was the string '1e-3' in --env-kwargs (a number in --hp and YAML)."""
    out = tmp_path / "r.json"
    assert cli.main([*EVAL, "--env-kwargs", "{ik_penalty: 1e-3}", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["env_kwargs"] == {"ik_penalty": 0.001}


@pytest.mark.parametrize("value,message", [
    ("/", "randomize file '/' is a folder, not a YAML file of factor ranges"),          # before: "does not exist"
    ("", "randomize must be a preset (none, mild, strong), a dict of factor ranges or a YAML file, got ''"),
    # before: "randomize file '.' does not exist"
])
def test_randomize_names_what_was_given(capsys, value, message):
    assert cli.main([*EVAL, "--randomize", value]) == 2
    assert message in _one_line(capsys)


def test_randomize_expands_the_home_folder_and_the_json_records_the_ranges_it_used(tmp_path, monkeypatch):
    """Before: '~' was not expanded (it is in --out), and the JSON recorded the file's
    relative name, not the ranges that ran."""
    monkeypatch.setenv("HOME", str(tmp_path))
    (tmp_path / "lat.yml").write_text("latency: [1, 1]\naction_position_noise: 0.001\n")
    out = tmp_path / "r.json"
    assert cli.main([*EVAL, "--randomize", "~/lat.yml", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["env_kwargs"]["randomize"] == {"latency": [1.0, 1.0], "action_position_noise": [0.001, 0.001]}
    assert report["randomize_file"] == str(tmp_path / "lat.yml")
    # relative: the absolute path, and the ranges gym.make takes back as they are
    monkeypatch.chdir(tmp_path)
    assert cli.main([*EVAL, "--randomize", "lat.yml", "--json", str(out), "--force"]) == 0
    report = json.loads(out.read_text())
    assert report["randomize_file"] == str(tmp_path / "lat.yml")
    import gymnasium as gym

    gym.make("Arm6RBallGraspViaPoint-v0", **report["env_kwargs"]).close()


@pytest.mark.parametrize("option", ["--episodes", "--n-envs"])
def test_eval_counts_name_their_option(capsys, option):
    """Before: "episodes must be in [1, inf)", no `--`."""
    assert cli.main(["eval", "--no-progress", option, "0"]) == 2
    assert f"{option} must be in [1, inf), got 0" in _one_line(capsys)


def test_plot_curves_of_a_folder_that_is_no_sweep_says_so(tmp_path, capsys, monkeypatch):
    """Before: "[Errno 2] No such file or directory: 'runs/study.json'"."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").mkdir()
    assert cli.main(["plot", "curves", "--study", "runs", "--out", "c.png"]) == 2
    err = _one_line(capsys)
    assert "--study runs: not a sweep folder (no study.json in it" in err and "Errno" not in err, err


def test_a_bad_hp_value_is_blamed_on_hp_not_on_the_config_file(tmp_path, capsys):
    """Before: "configs/train/sac.yml: demos must be in [0, 10000], got -1"."""
    run = tmp_path / "run"
    assert cli.main(["train", "--out", str(run), "--timesteps", "10", "--hp", *TINY, "demos=-1", "--no-progress"]) == 2
    err = _one_line(capsys)
    assert "--hp demos must be in [0, 10000], got -1" in err and "sac.yml" not in err, err
    assert cli.main(["train", "--out", str(run), "--timesteps", "10", "--hp", "env_kwargs=3", "--no-progress"]) == 2
    assert "--hp env_kwargs must be a mapping, got 3" in _one_line(capsys)
    assert not run.exists()


def test_demos_name_every_algorithm_with_a_replay_buffer(tmp_path, capsys):
    """Before: "they need sac, td3 or tqc", the SBX algorithms forgotten."""
    assert cli.main(["train", "--algo", "ppo", "--out", str(tmp_path / "run"), "--timesteps", "10", "--hp",
                     "demos=3", "--no-progress"]) == 2
    err = _one_line(capsys)
    assert "--hp demos 3: demos fill a replay buffer: they need sac, td3, tqc, sbx_sac, sbx_tqc or sbx_crossq, not " \
           "ppo" in err, err


def test_a_refused_demos_dataset_leaves_no_run_folder(tmp_path, capsys):
    """Before: the refusal came after the run folder was made, and left it empty."""
    pytest.importorskip("minari")
    run = tmp_path / "run"
    assert cli.main(["train", "--out", str(run), "--timesteps", "10", "--hp", *TINY,
                     f"demos_dataset={tmp_path / 'none'}", "--no-progress"]) == 2
    assert "neither a folder nor a dataset id" in _one_line(capsys)
    assert not run.exists()


@pytest.mark.parametrize("algo", ["sac", "sbx_sac"])
def test_a_resume_of_a_her_run_prints_no_truncation_warning(tmp_path, algo):
    """Before: SB3's "The last trajectory in the replay buffer will be truncated ..." on every
    resume from a checkpoint saved mid-episode (the resume starts new episodes: cutting the
    old one is what it must do)."""
    if algo.startswith("sbx"):
        pytest.importorskip("sbx")
    from arm6r_gym.agents.train import TrainArgs, train

    args = dict(env="Arm6RBallGraspViaPoint-v0", algo=algo, out=str(tmp_path / "run"), progress=False,
                checkpoint_freq=25, log_every=0)
    train(TrainArgs(timesteps=30, hp=TINY, **args), argv=["arm6r", "train"])
    (tmp_path / "run" / "checkpoints" / "model_30_steps.zip").unlink()        # resume from step 25: mid-episode
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(TrainArgs(timesteps=40, resume=True, **args), argv=["arm6r", "train", "--resume"])
    assert not [w for w in caught if "last trajectory" in str(w.message)], [str(w.message) for w in caught]
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["timesteps"] == 40


def test_parse_yaml_is_the_files_reading():
    from arm6r_gym.yamlfile import parse_yaml

    assert parse_yaml("{a: 1e-3, b: 3e4, c: '1e-3', d: 1.5}") == {"a": 0.001, "b": 30000.0, "c": "1e-3", "d": 1.5}

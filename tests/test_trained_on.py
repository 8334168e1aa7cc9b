"""Models that say what they were trained on (agents/trained_on.py): the env id, the arm and
the options that change their spaces, in every zip the project ships or writes; ``arm6r
eval``, ``arm6r dataset`` and train's demonstrations refuse a mismatch before any episode
runs, and ``--allow-env-mismatch`` exists on every command whose message names it."""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import arm6r_gym  # noqa: F401  (registers the ids)
from arm6r_gym.apps import cli

ROOT = Path(__file__).resolve().parents[1]
INDEX = yaml.safe_load((ROOT / "models" / "index.yml").read_text())
#: sha256 of each published model's weights (policy.pth) as first published: recording what
#: they were trained on changed no byte of them
WEIGHTS = {"sac_viapoint_dense.zip": "4c4671b7c632a35746b20f8bf24615243fb8c3fbb05320115ddcbed6e98c04e4",
           "sac_her_viapoint.zip": "d5559eca2c236904f29f78be1de663c5ab426b379b8f744b189bb9602ec295a7"}
TINY = ["learning_starts=12", "eval_freq=20", "eval_episodes=1", "buffer_size=1000", "batch_size=16",
        "policy_kwargs={net_arch: [16]}", "demos=0"]
DENSE = ROOT / "models" / "sac_viapoint_dense.zip"


#: the keys each zip's data records
KEYS = ("env_id", "robot", "arm", "space_options")


def _describe(env, env_id):
    from arm6r_gym.agents.trained_on import describe

    return describe(env, env_id)


def _data(path: Path) -> dict:
    with zipfile.ZipFile(path) as z:
        return json.loads(z.read("data"))


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("name", sorted(INDEX))
def test_the_published_models_record_what_they_were_trained_on_and_still_load_and_act_the_same(name):
    """Before: the published zips named no env id (nor arm, nor options)."""
    import stable_baselines3 as sb3

    path, env_id = ROOT / "models" / name, INDEX[name]["env_id"]
    env = gym.make(env_id)
    data = _data(path)
    assert {k: data.get(k) for k in KEYS} == _describe(env, env_id)
    assert data["arm"]["name"] == "arm6r-source" and data["space_options"]["obs_mode"] == "state"
    with zipfile.ZipFile(path) as z:
        assert hashlib.sha256(z.read("policy.pth")).hexdigest() == WEIGHTS[name], "the weights are the published ones"
    model = getattr(sb3, INDEX[name]["algo"].upper()).load(path, env=env)      # the standard SB3 way
    assert model.env_id == env_id
    obs, _ = env.reset(seed=0)
    assert env.action_space.contains(model.predict(obs, deterministic=True)[0])
    env.close()


def test_eval_refuses_a_published_model_on_another_id_before_any_episode(capsys):
    """Before: the ViaPoint dense model ran on the EEDelta id (the same Box(5,)), 0% and exit 0."""
    base = ["eval", "--env", "Arm6RBallGraspEEDeltaDense-v0", "--policy", str(DENSE), "--episodes", "1",
            "--no-progress"]
    assert cli.main(base) == 2
    err = _one_line(capsys)
    assert ("was trained on Arm6RBallGraspViaPointDense-v0, not Arm6RBallGraspEEDeltaDense-v0: run it with --env "
            "Arm6RBallGraspViaPointDense-v0, or pass --allow-env-mismatch") in err, err
    assert cli.main([*base, "--allow-env-mismatch"]) == 0


def test_eval_refuses_a_model_on_its_id_with_other_space_options(capsys):
    """The same id, the same spaces, another meaning: hand-frame actions for a world-frame model."""
    assert cli.main(["eval", "--env", "Arm6RBallGraspViaPointDense-v0", "--policy", str(DENSE), "--episodes", "1",
                     "--env-kwargs", "{frame: hand}", "--no-progress"]) == 2
    err = _one_line(capsys)
    assert "was trained with frame 'world', not 'hand'" in err and "--allow-env-mismatch" in err, err


def test_eval_refuses_a_model_on_another_arm(tmp_path, capsys):
    arm = yaml.safe_load((ROOT / "configs" / "robot" / "default.yaml").read_text())
    arm["name"] = "longer-wrist"
    arm["lengths"]["L5"] = arm["lengths"]["L5"] + 0.5
    (tmp_path / "arm.yaml").write_text(yaml.safe_dump(arm))
    assert cli.main(["eval", "--env", "Arm6RBallGraspViaPointDense-v0", "--policy", str(DENSE), "--episodes", "1",
                     "--env-kwargs", f"{{robot_config: {tmp_path / 'arm.yaml'}}}", "--no-progress"]) == 2
    err = _one_line(capsys)
    assert "was trained on the arm 'arm6r-source'" in err and "not this env's 'longer-wrist'" in err, err


def test_dataset_refuses_a_model_of_another_id_before_its_reference_episodes_and_takes_the_override(
        tmp_path, capsys, monkeypatch):
    """Before: it advised --allow-env-mismatch, which it did not take, and only after its 200
    reference episodes."""
    pytest.importorskip("minari")
    from arm6r_gym.agents import dataset

    ran = []
    real = dataset._reference_score
    monkeypatch.setattr(dataset, "_reference_score", lambda *a, **k: ran.append(1) or real(*a, **k))
    base = ["dataset", "--env", "Arm6RBallGraspEEDeltaDense-v0", "--policy", str(DENSE), "--episodes", "1",
            "--ref-episodes", "1", "--out", str(tmp_path), "--no-progress"]
    assert cli.main(base) == 2
    err = _one_line(capsys)
    assert "was trained on Arm6RBallGraspViaPointDense-v0" in err and "--allow-env-mismatch" in err, err
    assert ran == [], "refused before any reference episode"
    assert not list(tmp_path.rglob("arm6r_dataset.json"))
    assert cli.main([*base, "--allow-env-mismatch"]) == 0, capsys.readouterr().err
    assert len(list(tmp_path.rglob("arm6r_dataset.json"))) == 1


def test_every_command_whose_refusal_names_the_override_takes_it():
    parser = cli.build_parser()
    for command in ("eval", "dataset"):                  # the commands that load a model zip for an env
        assert parser.commands[command].parse_args(["--allow-env-mismatch"]).allow_env_mismatch is True


def test_train_records_env_id_arm_and_space_options_in_every_zip_it_writes(tmp_path):
    from arm6r_gym.agents.train import TrainArgs, train

    env_id = "Arm6RBallGraspViaPoint-v0"
    run = train(TrainArgs(env=env_id, algo="sac", out=str(tmp_path / "run"), timesteps=40, checkpoint_freq=20,
                          hp=[*TINY, "env_kwargs={orientation: full}"], progress=False, log_every=0),
                argv=["arm6r", "train"])
    env = gym.make(env_id, orientation="full")
    want = _describe(env, env_id)
    env.close()
    assert want["space_options"]["orientation"] == "full"
    zips = [run / "model.zip", run / "best_model.zip", *sorted((run / "checkpoints").glob("model_*_steps.zip"))]
    assert len(zips) >= 4
    for path in zips:
        assert {k: _data(path).get(k) for k in KEYS} == want, path.name


def test_train_refuses_another_envs_demos_dataset_before_its_demonstrations_and_its_run_folder(
        tmp_path, monkeypatch):
    """Before: ``demos: N`` recorded its N planner episodes first, and the refusal left an
    empty run folder."""
    pytest.importorskip("minari")
    from arm6r_gym.agents import train as train_module
    from arm6r_gym.agents.dataset import record_dataset

    summary = record_dataset("Arm6RBallGraspViaPoint-v0", episodes=1, out=str(tmp_path / "ds"), ref_episodes=1,
                             progress=False)
    monkeypatch.setattr(train_module, "add_demonstrations",
                        lambda *a, **k: pytest.fail("the planner's demonstrations ran before the refusal"))
    run = tmp_path / "run"
    with pytest.raises(ValueError, match="was recorded on Arm6RBallGraspViaPoint-v0, not on the training env "
                                         "Arm6RBallGraspViaPointDense-v0"):
        train_module.train(train_module.TrainArgs(env="Arm6RBallGraspViaPointDense-v0", algo="sac", out=str(run),
                                                  timesteps=20, hp=[*TINY[:-1], "demos=5",
                                                                    f"demos_dataset={summary['path']}"],
                                                  progress=False), argv=["arm6r", "train"])
    assert not run.exists(), "no run folder left behind"


def test_a_model_that_records_nothing_is_checked_by_its_spaces_alone(tmp_path):
    """A foreign SB3 zip (no record) still runs where its spaces fit; the record is what
    refuses the other ids."""
    from arm6r_gym.agents.evaluate import load_policy
    from arm6r_gym.agents.trained_on import mismatch

    env = gym.make("Arm6RBallGraspEEDeltaDense-v0")
    assert mismatch({}, env, "Arm6RBallGraspEEDeltaDense-v0") is None
    assert mismatch(_data(DENSE), env, "Arm6RBallGraspEEDeltaDense-v0").startswith(
        "was trained on Arm6RBallGraspViaPointDense-v0")
    policy = load_policy(str(DENSE), env)                # no env id given: the library call as before
    obs, _ = env.reset(seed=0)
    assert np.asarray(policy.predict(obs, deterministic=True)[0]).shape == (5,)
    env.close()

"""The arm config: loading, validation messages, package data."""

from importlib import resources

import numpy as np
import pytest
import yaml

from arm6r_gym import Arm6R
from arm6r_gym.robot import default_config_path


def _write(tmp_path, data):
    path = tmp_path / "arm.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture
def config():
    return yaml.safe_load(default_config_path().read_text())


def test_configs_ship_as_package_data():
    files = resources.files("arm6r_gym.configs")
    assert (files / "robot" / "default.yaml").is_file()
    assert default_config_path().is_file()


def test_any_arm_of_the_same_structure_loads(tmp_path, config):
    config["scale"] = 0.1
    config["lengths"]["L3"] = 6.0
    arm = Arm6R.from_yaml(_write(tmp_path, config))
    np.testing.assert_allclose(arm.lengths, [0.82, 0.7, 0.6, 0.3, 0.2])
    q = np.array([0.1, 0.2, -0.3, 0.4, 0.5, 0.6])
    np.testing.assert_allclose(arm.fk(arm.ik_closest(arm.fk(q), q)), arm.fk(q), atol=1e-12)


@pytest.mark.parametrize("mutate,key,reason", [
    (lambda c: c.update(colour="red"), "colour", "unknown key"),
    (lambda c: c["lengths"].update(L6=1.0), "lengths.L6", "unknown key"),
    (lambda c: c["lengths"].update(L2=-1.0), "lengths.L2", "positive"),
    (lambda c: c["lengths"].update(L2="long"), "lengths.L2", "expected a number"),
    (lambda c: c.update(scale=0), "scale", "positive"),
    (lambda c: c["joint_limits_deg"].__setitem__(2, [90, -90]), "joint_limits_deg[2]",
     "above upper"),
    (lambda c: c["joint_limits_deg"].pop(), "joint_limits_deg", "6"),
    (lambda c: c["gripper"].update(force="strong"), "gripper.force", "expected a number"),
    (lambda c: c["gripper"].update(colour=1), "gripper.colour", "unknown key"),
    (lambda c: c.pop("lengths"), "lengths", "missing"),
])
def test_bad_config_names_file_key_and_reason(tmp_path, config, mutate, key, reason):
    mutate(config)
    path = _write(tmp_path, config)
    with pytest.raises(ValueError) as err:
        Arm6R.from_yaml(path)
    message = str(err.value)
    assert str(path) in message and f"'{key}'" in message and reason in message


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.yaml"):
        Arm6R.from_yaml(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("lengths: [1, 2\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        Arm6R.from_yaml(bad)

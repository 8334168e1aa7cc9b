"""A robot file or an env option that cannot work is refused when the env is made, naming the
file, the option or the pose, instead of an env that fails every episode or draws nothing."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import arm6r_gym  # noqa: F401
from arm6r_gym import Arm6R
from arm6r_gym.robot import default_config_path

ENV = "Arm6RBallGraspViaPoint-v0"


def _robot_file(tmp_path: Path, **changes) -> Path:
    data = yaml.safe_load(default_config_path().read_text())
    for key, value in changes.items():
        section, _, sub = key.partition("__")
        if sub:
            data[section][sub] = value
        else:
            data[section] = value
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _limits(**joints):
    limits = [[-180, 180], [-90, 90], [-90, 90], [-90, 90], [-90, 90], [-180, 180]]
    for name, pair in joints.items():
        limits[int(name[1:]) - 1] = pair
    return limits


def test_a_robot_whose_limits_leave_the_home_pose_unreachable_is_refused_at_make(tmp_path):
    path = _robot_file(tmp_path, joint_limits_deg=_limits(q2=[80, 90]))
    Arm6R.from_yaml(path)                                   # a valid arm in itself
    with pytest.raises(ValueError, match=rf"{path}: the home pose .* no IK solution within the joint limits"):
        gym.make(ENV, robot_config=str(path))


def test_a_robot_that_cannot_reach_the_spawn_region_is_refused_at_make(tmp_path):
    path = _robot_file(tmp_path, joint_limits_deg=_limits(q2=[-90, 20]))
    arm = Arm6R.from_yaml(path)
    with pytest.raises(ValueError, match=rf"{path}: the .*pose over the spawn region, hand at \((.*)\) m") as err:
        gym.make(ENV, robot_config=str(path))
    # the pose it names is truly out of reach of this arm (and within reach of the default one)
    x, y, z = map(float, err.value.args[0].split("hand at (")[1].split(")")[0].split(", "))
    yaw = float(err.value.args[0].split("yaw ")[1].split(" rad")[0])
    T = arm.pose(x, y, z, math.pi, 0.0, yaw)
    assert len(arm.ik(T)) == 0 and len(Arm6R.default().ik(T)) > 0


def test_an_exponent_without_a_dot_is_a_number_in_robot_files(tmp_path):
    """YAML 1.1 reads 1e30 as a string: it used to say "expected a number, got str"."""
    path = tmp_path / "robot.yaml"
    path.write_text(default_config_path().read_text().replace("link_density: 600.0", "link_density: 1e30"))
    with pytest.raises(ValueError, match=r"key 'link_density': must be at most 25000, got 1e\+30"):
        Arm6R.from_yaml(path)
    path.write_text(default_config_path().read_text().replace("link_density: 600.0", "link_density: 6e2"))
    assert Arm6R.from_yaml(path).link_density == 600.0


def test_a_gripper_opening_beyond_the_observation_bound_is_refused(tmp_path):
    path = _robot_file(tmp_path, gripper__max_opening=50)
    with pytest.raises(ValueError, match=r"key 'gripper.max_opening': must be at most 1, got 50"):
        Arm6R.from_yaml(path)
    # within the bound, the observation stays inside its space with the gripper wide open
    env = gym.make(ENV, robot_config=str(_robot_file(tmp_path, gripper__max_opening=0.12)))
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    env.close()


@pytest.mark.parametrize("camera,error,match", [
    ({"distance": float("nan")}, ValueError, "camera distance must be finite"),
    ({"distance": "far"}, TypeError, "camera distance must be a number"),
    ({"distance": 0.0}, ValueError, r"camera distance must be in \(0, 100\] m"),
    ({"yaw": float("inf")}, ValueError, "camera yaw must be finite"),
    ({"target": (0.3, 0.0)}, TypeError, "camera target must be 3 numbers"),
    ({"target": (0.3, "a", 0.2)}, TypeError, r"camera target\[1\] must be a number"),
    ("front", TypeError, "camera must be a dict"),
])
def test_a_camera_option_that_cannot_render_is_refused_at_make(camera, error, match):
    with pytest.raises(error, match=match):
        gym.make(ENV, obs_mode="rgb", camera=camera)


def test_a_valid_camera_still_renders_the_scene():
    env = gym.make(ENV, obs_mode="rgb", image_size=(32, 24), camera={"distance": 1.5, "target": [0.3, 0, 0.2]})
    obs, _ = env.reset(seed=0)
    assert obs["image"].shape == (24, 32, 3) and np.asarray(obs["image"]).std() > 5
    env.close()

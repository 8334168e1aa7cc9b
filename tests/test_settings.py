"""The make-time keywords: one settings record (envs/settings.py) makes the env's signature
and the docs' keyword table; every keyword of the first release is still taken, with its
default, by position and by name, and reaches what it sets."""

from __future__ import annotations

import importlib.util
import inspect
from pathlib import Path

import gymnasium as gym
import pytest

import arm6r_gym  # noqa: F401
from arm6r_gym.envs.core import Arm6RTaskEnv
from arm6r_gym.envs.settings import EnvSettings, SimSettings

ROOT = Path(__file__).resolve().parents[1]
#: The signature of ``Arm6RTaskEnv.__init__`` as v0 wrote it out by hand, in order.
V0_KEYWORDS = {
    "task": "Grasp", "action_mode": "ViaPoint", "reward_type": "sparse", "interpolation": "quintic",
    "render_mode": None, "frame": None, "orientation": None, "variable_duration": None, "n_points": None,
    "action_mode_kwargs": None, "task_kwargs": None, "robot": None, "robot_config": None, "control_period": 0.05,
    "physics_hz": 240.0, "setpoint_period": None, "servo_ramp": True, "solver_iterations": 50, "ik_penalty": 0.1,
    "terminate_on_success": True, "render_width": 480, "render_height": 360, "timing_info": False,
    "obs_mode": "state", "image_size": (84, 84), "camera": None, "randomize": "none",
}


def test_the_signature_keeps_every_keyword_and_default_of_v0():
    params = inspect.signature(Arm6RTaskEnv.__init__).parameters
    assert list(params)[0] == "self"
    assert {n: p.default for n, p in params.items() if n != "self"} == V0_KEYWORDS
    assert list(params)[1:] == list(V0_KEYWORDS)                    # the same order: positional calls bind alike


def test_keywords_by_name_and_by_position_reach_the_settings_and_the_simulator():
    env = gym.make("Arm6RBallGraspEEDelta-v0", physics_hz=480, solver_iterations=20, setpoint_period=0.025,
                   servo_ramp=False, ik_penalty=0.3)
    base = env.unwrapped
    s = base.settings
    assert s.sim == SimSettings(control_period=0.05, physics_hz=480, setpoint_period=0.025, servo_ramp=False,
                                solver_iterations=20)
    assert (s.action_mode, s.ik_penalty, s.task) == ("EEDelta", 0.3, "Grasp")
    sim = base.sim
    assert sim.physics_dt == 1 / 480 and sim.substeps == 24 and sim.setpoint_substeps == 12
    assert sim.solver_iterations == 20 and sim.servo_ramp is False and base.task.ik_penalty == 0.3
    env.close()
    direct = Arm6RTaskEnv("Place", "JointDelta", "dense")
    assert (type(direct.task).__name__, direct.action_space.shape, direct.task.reward_type) == (
        "BallPlaceTask", (7,), "dense")
    assert direct.settings == EnvSettings(task="Place", action_mode="JointDelta", reward_type="dense")
    direct.close()


@pytest.mark.parametrize("call", [lambda: Arm6RTaskEnv(physic_hz=480),
                                  lambda: Arm6RTaskEnv("Grasp", task="Place"),
                                  lambda: Arm6RTaskEnv(*[None] * 28)])
def test_an_unknown_twice_given_or_extra_argument_is_a_type_error_naming_it(call):
    with pytest.raises(TypeError, match=r"Arm6RTaskEnv.__init__\(\) .*(physic_hz|task|too many)"):
        call()


def test_the_arguments_page_is_generated_from_the_settings_and_lists_every_keyword():
    spec = importlib.util.spec_from_file_location("docs_conf", ROOT / "docs" / "conf.py")
    conf = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conf)
    table = conf.generated_pages()["arguments.md"].splitlines()
    assert [row.split("|")[1].strip().strip("`") for row in table[2:]] == list(V0_KEYWORDS)
    assert "| `physics_hz` | `240.0` |" in table[2 + list(V0_KEYWORDS).index("physics_hz")]
    page = (ROOT / "docs" / "environments" / "arguments.md").read_text()
    assert "_generated/arguments.md" in page
    assert "docs/environments/arguments.md" in Arm6RTaskEnv.__doc__

"""What a policy does to the arm (agents/arm_effects.py), against independent truths: the env's
own per-decision meter (summed in the simulator's stepping path, not from the recording), the
source's finding that a cubic's jump of acceleration at a via-point is a torque step the
quintic does not make, and the time a joint driven at its full step needs to reach its limit."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import arm6r_gym  # noqa: F401  (registers the ids)
from arm6r_gym.agents.arm_effects import episode_effects, summarize
from arm6r_gym.agents.evaluate import load_policy


def _with_infos(env):
    infos = []
    step = env.step

    def spy(action):
        out = step(action)
        infos.append(out[4])
        return out

    env.step = spy
    return infos


@pytest.mark.parametrize("env_id", ["Arm6RBallGraspViaPointDense-v0", "Arm6RBallGraspJointDeltaDense-v0",
                                    "Arm6RBallOverWallViaSequenceDense-v0"])
def test_energy_and_torque_step_agree_with_the_envs_own_meter(env_id):
    env = gym.make(env_id)
    infos = _with_infos(env)
    row = episode_effects(env, load_policy("planner", env), seed=3)
    env.close()
    assert row["energy_j"] == pytest.approx(sum(float(i["work"]) for i in infos), rel=1e-9)
    assert row["torque_step_max"] <= max(float(i["peak_torque_step"]) for i in infos) + 1e-12
    assert row["success"] == 1.0 and row["time_to_success_s"] == pytest.approx(sum(i["sim_time"] for i in infos))
    assert row["decisions"] == len(infos)
    assert (row["wall_touched"] is None) == ("OverWall" not in env_id)


def test_a_cubic_steps_the_torque_at_its_via_points_where_the_quintic_does_not():
    """ViaPoint: each decision a rest-to-rest segment; the cubic's acceleration jumps at its
    ends (SPEC: the source's comparison), the quintic's is zero there."""
    steps = {}
    for interpolation in ("cubic", "quintic"):
        env = gym.make("Arm6RBallGraspViaPointDense-v0", interpolation=interpolation)
        policy = load_policy("planner", env)
        steps[interpolation] = np.mean([episode_effects(env, policy, s)["torque_step_boundary"] for s in range(3)])
        env.close()
    assert steps["cubic"] > 1.5 * steps["quintic"], steps


def test_a_joint_driven_into_its_limit_counts_from_when_it_gets_there():
    env = gym.make("Arm6RBallGraspJointDeltaDense-v0")
    base = env.unwrapped

    class Push:                                    # joint 2 at its full step, every period
        def predict(self, obs, deterministic=True):
            a = np.zeros(env.action_space.shape, dtype=np.float32)
            a[1] = 1.0
            return a, None

    env.reset(seed=0)
    q0, high = float(base.robot.q_cmd[1]), float(base.arm.limits[1, 1])
    row = episode_effects(env, Push(), seed=0)
    planner = episode_effects(env, load_policy("planner", env), seed=0)
    env.close()
    period, step = base.sim.control_period, base.action_mode.max_step
    reach_s = math.ceil((high - q0) / step) * period            # the period whose target is clipped to the limit
    expected = 1.0 - reach_s / row["sim_time_s"]
    assert row["limit_steps"] == pytest.approx(expected, abs=0.02), (row["limit_steps"], expected)
    assert planner["limit_steps"] == 0.0


def test_summarize_takes_the_median_time_over_the_episodes_that_succeeded():
    rows = [{"success": 1.0, "time_to_success_s": 2.0}, {"success": 0.0, "time_to_success_s": None},
            {"success": 1.0, "time_to_success_s": 4.0}, {"success": 1.0, "time_to_success_s": 9.0}]
    out = summarize(rows)
    assert out["success"] == 0.75 and out["time_to_success_s"] == 4.0 and out["episodes"] == 4

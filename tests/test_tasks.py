"""Tasks plug into the env without an edit of it: a second task, defined here, runs under every
action mode and both rewards, through the same registration path as the shipped ids."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import arm6r_gym  # noqa: F401
from arm6r_gym.envs.observation import ROBOT_FIELDS, ObsField
from arm6r_gym.envs.registry import ENTRY_POINT, ENV_IDS, MAX_EPISODE_STEPS, REWARDS, TASKS, markdown_id_table, spec_of
from arm6r_gym.envs.tasks import Task


class HandToMarkerTask(Task):
    """Bring the hand to a marker in the air: the smallest task there is. It owns one body (a
    fixed sphere that is only seen), reports it in the observation and uses the hand
    position as its achieved goal."""

    obs_fields = (ObsField("marker", 3, 10.0, "marker position, m"),)
    info_keys = ("hand_marker_distance",)

    def __init__(self, sim=None, reward_type="sparse", ik_penalty=0.1, height=(0.10, 0.25)):
        super().__init__(sim, reward_type=reward_type, ik_penalty=ik_penalty, distance_threshold=0.02)
        self.height = height
        self.hand = np.zeros(3)
        self.marker = None if sim is None else sim.scene.add_sphere(0.01, 0.0, (0.5, 0.0, 0.2), (0.1, 0.7, 0.2, 1.0),
                                                                    collision=False)

    def reset(self, rng):
        self.goal = np.array([rng.uniform(0.40, 0.55), rng.uniform(-0.15, 0.15), rng.uniform(*self.height)])
        self.sim.scene.place(self.marker, self.goal)

    def observe(self, hand_pose):
        self.hand = hand_pose[:3, 3].copy()
        return {"marker": self.sim.scene.body_state(self.marker)[0]}

    def achieved_goal(self):
        return self.hand

    def step_info(self, parts, info):
        info["hand_marker_distance"] = float(np.linalg.norm(parts["marker"] - self.hand))

    def dense_terms(self, d, info_field):
        return -d


def _register(mode: str, reward: str) -> str:
    env_id = f"Arm6RTestHandToMarker{mode}{'Dense' if reward == 'dense' else ''}-v0"
    if env_id not in gym.registry:
        gym.register(env_id, entry_point=ENTRY_POINT, max_episode_steps=MAX_EPISODE_STEPS[mode],
                     kwargs={"task": HandToMarkerTask, "action_mode": mode, "reward_type": reward})
    return env_id


@pytest.mark.parametrize("mode", list(MAX_EPISODE_STEPS))
@pytest.mark.parametrize("reward", list(REWARDS.values()))
def test_a_task_defined_outside_the_package_runs_in_every_mode(mode, reward):
    env = gym.make(_register(mode, reward))
    base = env.unwrapped
    obs, _ = env.reset(seed=5)
    sizes = sum(f.size for f in ROBOT_FIELDS)
    assert obs["observation"].shape == (sizes + 3,)
    assert base.obs_table.slices["marker"] == slice(sizes, sizes + 3)
    np.testing.assert_allclose(obs["observation"][sizes:], obs["desired_goal"], atol=1e-6)   # the marker is the goal
    rewards, infos, achieved = [], [], []
    for _ in range(3):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        rewards.append(r), infos.append(info), achieved.append(obs["achieved_goal"])
        # the achieved goal is the hand, as the simulator's own frame says
        np.testing.assert_allclose(obs["achieved_goal"], base.sim.scene.hand_pose()[:3, 3], atol=1e-6)
        if term or trunc:
            break
    batch = env.unwrapped.compute_reward(np.array(achieved), np.repeat(obs["desired_goal"][None], len(achieved), 0),
                                         np.array(infos))
    np.testing.assert_allclose(batch, rewards, atol=1e-6)
    env.close()


def test_the_second_task_is_solved_by_sending_the_hand_to_its_goal():
    env = gym.make(_register("ViaPoint", "sparse"))
    obs, _ = env.reset(seed=2)
    mode = env.unwrapped.action_mode
    obs, reward, terminated, _, info = env.step(mode.encode(obs["desired_goal"], 0.0, close=False))
    assert info["is_success"] and terminated and reward == 0.0
    assert info["hand_marker_distance"] < 0.02
    env.close()


def test_the_second_task_passes_gymnasiums_checker():
    env = gym.make(_register("EEDelta", "dense"))
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_ids_come_from_one_table():
    expected = [f"Arm6RBall{t}{m}{s}-v0" for t in TASKS for m in MAX_EPISODE_STEPS for s in REWARDS]
    assert ENV_IDS == expected and len(set(ENV_IDS)) == len(ENV_IDS)
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.entry_point == ENTRY_POINT
        row = spec_of(env_id)
        assert spec.max_episode_steps == row.max_episode_steps == TASKS[row.task].steps.get(
            row.mode, MAX_EPISODE_STEPS[row.mode])
        assert spec.kwargs.get("action_mode_kwargs", {}) == TASKS[row.task].mode_kwargs.get(row.mode, {})
    table = markdown_id_table()
    for task in TASKS:
        for mode in MAX_EPISODE_STEPS:
            assert f"`Arm6RBall{task}{mode}-v0` | {TASKS[task].summary} | {mode} |" in table


def test_an_unknown_task_or_task_option_is_refused_by_name():
    with pytest.raises(ValueError, match="task must be one of"):
        gym.make("Arm6RBallGraspViaPoint-v0", task="Juggle")
    with pytest.raises(TypeError, match="has no option 'lift'.*lift_height"):
        gym.make("Arm6RBallGraspViaPoint-v0", task_kwargs={"lift": 0.2})
    env = gym.make("Arm6RBallGraspViaPoint-v0", task_kwargs={"lift_height": 0.2})
    obs, _ = env.reset(seed=0)
    assert obs["desired_goal"][2] - obs["achieved_goal"][2] == pytest.approx(0.2, abs=1e-3)
    env.close()


def test_a_ball_factor_is_refused_on_a_task_without_a_ball_and_the_simulators_factors_still_apply():
    with pytest.raises(ValueError, match="task HandToMarkerTask has no ball to vary.*'ball_mass_scale'"):
        gym.make(_register("ViaPoint", "sparse"), randomize={"latency": [1, 1], "ball_mass_scale": [0.5, 2.0]})
    env = gym.make(_register("EEDelta", "sparse"), randomize={"latency": [2, 2], "motor_gain_scale": [1.2, 1.2]})
    _, info = env.reset(seed=0)
    sim = env.unwrapped.sim
    assert info["randomization"] == {"motor_gain_scale": 1.2, "latency": 2}
    assert sim.latency_steps == 2 * sim.substeps and sim.gain_scale == 1.2
    env.close()

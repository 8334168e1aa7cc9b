"""The ball-place task: its goals, its success rule (an air goal by distance, a floor goal
also released and at rest), rewards HER can relabel, what it refuses at make time, its eight
ids under Gymnasium's checker, the reference planner in every mode, and ViaSequence's place
leg leaving the grasp's action as it was."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import arm6r_gym
from arm6r_gym.agents import PlannerPolicy
from arm6r_gym.agents.place_planner import PlacePlanner
from arm6r_gym.envs.actions import ViaSequence
from arm6r_gym.envs.registry import MAX_EPISODE_STEPS, REWARDS, spec_of
from arm6r_gym.envs.tasks.grasp import SpawnRegion
from arm6r_gym.envs.tasks.place import FLOOR_BAND, BallPlaceTask

PLACE_IDS = [i for i in arm6r_gym.ENV_IDS if i.startswith("Arm6RBallPlace")]
R = 0.025


def _goals(n=600, seed=0, **kwargs):
    task = BallPlaceTask(**kwargs)
    rng = np.random.default_rng(seed)
    starts, goals, air = [], [], []
    for _ in range(n):
        task.reset(rng)
        starts.append(task.ball_start.copy()), goals.append(task.goal.copy()), air.append(task.goal_in_air)
    return task, np.array(starts), np.array(goals), np.array(air)


# ---------------------------------------------------------------------------- goals
def test_the_eight_ids_and_their_options():
    assert PLACE_IDS == [f"Arm6RBallPlace{m}{s}-v0" for m in MAX_EPISODE_STEPS for s in REWARDS]
    assert spec_of("Arm6RBallPlaceViaSequence-v0").mode_kwargs == {"place_points": 2}
    env = gym.make("Arm6RBallPlaceViaSequence-v0")
    assert env.action_space.shape == (5 * 3 + 5 * 2 + 1,)
    env.close()


def test_goals_half_on_the_floor_far_from_the_start_half_in_the_air():
    task, starts, goals, air = _goals()
    n = len(air)
    assert abs(air.mean() - 0.5) < 3 * math.sqrt(0.25 / n)                 # half and half
    floor = goals[~air]
    np.testing.assert_allclose(floor[:, 2], R)                              # resting on the floor
    assert np.linalg.norm(floor[:, :2] - starts[~air, :2], axis=1).min() >= 0.10
    heights = goals[air, 2] - R
    assert heights.min() >= 0.05 and heights.max() <= 0.25
    assert heights.min() < 0.07 and heights.max() > 0.23                    # the whole range is drawn
    # both kinds inside the goal region, floor goals classified as such, air goals not
    rho, phi = np.hypot(goals[:, 0], goals[:, 1]), np.arctan2(goals[:, 1], goals[:, 0])
    assert rho.min() >= 0.45 - 1e-9 and rho.max() <= 0.55 + 1e-9 and np.abs(phi).max() <= np.pi / 4 + 1e-9
    np.testing.assert_array_equal(task.floor_goal(goals), ~air)
    # the resting ball never meets its goal at the start
    assert np.linalg.norm(goals - starts, axis=1).min() > task.distance_threshold


def test_goal_options_change_the_draw():
    _, _, goals, air = _goals(200, goal_in_air_probability=1.0, air_height=(0.10, 0.12))
    assert air.all() and (goals[:, 2] - R).min() >= 0.10 and (goals[:, 2] - R).max() <= 0.12
    _, starts, goals, air = _goals(200, goal_in_air_probability=0.0, floor_min_distance=0.2)
    assert not air.any() and np.linalg.norm(goals[:, :2] - starts[:, :2], axis=1).min() >= 0.2


def test_the_goal_is_drawn_from_the_env_rng_the_same_in_two_processes():
    code = ("import json, gymnasium as gym, arm6r_gym\n"
            "env = gym.make('Arm6RBallPlaceEEDelta-v0')\n"
            "out = []\n"
            "for seed in (3, 4, 5, 6):\n"
            "    obs, _ = env.reset(seed=seed)\n"
            "    task = env.unwrapped.task\n"
            "    out.append([obs['desired_goal'].tolist(), obs['achieved_goal'].tolist(), task.goal_in_air])\n"
            "print(json.dumps(out))")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
            for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    first, second = (json.loads(r.stdout.strip().splitlines()[-1]) for r in runs)
    assert first == second
    assert {air for *_, air in first} == {True, False}           # these seeds hold both kinds
    env = gym.make("Arm6RBallPlaceEEDelta-v0")
    for seed, (goal, ball, air) in zip((3, 4, 5, 6), first):
        obs, _ = env.reset(seed=seed)
        assert env.unwrapped.task.goal_in_air == air
        np.testing.assert_array_equal(obs["desired_goal"], np.float32(goal))
        np.testing.assert_array_equal(obs["achieved_goal"], np.float32(ball))
        # the marker stands at the goal
        task = env.unwrapped.task
        np.testing.assert_allclose(task.sim.scene.body_state(task.marker)[0], task.goal, atol=1e-6)
    env.close()


# ---------------------------------------------------------------------------- success and reward
def _info(touched=False, speed=0.0, held=False, hand=0.0, ik=False):
    return {"ball_touched": touched, "ball_speed": speed, "ball_held": held, "hand_ball_distance": hand,
            "ik_failed": ik}


def test_the_success_rule_of_both_kinds_of_goal():
    task = BallPlaceTask()
    floor, air = np.array([0.5, 0.0, R]), np.array([0.5, 0.0, R + 0.15])
    near = np.array([0.02, 0.0, 0.0])
    cases = [  # (goal, ball offset, info, success)
        (floor, near, _info(), True),                               # released and at rest
        (floor, near, _info(touched=True, held=True), False),       # still in the hand
        (floor, near, _info(touched=True), False),                  # a finger still on it
        (floor, near, _info(speed=0.05), False),                    # rolling
        (floor, near * 2, _info(), False),                          # too far
        (air, near, _info(held=True, touched=True, speed=0.2), True),   # held, moving: the distance decides
        (air, near * 2, _info(held=True, touched=True), False),
    ]
    for goal, offset, info, success in cases:
        ball = goal + offset
        assert bool(task.is_success(ball, goal, info)) is success, (goal, offset, info)
        assert task.compute_reward(ball, goal, info) == (0.0 if success else -1.0)
    # batched, with an array of infos
    balls = np.array([g + o for g, o, *_ in cases])
    goals = np.array([g for g, *_ in cases])
    infos = np.array([i for _, _, i, _ in cases])
    np.testing.assert_array_equal(task.is_success(balls, goals, infos), [c[-1] for c in cases])


def test_the_dense_reward_rewards_the_place_and_stays_non_positive():
    task = BallPlaceTask(reward_type="dense")
    goal = np.array([0.5, 0.0, R])
    ball = goal + [0.01, 0.0, 0.0]
    placed = task.compute_reward(ball, goal, _info(hand=0.03))
    held = task.compute_reward(ball, goal, _info(touched=True, held=True, hand=0.001))
    assert placed == pytest.approx(-0.01)
    assert held == pytest.approx(-0.01 - 0.25 - 0.5 * 0.001)
    assert placed - held >= task.place_weight
    far = task.compute_reward(goal + [0.2, 0, 0], goal, _info(hand=0.1))
    assert far == pytest.approx(-0.2 - 0.25 - 0.5 * 0.1 - 0.25) and far < held < placed <= 0


def _episode(env_id, seed, **kwargs):
    env = gym.make(env_id, **kwargs)
    policy = PlannerPolicy(env)
    obs, _ = env.reset(seed=seed)
    steps = []
    done = False
    while not done:
        action, _ = policy.predict(obs)
        obs, reward, term, trunc, info = env.step(action)
        steps.append((obs["achieved_goal"].copy(), obs["desired_goal"].copy(), info, reward))
        done = term or trunc
    return env, steps


def _by_the_rule(task, achieved, desired, info):
    """The success rule written out, independently of the task's code."""
    d = float(np.linalg.norm(np.asarray(achieved, float) - np.asarray(desired, float)))
    if d > task.distance_threshold:
        return False
    if desired[2] > R + FLOOR_BAND:
        return True
    return not info["ball_touched"] and info["ball_speed"] <= task.rest_speed


@pytest.mark.parametrize("reward", ["sparse", "dense"])
def test_compute_reward_equals_the_step_rewards_and_relabels(reward):
    suffix = "Dense" if reward == "dense" else ""
    kinds = set()
    for seed in (3, 6):                                           # a floor goal, an air goal
        env, steps = _episode(f"Arm6RBallPlaceEEDelta{suffix}-v0", seed)
        task = env.unwrapped.task
        kinds.add(task.goal_in_air)
        achieved = np.array([s[0] for s in steps])
        desired = np.array([s[1] for s in steps])
        infos = np.array([s[2] for s in steps])
        rewards = np.array([s[3] for s in steps])
        assert steps[-1][2]["is_success"]
        np.testing.assert_allclose(env.unwrapped.compute_reward(achieved, desired, infos), rewards, atol=1e-6)
        for a, g, info, _ in steps:
            assert info["is_success"] == _by_the_rule(task, a, g, info)
        # HER's "future" relabelling: the goal of step t is where the ball was at a later step
        rng = np.random.default_rng(0)
        later = np.minimum(np.arange(len(steps)) + rng.integers(0, 10, len(steps)), len(steps) - 1)
        relabelled = achieved[later]
        batch = env.unwrapped.compute_reward(achieved, relabelled, infos)
        one_by_one = [float(task.compute_reward(a, g, i)) for a, g, i in zip(achieved, relabelled, infos)]
        np.testing.assert_allclose(batch, one_by_one, atol=1e-9)
        success = np.array([_by_the_rule(task, a, g, i) for a, g, i in zip(achieved, relabelled, infos)])
        if reward == "sparse":
            np.testing.assert_array_equal(batch, np.where(success, 0.0, -1.0))
        else:
            assert (batch <= 0).all()
            # the documented dense rule, from the recorded info
            d = np.linalg.norm(achieved - relabelled, axis=1)
            hand, held, ik = (np.array([float(i[k]) for i in infos]) for k in ("hand_ball_distance", "ball_held",
                                                                              "ik_failed"))
            shaping = 0.25 + 0.5 * hand + 0.25 * (1.0 - held)
            np.testing.assert_allclose(batch, -d - (1.0 - success) * shaping - 0.1 * ik, atol=1e-12)
        assert task.floor_goal(relabelled).any() and (~task.floor_goal(relabelled)).any()
        env.close()
    assert kinds == {True, False}


def test_a_ball_held_at_its_floor_goal_is_not_placed_until_let_go():
    env = gym.make("Arm6RBallPlaceEEDelta-v0")
    policy = PlacePlanner(env)
    obs, _ = env.reset(seed=3)
    assert not env.unwrapped.task.goal_in_air
    for _ in range(100):
        if policy.place_phase(obs["observation"], obs["desired_goal"]) == "release":
            break
        obs, *_ = env.step(policy.predict(obs)[0])
    else:
        pytest.fail("the planner never came to the release")
    for _ in range(5):                                           # stay, fingers shut
        obs, reward, term, _, info = env.step(np.array([0, 0, 0, 0, 1.0], dtype=np.float32))
        assert np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]) <= 0.03
        assert info["ball_held"] and info["ball_touched"] and not info["is_success"] and reward == -1.0
    for _ in range(20):                                          # open
        obs, reward, term, _, info = env.step(np.array([0, 0, 0, 0, -1.0], dtype=np.float32))
        if term:
            break
    assert info["is_success"] and not info["ball_touched"] and info["ball_speed"] <= 0.01 and reward == 0.0
    env.close()


# ---------------------------------------------------------------------------- refused at make time
def test_a_goal_region_out_of_reach_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"goal region.*no IK solution.*'goal_region': SpawnRegion"):
        gym.make("Arm6RBallPlaceViaPoint-v0", task_kwargs={"goal_region": SpawnRegion(0.70, 0.80)})
    with pytest.raises(ValueError, match=r"pose over the goal region.*'goal_region': SpawnRegion"):
        gym.make("Arm6RBallPlaceViaPoint-v0", task_kwargs={"goal_region": SpawnRegion(0.40, 0.42),
                                                           "goal_in_air_probability": 1.0})
    with pytest.raises(ValueError, match=r"spawn region"):
        gym.make("Arm6RBallPlaceViaPoint-v0", task_kwargs={"spawn": SpawnRegion(0.2, 0.3)})


@pytest.mark.parametrize("options, error, message", [
    ({"goal_in_air_probability": 1.5}, ValueError, r"goal_in_air_probability must be in \[0, 1\], got 1.5"),
    ({"goal_in_air_probability": "half"}, TypeError, "goal_in_air_probability must be a number"),
    ({"air_height": (0.01, 0.2)}, ValueError, r"air_height\[0\] must be in \(0.03, 0.25\]"),
    ({"air_height": (0.2, 0.1)}, ValueError, r"air_height\[1\] must be in \[0.2, 0.25\]"),
    ({"air_height": (0.05, 0.3)}, ValueError, r"air_height\[1\] must be in \[0.05, 0.25\]"),
    ({"air_height": 0.2}, TypeError, r"air_height must be \(low, high\)"),
    ({"floor_min_distance": 0.01}, ValueError, r"floor_min_distance must be in \(0.03, 1\]"),
    ({"floor_min_distance": 0.9}, ValueError, r"floor_min_distance 0.9 m leaves 0% of the goal_region free"),
    ({"rest_speed": 0.0}, ValueError, r"rest_speed must be in \(0, 1\] m/s"),
    ({"hold_weight": -1}, ValueError, r"hold_weight must be in \[0, inf\)"),
    ({"goal_region": (0.4, 0.5)}, TypeError, "goal_region must be a SpawnRegion"),
    ({"goal_region": SpawnRegion(0.5, 0.4)}, ValueError, r"goal_region.r_max must be in \[0.5, 2\] m"),
    ({"spawn": SpawnRegion(0.45, 0.55, 1.0, -1.0)}, ValueError, r"spawn.azimuth_max must be in \[1, 3.14159"),
    ({"place": 1}, TypeError, "has no option 'place'"),
])
def test_bad_options_are_refused_naming_option_and_range(options, error, message):
    with pytest.raises(error, match=message):
        gym.make("Arm6RBallPlaceViaPoint-v0", task_kwargs=options)


# ---------------------------------------------------------------------------- every id, every mode
def test_renders_show_the_goal_marker():
    env = gym.make("Arm6RBallPlaceViaPoint-v0", render_mode="rgb_array", render_width=96, render_height=72)
    env.reset(seed=4)
    task = env.unwrapped.task
    with_marker = env.render()
    task.sim.scene.place(task.marker, (5.0, 5.0, -5.0))           # out of sight
    without = env.render()
    assert with_marker.shape == (72, 96, 3) and (with_marker != without).any()
    env.close()


@pytest.mark.parametrize("mode, interpolation", [("ViaPoint", "cubic"), ("ViaPoint", "quintic"),
                                                 ("ViaPoint", "spline"), ("ViaSequence", "cubic"),
                                                 ("ViaSequence", "quintic"), ("ViaSequence", "spline"),
                                                 ("EEDelta", "quintic"), ("JointDelta", "quintic")])
def test_the_planner_places_in_every_mode(mode, interpolation):
    env = gym.make(f"Arm6RBallPlace{mode}-v0", interpolation=interpolation)
    policy = PlannerPolicy(env)
    assert type(policy) is PlacePlanner
    results = []
    for seed in range(20, 30):
        obs, _ = env.reset(seed=seed)
        floor = not env.unwrapped.task.goal_in_air
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            done = term or trunc
        results.append((floor, info["is_success"], info["ball_held"], info["ball_touched"]))
    assert all(ok for _, ok, _, _ in results), results
    assert {floor for floor, *_ in results} == {True, False}
    for floor, _, held, touched in results:
        assert (not touched) if floor else held                   # placed and let go, or held in the air
    env.close()


def test_the_planner_lets_go_and_retreats_when_the_episode_goes_on():
    env = gym.make("Arm6RBallPlaceEEDelta-v0", terminate_on_success=False)
    policy = PlannerPolicy(env)
    obs, _ = env.reset(seed=3)
    successes = []
    for _ in range(100):
        obs, _, _, trunc, info = env.step(policy.predict(obs)[0])
        successes.append(info["is_success"])
        if trunc:
            break
    first = successes.index(True)
    assert all(successes[first:])                                 # placed, and left there
    hand = obs["observation"][arm6r_gym.envs.observation.SLICES["hand"]]
    assert hand[2] > R + 0.08 and not info["ball_touched"]        # the hand went up
    env.close()


def test_the_place_planner_needs_the_place_leg():
    env = gym.make("Arm6RBallPlaceViaSequence-v0", action_mode_kwargs={"place_points": 0})
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="place_points"):
        PlannerPolicy(env).predict(obs)
    env.close()


# ---------------------------------------------------------------------------- ViaSequence's place leg
def test_via_sequence_by_default_has_todays_shape_and_encoding():
    mode = ViaSequence()
    assert mode.space.shape == (15,) and mode.place_points == 0
    pos = np.array([[0.4, 0.1, 0.2], [0.5, 0.0, 0.1], [0.5, 0.0, R]])
    yaws, durations = np.array([0.1, -0.2, 0.3]), np.array([0.5, 1.0, 1.5])
    a = mode.encode(pos, yaws, durations)
    expected = np.concatenate([np.column_stack([mode.workspace.to_action(pos), yaws / np.pi]).ravel(),
                               mode.DURATIONS.encode(durations)])
    np.testing.assert_array_equal(a, np.clip(expected, -1, 1).astype(np.float32))
    poses, d = mode.decode(a)
    np.testing.assert_allclose([p[:3, 3] for p in poses], pos, atol=1e-6)
    np.testing.assert_allclose(d, durations, atol=1e-6)
    with pytest.raises(ValueError, match="place_points > 0"):
        mode.decode_place(a)
    env = gym.make("Arm6RBallGraspViaSequence-v0")
    assert env.action_space.shape == (15,) and env.unwrapped.action_mode.place_points == 0
    env.close()


def test_via_sequence_place_leg_encodes_and_decodes():
    mode = ViaSequence(n_points=2, place_points=3)
    assert mode.space.shape == (2 * 5 + 3 * 5 + 1,)
    grasp = (np.array([[0.45, 0.0, 0.2], [0.5, 0.0, R]]), np.zeros(2), np.ones(2))
    place = (np.array([[0.5, 0.2, 0.15], [0.5, 0.2, 0.1], [0.5, 0.2, R]]), np.array([0.0, 0.5, 1.0]),
             np.array([1.5, 0.5, 1.0]))
    a = mode.encode(*grasp, *place, release=True)
    poses, d, release = mode.decode_place(a)
    np.testing.assert_allclose([p[:3, 3] for p in poses], place[0], atol=1e-6)
    np.testing.assert_allclose(d, place[2], atol=1e-6)
    assert release and not mode.decode_place(mode.encode(*grasp, *place, release=False))[2]
    with pytest.raises(ValueError, match="place_positions"):
        mode.encode(*grasp)
    with pytest.raises(ValueError, match=r"place_points must be in \[0, 100\]"):
        ViaSequence(place_points=-1)


def test_an_unreachable_place_via_point_moves_nothing():
    env = gym.make("Arm6RBallPlaceViaSequence-v0")
    obs, _ = env.reset(seed=0)
    policy = PlannerPolicy(env)
    a = policy.predict(obs)[0].copy()
    a[15:18] = 1.0                                               # place via-point 1 at the box's far corner: no IK
    q0 = env.unwrapped.robot.joints()[0]
    _, reward, term, _, info = env.step(a)
    assert info["ik_failed"] and term and reward == -1.1
    np.testing.assert_allclose(env.unwrapped.robot.joints()[0], q0, atol=1e-9)
    env.close()

"""The ball-intercept task: the ball rolls as drawn and as the roll model says, never into the
base, and comes to rest out of reach; resets are the same in two processes; the goal and
success rule, with rewards HER can relabel; what it refuses at make time; its eight ids under
Gymnasium's checker; the reference planner in every mode, and the grasp's planner, which
ignores the motion, failing."""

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
from arm6r_gym.agents.intercept_planner import InterceptPlanner, MotionIgnoringPlanner
from arm6r_gym.envs.observation import SLICES
from arm6r_gym.envs.registry import MAX_EPISODE_STEPS, REWARDS, spec_of
from arm6r_gym.envs.tasks.grasp import SpawnRegion
from arm6r_gym.envs.tasks.intercept import BASE_CLEARANCE, INTERCEPT_BALL, ROLL, BallInterceptTask

INTERCEPT_IDS = [i for i in arm6r_gym.ENV_IDS if i.startswith("Arm6RBallIntercept")]
R = INTERCEPT_BALL.radius


# ---------------------------------------------------------------------------- the ids
def test_the_eight_ids_time_their_via_points():
    assert INTERCEPT_IDS == [f"Arm6RBallIntercept{m}{s}-v0" for m in MAX_EPISODE_STEPS for s in REWARDS]
    assert spec_of("Arm6RBallInterceptViaPoint-v0").mode_kwargs == {"variable_duration": True}
    assert spec_of("Arm6RBallInterceptViaPoint-v0").max_episode_steps == 5
    env = gym.make("Arm6RBallInterceptViaPoint-v0")
    assert env.action_space.shape == (6,) and env.unwrapped.action_mode.variable_duration
    assert env.observation_space["observation"].shape == (31,)
    env.close()


# ---------------------------------------------------------------------------- the roll model
def test_the_roll_model_is_consistent_with_itself():
    for speed in (0.15, 0.3, 0.6):
        d, later = ROLL.roll(speed, 1.0)
        assert 0 < later < speed and d == pytest.approx(ROLL.stop_distance(speed) - ROLL.stop_distance(later))
        assert ROLL.time_to_roll(speed, d) == pytest.approx(1.0, abs=1e-3)
        assert ROLL.time_to_roll(speed, ROLL.stop_distance(speed) + 0.01) == math.inf
        assert ROLL.speed_to_stop_in(ROLL.stop_distance(speed)) == pytest.approx(speed, abs=1e-4)
    for catch_speed, when in ((0.18, 1.8), (0.28, 2.4)):
        placed, back = ROLL.placement_for(catch_speed, when)
        d, v = ROLL.from_placed(placed, when)
        assert d == pytest.approx(back, abs=1e-4) and v == pytest.approx(catch_speed, abs=1e-3)
        assert ROLL.arrival([0, 0, R], [placed, 0, 0], [back, 0.3, R], placed=True) == pytest.approx(when, abs=2e-3)


def test_drawn_paths_cross_the_catch_region_and_rest_out_of_reach():
    task = BallInterceptTask()
    rng = np.random.default_rng(0)
    region = task.catch_region
    for _ in range(500):
        path = task.draw_path(rng)
        catch, heading = path["catch"], path["heading"]
        rho, phi = math.hypot(*catch[:2]), math.atan2(catch[1], catch[0])
        assert region.r_min - 1e-9 <= rho <= region.r_max + 1e-9 and abs(phi) <= region.azimuth_max + 1e-9
        assert catch[2] == R and heading[2] == 0 and np.linalg.norm(heading) == pytest.approx(1.0)
        outward = math.asin(float(np.dot(heading[:2], catch[:2])) / rho)      # off the arc, outwards
        assert -1e-9 <= outward <= task.heading_spread + 1e-9
        assert task.catch_speed[0] <= path["catch_speed"] <= task.catch_speed[1]
        assert task.catch_time[0] <= path["catch_time"] <= task.catch_time[1]
        # the model's path from the start passes the catch point on time, at the drawn speed
        at, v = ROLL.predict(path["start"], path["speed"] * heading, path["catch_time"], placed=True)
        np.testing.assert_allclose(at, catch, atol=1e-4)
        assert np.linalg.norm(v) == pytest.approx(path["catch_speed"], abs=1e-3)
        # it rests beyond rest_radius, and its whole line keeps clear of the base
        rest = catch + float(ROLL.stop_distance(path["catch_speed"])) * heading
        assert math.hypot(*rest[:2]) >= task.rest_radius
        start = path["start"]
        closest = abs(start[0] * heading[1] - start[1] * heading[0])
        assert closest >= BASE_CLEARANCE and np.abs(start[:2]).max() < 1.1


@pytest.mark.parametrize("seed", [0, 7])
def test_the_ball_rolls_as_drawn_and_decelerates_as_the_model_says(seed):
    env = gym.make("Arm6RBallInterceptEEDelta-v0")
    obs, _ = env.reset(seed=seed)
    task, sim = env.unwrapped.task, env.unwrapped.sim
    o = obs["observation"]
    np.testing.assert_array_equal(o[SLICES["ball"]], np.float32(task.ball_start))
    np.testing.assert_array_equal(o[SLICES["ball_velocity"]], np.float32(task.ball_velocity_start))
    np.testing.assert_array_equal(obs["desired_goal"], np.float32(task.catch_point + [0, 0, 0.10]))
    positions, speeds = [], []
    for _ in range(int(11.0 * 240)):
        p, v = task.ball_state()
        positions.append(p), speeds.append(np.linalg.norm(v))
        sim.step(1)
    positions, speeds = np.array(positions), np.array(speeds)
    t = np.arange(len(speeds)) / 240
    # where the model says: within millimetres until it is caught, a centimetre all the way to rest
    predicted, _ = ROLL.predict(task.ball_start, task.ball_velocity_start, t, placed=True)
    error = np.linalg.norm(positions - predicted, axis=1)
    assert error[t <= task.catch_time_drawn + 0.5].max() < 0.004 and error.max() < 0.01
    np.testing.assert_allclose(positions[:, 2], R, atol=1e-4)                 # on the floor
    # it passes the catch point when drawn
    k = int(np.argmin(np.linalg.norm(positions[:, :2] - task.catch_point[:2], axis=1)))
    assert np.linalg.norm(positions[k, :2] - task.catch_point[:2]) < 0.002
    assert abs(t[k] - task.catch_time_drawn) < 0.03
    # the deceleration, measured over 0.1 s windows while it rolls, is the model's
    rolling = (t > 0.1) & (speeds > 0.03)
    idx = np.flatnonzero(rolling)[:-24:24]
    measured = (speeds[idx] - speeds[idx + 24]) / 0.1
    model = ROLL.deceleration(0.5 * (speeds[idx] + speeds[idx + 24]))
    assert np.abs(measured - model).max() < 0.02 and len(idx) > 10
    # it comes to rest out of reach, never nearer the base than the clearance
    assert speeds[-1] < 1e-3 and math.hypot(*positions[-1, :2]) >= task.rest_radius - 0.005
    assert np.hypot(positions[:, 0], positions[:, 1]).min() >= BASE_CLEARANCE
    env.close()


def test_reset_is_the_same_in_two_processes():
    code = ("import json, numpy as np, gymnasium as gym, arm6r_gym\n"
            "env = gym.make('Arm6RBallInterceptEEDelta-v0')\n"
            "out = []\n"
            "for seed in (3, 4, 11):\n"
            "    obs, _ = env.reset(seed=seed)\n"
            "    for _ in range(5):\n"
            "        obs, *_ = env.step(np.zeros(5, dtype=np.float32))\n"
            "    out.append([obs['observation'].tolist(), obs['desired_goal'].tolist()])\n"
            "print(json.dumps(out))")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
            for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    first, second = (json.loads(r.stdout.strip().splitlines()[-1]) for r in runs)
    assert first == second
    assert len({json.dumps(g) for _, g in first}) == 3                       # three seeds, three paths


# ---------------------------------------------------------------------------- goal, success, reward
def _episode(env_id, seed, policy_class=None, **kwargs):
    env = gym.make(env_id, **kwargs)
    policy = (policy_class or PlannerPolicy)(env)
    obs, _ = env.reset(seed=seed)
    steps = []
    done = False
    while not done:
        action, _ = policy.predict(obs)
        obs, reward, term, trunc, info = env.step(action)
        steps.append((obs["achieved_goal"].copy(), obs["desired_goal"].copy(), info, reward))
        done = term or trunc
    return env, steps


def test_the_success_rule_needs_the_ball_held_and_lifted_over_its_catch_point():
    task = BallInterceptTask()
    goal = np.array([0.5, 0.1, R + 0.10])
    for ball, success in (((0.5, 0.1, R), False),                    # rolling past the catch point
                          ((0.5, 0.1, R + 0.07), True),              # lifted 7 cm: within 3 cm
                          ((0.5, 0.1, R + 0.10), True),
                          ((0.52, 0.12, R + 0.10), True),            # carried to within 3 cm
                          ((0.53, 0.12, R + 0.10), False),
                          ((0.5, 0.1, R + 0.06), False)):
        assert bool(task.is_success(np.array(ball), goal)) is success, ball
        assert task.compute_reward(np.array(ball), goal, {}) == (0.0 if success else -1.0)
    # a ball on the floor is never within the threshold of any goal of the episode
    rng = np.random.default_rng(1)
    for _ in range(50):
        task.reset(rng)
        assert task.goal[2] - R == pytest.approx(task.lift_height)
        floor_points = task.catch_point + rng.uniform(-0.3, 0.3, (100, 3)) * [1, 1, 0]
        assert not task.is_success(floor_points, task.goal).any()


@pytest.mark.parametrize("reward", ["sparse", "dense"])
def test_compute_reward_equals_the_step_rewards_and_relabels(reward):
    suffix = "Dense" if reward == "dense" else ""
    env, steps = _episode(f"Arm6RBallInterceptEEDelta{suffix}-v0", 5)
    task = env.unwrapped.task
    achieved = np.array([s[0] for s in steps])
    desired = np.array([s[1] for s in steps])
    infos = np.array([s[2] for s in steps])
    rewards = np.array([s[3] for s in steps])
    assert steps[-1][2]["is_success"] and (desired == desired[0]).all()      # solved; the goal never moves
    np.testing.assert_allclose(env.unwrapped.compute_reward(achieved, desired, infos), rewards, atol=1e-6)
    for a, g, info, _ in steps:
        assert info["is_success"] == (np.linalg.norm(a - g) <= task.distance_threshold)
    # HER's "future" relabelling: the goal of step t is where the ball was at a later step
    rng = np.random.default_rng(0)
    later = np.minimum(np.arange(len(steps)) + rng.integers(0, 10, len(steps)), len(steps) - 1)
    relabelled = achieved[later]
    batch = env.unwrapped.compute_reward(achieved, relabelled, infos)
    one_by_one = [float(task.compute_reward(a, g, i)) for a, g, i in zip(achieved, relabelled, infos)]
    np.testing.assert_allclose(batch, one_by_one, atol=1e-9)
    d = np.linalg.norm(achieved - relabelled, axis=1)
    if reward == "sparse":
        np.testing.assert_array_equal(batch, np.where(d <= task.distance_threshold, 0.0, -1.0))
        assert (batch == 0).any() and (batch == -1).any()
    else:
        assert (batch <= 0).all()
        # the documented dense rule, from the recorded info
        hand, held, ik = (np.array([float(i[k]) for i in infos]) for k in ("hand_ball_distance", "ball_held",
                                                                          "ik_failed"))
        np.testing.assert_allclose(batch, -d - 0.5 * hand - 0.25 * (1.0 - held) - 0.1 * ik, atol=1e-12)
    env.close()


# ---------------------------------------------------------------------------- refused at make time
@pytest.mark.parametrize("options, error, message", [
    ({"catch_speed": (0.1, 0.28)}, ValueError,
     r"catch_speed 0.1 m/s: a ball that slow.*within rest_radius 0.6 m.*catch_speed must be in \[0.1\d\d, 0.35\]"),
    ({"catch_speed": (0.2, 0.5)}, ValueError, r"catch_speed\[1\] must be in \(0, 0.35\] m/s, got 0.5"),
    ({"catch_speed": (0.25, 0.2)}, ValueError, r"catch_speed must be \(low, high\) with low <= high"),
    ({"catch_speed": 0.2}, TypeError, r"catch_speed must be a pair \(low, high\) in m/s"),
    ({"catch_time": (1.0, 2.0)}, ValueError, r"catch_time\[0\] must be in \[1.7, 4\] s, got 1.0"),
    ({"catch_time": (2.0, 5.0)}, ValueError, r"catch_time\[1\] must be in \[1.7, 4\] s, got 5.0"),
    ({"heading_spread": 1.2}, ValueError, r"heading_spread must be in \[0, 1.0472\] rad, got 1.2"),
    ({"heading_spread": "wide"}, TypeError, "heading_spread must be a number"),
    ({"rest_radius": 0.5}, ValueError, r"rest_radius must be in \(0.55, 2\] m \(beyond catch_region's r_max\)"),
    ({"rest_radius": 0.9}, ValueError, r"comes to rest 0.6\d\d m from it, within rest_radius 0.9 m"),
    ({"catch_region": SpawnRegion(0.21, 0.3)}, ValueError, r"lets a path pass 0.18\d m from the base"),
    ({"catch_region": (0.45, 0.55)}, TypeError, "catch_region must be a SpawnRegion"),
    ({"catch_region": SpawnRegion(0.62, 0.70), "rest_radius": 0.9, "catch_speed": (0.3, 0.35)}, ValueError,
     r"pose over the catch region.*no IK solution.*'catch_region': SpawnRegion"),
    ({"ball": INTERCEPT_BALL}, TypeError, "has no option 'ball'"),
])
def test_bad_options_are_refused_naming_option_and_range(options, error, message):
    with pytest.raises(error, match=message):
        gym.make("Arm6RBallInterceptViaPoint-v0", task_kwargs=options)


def test_options_inside_their_ranges_change_the_draw():
    task = BallInterceptTask(catch_speed=(0.25, 0.26), catch_time=(3.0, 3.1), heading_spread=0.0)
    rng = np.random.default_rng(2)
    for _ in range(20):
        path = task.draw_path(rng)
        assert 0.25 <= path["catch_speed"] <= 0.26 and 3.0 <= path["catch_time"] <= 3.1
        assert abs(float(np.dot(path["heading"], path["catch"]))) < 1e-9     # along the arc


# ---------------------------------------------------------------------------- the planners
@pytest.mark.parametrize("mode, interpolation", [("ViaPoint", "cubic"), ("ViaPoint", "quintic"),
                                                 ("ViaPoint", "spline"), ("ViaSequence", "cubic"),
                                                 ("ViaSequence", "quintic"), ("ViaSequence", "spline"),
                                                 ("EEDelta", "quintic"), ("JointDelta", "quintic")])
def test_the_planner_catches_the_rolling_ball_in_every_mode(mode, interpolation):
    env = gym.make(f"Arm6RBallIntercept{mode}-v0", interpolation=interpolation)
    policy = PlannerPolicy(env)
    assert type(policy) is InterceptPlanner
    results = []
    for seed in range(20, 30):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            done = term or trunc
        results.append((info["is_success"], info["ball_held"]))
    assert all(ok and held for ok, held in results), results
    env.close()


def test_the_planner_ignoring_the_motion_fails_and_so_does_mistimed_closing():
    env = gym.make("Arm6RBallInterceptViaPoint-v0")
    ignoring, late = MotionIgnoringPlanner(env), InterceptPlanner(env, close_lead=-0.15)
    assert type(ignoring).__mro__[1] is PlannerPolicy
    for policy in (ignoring, late):
        for seed in range(20, 24):
            obs, _ = env.reset(seed=seed)
            done = False
            while not done:
                obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
                done = term or trunc
            assert not info["is_success"], (type(policy).__name__, seed)
    env.close()


def test_the_planner_acts_on_a_batch_of_observations():
    env = gym.make("Arm6RBallInterceptEEDelta-v0")
    policy = PlannerPolicy(env)
    batch = {k: [] for k in ("observation", "achieved_goal", "desired_goal")}
    singles = []
    for seed in (1, 2, 3):
        obs, _ = env.reset(seed=seed)
        for k in batch:
            batch[k].append(obs[k])
        singles.append(policy.predict(obs)[0])
    actions, _ = policy.predict({k: np.stack(v) for k, v in batch.items()})
    np.testing.assert_array_equal(actions, np.stack(singles))
    env.close()

"""Every registered environment: API checks, determinism, isolation, bad input, leaks."""

import gc
import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import psutil
import pybullet
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import arm6r_gym
from arm6r_gym import ENV_IDS, Arm6R
from arm6r_gym.envs.robot import HOME_HAND_POSITION
from arm6r_gym.envs.tasks.grasp import SpawnRegion

MODES = ["ViaPoint", "ViaSequence", "EEDelta", "JointDelta"]
#: Warnings that check_env may print and we accept (none so far).
ALLOWED_WARNINGS: tuple[str, ...] = ()


def _rollout(env, seed, n_steps, action_seed=0):
    rng = np.random.default_rng(action_seed)
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for _ in range(n_steps):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs, info))
    return out


def _digest(rollout) -> str:
    import hashlib
    import pickle

    h = hashlib.sha256()
    for item in rollout:
        h.update(pickle.dumps(item))
    return h.hexdigest()


def test_every_mode_and_reward_is_registered():
    from arm6r_gym.envs.registry import TASKS

    assert len(ENV_IDS) == 8 * len(TASKS)
    for mode in MODES:
        assert f"Arm6RBallGrasp{mode}-v0" in ENV_IDS and f"Arm6RBallGrasp{mode}Dense-v0" in ENV_IDS
    assert gym.spec("Arm6RBallGraspViaPoint-v0").max_episode_steps == 10
    assert gym.spec("Arm6RBallGraspViaSequence-v0").max_episode_steps == 1


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_gymnasium_and_sb3(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id, render_mode="rgb_array")
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
        env.close()
    unexpected = [str(w.message) for w in caught
                  if not any(a in str(w.message) for a in ALLOWED_WARNINGS)]
    assert not unexpected, unexpected


def test_spawn_region_is_reachable_for_the_reference_grasp():
    """Densely: for every spawn point the top-down pre-grasp, grasp and lift poses have an
    IK solution within limits, whatever the yaw."""
    arm = Arm6R.default()
    region = SpawnRegion()
    r = 0.025
    pts = np.vstack([region.grid(41, 41, r), region.sample_many(np.random.default_rng(0), 2000, r)])
    for yaw in (-np.pi, -1.0, 0.0, 0.7, np.pi / 2):
        for dz in (0.0, 0.08, 0.10):       # grasp, pre-grasp, lift target
            T = arm.pose(pts[:, 0], pts[:, 1], pts[:, 2] + dz, np.pi, 0.0, yaw)
            _, valid = arm.ik_batch(T)
            assert valid.any(axis=1).all(), f"unreachable spawn points at dz={dz}, yaw={yaw}"
    T_home = arm.pose(*HOME_HAND_POSITION, np.pi, 0, 0)
    assert len(arm.ik(T_home)) > 0


def test_spawn_is_uniform_over_the_sector():
    region = SpawnRegion()
    pts = region.sample_many(np.random.default_rng(1), 20000, 0.025)
    rho = np.hypot(pts[:, 0], pts[:, 1])
    phi = np.arctan2(pts[:, 1], pts[:, 0])
    assert rho.min() >= region.r_min and rho.max() <= region.r_max
    assert phi.min() >= region.azimuth_min and phi.max() <= region.azimuth_max
    # uniform in area: half the points lie inside the radius that halves the area
    r_half = np.sqrt((region.r_min**2 + region.r_max**2) / 2)
    assert abs(np.mean(rho < r_half) - 0.5) < 0.02


def test_same_seed_same_actions_identical_in_one_process():
    for mode in MODES:
        a = gym.make(f"Arm6RBallGrasp{mode}-v0")
        b = gym.make(f"Arm6RBallGrasp{mode}-v0")
        _rollout(b, seed=99, n_steps=3)  # b has a history; a is fresh
        ra = _rollout(a, seed=5, n_steps=6)
        rb = _rollout(b, seed=5, n_steps=6)
        assert _digest(ra) == _digest(rb), mode
        a.close()
        b.close()


def test_same_seed_same_actions_identical_across_processes():
    code = ("import gymnasium as gym, arm6r_gym, sys; sys.path.insert(0, '.');"
            "from tests.test_envs import _rollout, _digest;"
            "print(';'.join(_digest(_rollout(gym.make(f'Arm6RBallGrasp{m}-v0'), 3, 5)) "
            "for m in ['ViaPoint','ViaSequence','EEDelta','JointDelta']))")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    outs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root,
                           check=True).stdout.strip().splitlines()[-1] for _ in range(2)]
    here = ";".join(_digest(_rollout(gym.make(f"Arm6RBallGrasp{m}-v0"), 3, 5)) for m in MODES)
    assert outs[0] == outs[1] == here


def test_two_envs_never_share_a_world():
    a = gym.make("Arm6RBallGraspJointDelta-v0")
    b = gym.make("Arm6RBallGraspJointDelta-v0")
    a.reset(seed=0)
    obs_b, _ = b.reset(seed=0)
    for _ in range(10):
        a.step(np.ones(7, dtype=np.float32))
    np.testing.assert_array_equal(b.unwrapped._get_obs()["observation"], obs_b["observation"])
    assert a.unwrapped.sim.scene.client_id != b.unwrapped.sim.scene.client_id
    a.close()
    b.close()


@pytest.mark.parametrize("mode", MODES)
def test_subproc_vec_env_runs_every_mode(mode):
    env_id = f"Arm6RBallGrasp{mode}-v0"
    # "module:id" makes each spawned worker import arm6r_gym (and so register the ids) first
    venv = SubprocVecEnv([lambda: gym.make(f"arm6r_gym:{env_id}") for _ in range(2)], start_method="spawn")
    try:
        venv.seed(0)
        obs = venv.reset()
        assert obs["observation"].shape == (2, 31)
        for _ in range(3):
            obs, rew, done, infos = venv.step(np.stack([venv.action_space.sample() for _ in range(2)]))
            assert rew.shape == (2,) and len(infos) == 2 and "sim_time" in infos[0]
    finally:
        venv.close()


@pytest.mark.parametrize("mode", MODES)
def test_nan_action_raises_and_leaves_the_state_untouched(mode):
    env = gym.make(f"Arm6RBallGrasp{mode}-v0")
    env.reset(seed=1)
    before = env.unwrapped._get_obs()
    t_before = env.unwrapped.sim.time
    bad = np.zeros(env.action_space.shape, dtype=np.float32)
    for value in (np.nan, np.inf, -np.inf):
        bad[0] = value
        with pytest.raises(ValueError, match="NaN or infinite"):
            env.step(bad)
    after = env.unwrapped._get_obs()
    for k in before:
        np.testing.assert_array_equal(before[k], after[k])
    assert env.unwrapped.sim.time == t_before
    env.step(np.zeros(env.action_space.shape, dtype=np.float32))  # the next valid step works
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(99))
    env.close()


@pytest.mark.parametrize("mode", MODES)
def test_actions_outside_the_box_are_clipped(mode):
    a, b = gym.make(f"Arm6RBallGrasp{mode}-v0"), gym.make(f"Arm6RBallGrasp{mode}-v0")
    a.reset(seed=2)
    b.reset(seed=2)
    rng = np.random.default_rng(3)
    act = rng.uniform(-1, 1, a.action_space.shape).astype(np.float32)
    big = act * 3.0
    ra, rb = a.step(np.clip(big, -1, 1)), b.step(big)
    np.testing.assert_array_equal(ra[0]["observation"], rb[0]["observation"])
    assert ra[1] == rb[1]
    a.close()
    b.close()


def test_unreachable_via_point_moves_nothing_and_is_penalised():
    env = gym.make("Arm6RBallGraspViaPoint-v0", action_mode_kwargs={"unreachable": "stay"})
    obs, _ = env.reset(seed=0)
    mode = env.unwrapped.action_mode
    # straight down at the inner edge of the box, on the floor: needs the elbow past 90°
    action = mode.encode([0.25, 0.0, 0.0], 0.0, close=False)
    assert len(Arm6R.default().ik(env.unwrapped.robot.top_down_pose([0.25, 0.0, 0.0], 0.0))) == 0
    obs2, reward, term, trunc, info = env.step(action)
    assert info["ik_failed"] and info["ik_reason"] in ("joint_limits", "out_of_reach", "orientation")
    np.testing.assert_array_equal(obs["observation"], obs2["observation"])
    assert reward == pytest.approx(-1.0 - env.unwrapped.task.ik_penalty)
    assert not term and not trunc
    assert info["sim_time"] == 0.0
    assert info["clipped"] == pytest.approx(np.linalg.norm(np.subtract([0.25, 0.0, 0.0], HOME_HAND_POSITION)), abs=1e-6)
    env.close()


def test_unreachable_via_point_is_clipped_to_the_last_reachable_pose_on_the_way():
    env = gym.make("Arm6RBallGraspViaPoint-v0")            # unreachable="clip", the default
    env.reset(seed=0)
    u = env.unwrapped
    arm, start = u.arm, u.arm.fk(u.robot.q_cmd)
    goal = np.array([0.25, 0.0, 0.0])
    obs, reward, term, trunc, info = env.step(u.action_mode.encode(goal, 0.0, close=False))
    assert info["ik_failed"] and info["sim_time"] > 0
    assert not info["is_success"] and reward == -1.0 - u.task.ik_penalty          # the ball still lies on the floor
    reached = arm.fk(u.robot.q_cmd)[:3, 3]
    way = goal - start[:3, 3]
    s = float(np.dot(reached - start[:3, 3], way) / np.dot(way, way))
    assert 0.05 < s < 1.0
    # on the straight segment, and the executed hand is where the plan ended
    np.testing.assert_allclose(reached, start[:3, 3] + s * way, atol=1e-9)
    np.testing.assert_allclose(obs["observation"][6 + 6:6 + 9], reached, atol=2e-3)
    assert info["clipped"] == pytest.approx(np.linalg.norm(goal - reached))
    # the boundary: a little farther along the way the closed-form IK has no in-limit solution
    for ds in (0.003, 0.01, 0.05):
        T = u.robot.top_down_pose(start[:3, 3] + min(s + ds, 1.0) * way, 0.0)
        assert len(arm.ik(T)) == 0, ds
    env.close()


def test_reachable_via_points_are_never_clipped():
    env = gym.make("Arm6RBallGraspViaPoint-v0")
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.unwrapped.action_mode.encode([0.5, 0.1, 0.15], 0.3, close=False))
    assert not info["ik_failed"] and info["clipped"] == 0.0
    env.close()


@pytest.mark.parametrize("reopen", [True, False])
def test_fingers_closed_on_nothing_open_on_the_way_to_the_next_via_point(reopen):
    env = gym.make("Arm6RBallGraspViaPoint-v0", action_mode_kwargs={"reopen_empty": reopen})
    obs, _ = env.reset(seed=3)
    mode, ball = env.unwrapped.action_mode, obs["achieved_goal"].astype(float)
    # close over the ball, on nothing; then go down onto it asking to close again
    _, _, _, _, info = env.step(mode.encode(ball + [0, 0, 0.08], 0.0, close=True))
    assert not info["ball_held"] and env.unwrapped.robot.gripper_opening() < 0.005
    _, _, _, _, info = env.step(mode.encode(ball, 0.0, close=True))
    # closed fingertips pressing on the ball's top touch it with both pads, yet hold nothing
    assert info["ball_held"] == reopen
    _, _, _, _, info = env.step(mode.encode(ball + [0, 0, 0.10], 0.0, close=True))
    # only fingers that opened on the way closed around the ball and lifted it
    assert (info["ball_lift"] > 0.07) == reopen and info["is_success"] == reopen and info["ball_held"] == reopen
    env.close()


def test_bad_keyword_arguments_are_named():
    with pytest.raises(TypeError, match="colour"):
        gym.make("Arm6RBallGraspViaPoint-v0", colour="red")
    with pytest.raises(ValueError, match="interpolation"):
        gym.make("Arm6RBallGraspViaPoint-v0", interpolation="septic")
    with pytest.raises(ValueError, match="frame"):
        gym.make("Arm6RBallGraspViaPoint-v0", frame="moon")
    with pytest.raises(ValueError, match="unreachable"):
        gym.make("Arm6RBallGraspViaPoint-v0", action_mode_kwargs={"unreachable": "teleport"})
    with pytest.raises(ValueError, match="render_mode"), pytest.warns(UserWarning, match="ascii"):
        gym.make("Arm6RBallGraspViaPoint-v0", render_mode="ascii")


def test_info_carries_the_documented_keys():
    env = gym.make("Arm6RBallGraspViaPoint-v0", timing_info=True)
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    for key in ("is_success", "sim_time", "ik_failed", "ik_branch", "ik_branch_name", "planning_time",
                "peak_joint_velocity", "peak_joint_acceleration", "peak_joint_jerk", "tracking_error",
                "hand_ball_distance", "ball_held", "ball_lift", "clipped", "peak_torque"):
        assert key in info, key
    env.close()


def test_compute_reward_is_vectorised_and_matches_step():
    for suffix in ("", "Dense"):
        env = gym.make(f"Arm6RBallGraspViaPoint{suffix}-v0")
        obs, _ = env.reset(seed=4)
        _, r, _, _, info = env.step(env.action_space.sample())
        ag, dg = env.unwrapped._get_obs()["achieved_goal"], obs["desired_goal"]
        assert env.unwrapped.compute_reward(ag, dg, info) == pytest.approx(r)
        assert bool(env.unwrapped.task.is_success(ag, dg)) == info["is_success"]
        rng = np.random.default_rng(0)
        A, D = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
        infos = np.array([info] * 50)
        batch = env.unwrapped.compute_reward(A, D, infos)
        single = [env.unwrapped.compute_reward(A[i], D[i], info) for i in range(50)]
        np.testing.assert_allclose(batch, single)
        env.close()


@pytest.mark.parametrize("task", ["Grasp", "OverWall", "Place", "Intercept"])
def test_every_step_is_judged_by_the_tasks_vectorised_rule_on_what_the_step_returns(task):
    """The reward and success a step returns are the task's ``compute_reward`` and
    ``is_success`` of the returned goals and info, bit for bit; the dense reward is the
    documented sum of its terms."""
    for suffix in ("", "Dense"):
        env = gym.make(f"Arm6RBall{task}EEDelta{suffix}-v0")
        base, rng = env.unwrapped, np.random.default_rng(1)
        env.reset(seed=3)
        for _ in range(6):
            obs, r, _, _, info = env.step(rng.uniform(-1, 1, 5))
            ag, dg = obs["achieved_goal"], obs["desired_goal"]
            assert r == float(base.compute_reward(ag, dg, info)) and type(r) is float
            assert info["is_success"] == bool(base.task.is_success(ag, dg, info))
            d = float(np.linalg.norm(ag.astype(float) - dg))
            penalty = base.task.ik_penalty * info["ik_failed"]
            if suffix == "" and not info["is_success"]:
                assert r == -1.0 - penalty
            elif task in ("Grasp", "Intercept"):
                dense = -d - 0.5 * info["hand_ball_distance"] - 0.25 * (1.0 - info["ball_held"])
                assert r == pytest.approx(dense - penalty, abs=1e-12)
        env.close()


def test_reference_grasp_in_three_via_points_succeeds():
    for interpolation in ("cubic", "quintic"):
        env = gym.make("Arm6RBallGraspViaPoint-v0", interpolation=interpolation)
        obs, _ = env.reset(seed=7)
        mode = env.unwrapped.action_mode
        ball = obs["achieved_goal"].astype(float)
        for target, close in ((ball + [0, 0, 0.08], False), (ball, True), (obs["desired_goal"], True)):
            obs, r, term, trunc, info = env.step(mode.encode(target, 0.0, close))
        assert info["is_success"] and term and r == 0.0
        env.close()


def test_render_rgb_array():
    env = gym.make("Arm6RBallGraspViaPoint-v0", render_mode="rgb_array", render_width=96, render_height=64)
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (64, 96, 3) and img.dtype == np.uint8 and img.std() > 5
    env.close()


def _open_connections(limit=4096):
    return sum(pybullet.isConnected(physicsClientId=i) for i in range(limit))


def test_make_step_close_cycles_leak_nothing():
    proc = psutil.Process()
    base_conn = _open_connections()
    for i in range(20):                           # warm-up: allocator and import caches
        env = gym.make("Arm6RBallGraspEEDelta-v0")
        env.reset(seed=i)
        env.step(env.action_space.sample())
        env.close()
    gc.collect()
    rss0 = proc.memory_info().rss
    for i in range(200):
        env = gym.make(ENV_IDS[i % len(ENV_IDS)])
        env.reset(seed=i)
        env.step(env.action_space.sample())
        env.close()
        env.close()                               # twice is harmless
    gc.collect()
    grown = (proc.memory_info().rss - rss0) / 2**20
    # <=: under xdist another module's fixture may close its own worlds meanwhile
    assert _open_connections() <= base_conn, "a PyBullet connection stayed open"
    assert grown < 20, f"RSS grew {grown:.1f} MB over 200 cycles"


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
def test_ball_never_tunnels_or_explodes(mode):
    env = gym.make(f"Arm6RBallGrasp{mode}-v0")
    env.reset(seed=11)
    rng = np.random.default_rng(12)
    worst_speed, lowest, farthest = 0.0, 1.0, 0.0
    for _ in range(1000):
        obs, _, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        ball, vel = obs["achieved_goal"], obs["observation"][25:28]
        worst_speed = max(worst_speed, float(np.linalg.norm(vel)))
        lowest = min(lowest, float(ball[2]))
        farthest = max(farthest, float(np.linalg.norm(ball[:2])))
        if term or trunc:
            env.reset()
    env.close()
    r = 0.025
    assert lowest > r - 0.005, f"ball sank into the floor to z={lowest}"
    assert worst_speed < 5.0, f"ball reached {worst_speed} m/s"
    assert farthest < 3.0, f"ball flew to {farthest} m"


def test_package_import_registers():
    assert arm6r_gym.ENV_IDS is ENV_IDS


def test_top_down_pose_is_the_rpy_pose():
    from arm6r_gym.envs.robot import Robot

    arm = Arm6R.default()
    for yaw in (-2.0, 0.0, 0.4, 3.0):
        np.testing.assert_allclose(Robot.top_down_pose([0.5, -0.1, 0.2], yaw),
                                   arm.pose(0.5, -0.1, 0.2, np.pi, 0.0, yaw), atol=1e-15)

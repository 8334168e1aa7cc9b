"""Domain randomization: checked at make time, drawn per episode from the env's own generator,
applied through the simulator (read back from PyBullet and seen in the physics), off by default."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import arm6r_gym  # noqa: F401
from arm6r_gym.envs.randomize import FACTORS, PRESETS, Randomization
from tests.test_envs import _digest, _rollout

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("spec, words", [
    ({"ball_mas": [1, 2]}, "no factor 'ball_mas'"),
    ({"ball_mass_scale": [2, 1]}, "'ball_mass_scale': low 2 is above high 1"),
    ({"ball_mass_scale": [0, 1]}, "'ball_mass_scale': [0, 1] leaves its allowed range (0"),
    ({"link_mass_scale": [-1, 1]}, "'link_mass_scale'"),
    ({"joint_damping": [float("nan"), 1]}, "'joint_damping': the range [nan, 1] must be two finite numbers"),
    ({"latency": [0, 1.5]}, "'latency' counts control periods"),
    ({"latency": [0, 10**400]}, "'latency': an integer of 401 digits leaves its allowed range [0, 10] control periods"),
    ({"camera_yaw": -10**400}, "'camera_yaw': a negative integer of 401 digits leaves its allowed range [-45, 45] deg"),
    ({"action_position_noise": "a lot"}, "'action_position_noise' needs a range"),
    ({"action_position_noise": [0, 0.1]}, "'action_position_noise': [0, 0.1] leaves its allowed range [0, 0.05] m"),
    ({"action_noise": [0, 0.02]}, "'action_noise' is no more: it was a std in the action box's [-1, 1] units"),
    ({"preset": "mild", "action_noise": 0.02}, "action_position_noise (m of hand position), action_rotation_noise (rad "
                                               "of hand rotation), action_joint_noise (rad of joint angle), "
                                               "action_duration_noise (s of a segment's duration)"),
    ({"preset": "wild"}, "preset must be one of"),
    ("wild", "must be a preset (none, mild, strong)"),
    ("missing.yml", "'missing.yml' does not exist"),
])
def test_bad_factors_are_refused_at_make_time_naming_them(spec, words):
    with pytest.raises(ValueError) as err:
        gym.make("Arm6RBallGraspViaPoint-v0", randomize=spec)
    assert words in str(err.value)


def test_presets_stay_inside_every_factors_range_and_a_yaml_file_reads_like_a_dict(tmp_path):
    for name, ranges in PRESETS.items():
        assert set(ranges) <= set(FACTORS), name
        Randomization(name)
    path = tmp_path / "r.yml"
    path.write_text("preset: mild\nlatency: [2, 2]\n")
    r = Randomization(path)
    assert r.ranges["latency"] == (2.0, 2.0) and r.ranges["ball_radius"] == PRESETS["mild"]["ball_radius"]
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="must hold a mapping"):
        Randomization(path)


def test_none_is_the_fixed_world_bit_for_bit():
    for mode in ("ViaPoint", "EEDelta"):
        plain = _rollout(gym.make(f"Arm6RBallGrasp{mode}-v0"), seed=7, n_steps=4)
        none = _rollout(gym.make(f"Arm6RBallGrasp{mode}-v0", randomize="none"), seed=7, n_steps=4)
        assert _digest(plain) == _digest(none), mode
        assert "randomization" not in plain[0][1]


def test_drawn_values_reach_the_simulator_and_the_task_draws_stay_the_fixed_worlds():
    """Every drawn physical value is read back from PyBullet; the ball of the drawn radius is
    the one in play and rests on the floor at its radius; the ball's start is the fixed world's
    for the same seed (paired episodes)."""
    fixed = gym.make("Arm6RBallPlaceViaPoint-v0")
    env = gym.make("Arm6RBallPlaceViaPoint-v0", randomize="strong")
    core = env.unwrapped
    scene, task = core.sim.scene, core.task
    nominal_links = {j: scene.dynamics_of(scene.arm_body, j)["mass"] for j in scene.link_ids}
    radii = set()
    for seed in range(6):
        _, info = env.reset(seed=seed)
        fixed.reset(seed=seed)
        d = info["randomization"]
        assert set(d) == set(PRESETS["strong"])
        for k, v in d.items():
            low, high = PRESETS["strong"][k]
            assert low - 1e-12 <= v <= high + 1e-12, k
        ball = scene.dynamics_of(task.ball)
        spec = task.ball_spec
        assert ball["mass"] == pytest.approx(spec.mass * d["ball_mass_scale"], rel=1e-6)
        assert ball["lateral_friction"] == pytest.approx(spec.lateral_friction * d["ball_lateral_friction_scale"],
                                                         rel=1e-6)
        assert ball["rolling_friction"] == pytest.approx(spec.rolling_friction * d["ball_rolling_friction_scale"],
                                                         rel=1e-5, abs=1e-9)
        assert ball["restitution"] == pytest.approx(d["ball_restitution"], rel=1e-6, abs=1e-9)
        for j, m in nominal_links.items():
            assert scene.dynamics_of(scene.arm_body, j)["mass"] == pytest.approx(m * d["link_mass_scale"], rel=1e-6)
        assert core.sim.latency_steps == d["latency"] * core.sim.substeps
        assert (core.sim.gain_scale, core.sim.force_scale) == (d["motor_gain_scale"], d["motor_force_scale"])
        assert task.ball_radius == d["ball_radius"]
        radii.add(d["ball_radius"])
        np.testing.assert_allclose(task.ball_start[:2], fixed.unwrapped.task.ball_start[:2], atol=1e-12)
        core.sim.step(120)
        z = scene.body_state(task.ball)[0][2]
        assert z == pytest.approx(d["ball_radius"], abs=1e-3), "the ball in play rests on the floor at its radius"
    assert len(radii) > 1, "different episodes, different balls"
    env.close()
    fixed.close()


def test_latency_delays_every_motor_command_by_whole_control_periods():
    from arm6r_gym import Arm6R
    from arm6r_gym.sim import Simulator

    moved_after = {}
    for periods in (0, 1, 2):
        with Simulator(Arm6R.default()) as sim:
            sim.set_latency(periods)
            sim.reset(np.zeros(6))
            sim.set_joint_targets(np.full(6, 0.2))
            for k in range(3 * sim.substeps):
                sim.step(1)
                if abs(sim.scene.joint_state()[0][0]) > 1e-4:
                    moved_after[periods] = k
                    break
    steps = Simulator(Arm6R.default()).substeps
    assert moved_after[0] < 3
    assert moved_after[1] - moved_after[0] == steps and moved_after[2] - moved_after[0] == 2 * steps


def test_the_motor_force_scale_bounds_the_torque_pybullet_applies():
    from arm6r_gym import Arm6R
    from arm6r_gym.sim import Simulator

    peaks = {}
    for scale in (1.0, 0.3):
        with Simulator(Arm6R.default()) as sim:
            sim.set_motor_scales(force=scale)
            sim.reset(np.zeros(6))
            sim.set_joint_targets(np.full(6, 1.0))
            peak = np.zeros(6)
            for _ in range(40):
                sim.step(1)
                peak = np.maximum(peak, np.abs(sim.scene.joint_torques()))
            peaks[scale] = peak
    effort = np.asarray(Arm6R.default().max_effort)
    beyond = peaks[1.0] > 0.3 * effort * 1.5              # joints the nominal motors drive harder
    assert beyond.sum() >= 3
    assert np.all(peaks[0.3] <= 0.3 * effort + 1e-6)
    assert np.all(peaks[0.3][beyond] >= 0.3 * effort[beyond] * 0.99), "the scaled bound is the one reached"


def test_observation_noise_has_the_drawn_spread_on_the_position_and_velocity_rows_only():
    env = gym.make("Arm6RBallGraspViaPoint-v0", randomize={"obs_position_noise": 0.01, "obs_velocity_noise": 0.1})
    core = env.unwrapped
    env.reset(seed=3)
    samples = np.array([core.observe()["observation"] for _ in range(400)])
    goals = {tuple(core.observe()["achieved_goal"]) for _ in range(5)}
    table = core.obs_table
    pos, vel = table.rows("position"), table.rows("velocity")
    rest = np.setdiff1d(np.arange(table.size), np.concatenate([pos, vel]))
    std = samples.std(axis=0)
    assert np.all(np.abs(std[pos] / 0.01 - 1) < 0.2) and np.all(np.abs(std[vel] / 0.1 - 1) < 0.2)
    assert np.all(np.ptp(samples[:, rest], axis=0) == 0), "joint angles, axes and the opening are exact"
    assert len(goals) == 1, "the goals are exact"
    env.close()


def test_action_noise_moves_the_arm_off_the_commanded_via_point():
    spreads = {}
    for std in (0.0, 0.005):
        ends = []
        for seed in range(3):
            env = gym.make("Arm6RBallGraspViaPoint-v0", randomize={"action_position_noise": std})
            env.reset(seed=seed)
            obs, *_ = env.step(np.zeros(5))
            ends.append(env.unwrapped.robot.hand_pose()[:3, 3])
            env.close()
        spreads[std] = np.ptp(np.array(ends), axis=0).max()
    assert spreads[0.0] < 1e-9 < 1e-3 < spreads[0.005]


@pytest.mark.parametrize("camera, offsets, words", [
    ({"distance": 0.5}, -0.5, "camera distance 0.5 m + randomize camera_distance low (-0.5) must be in (0, 100] m"),
    ({"distance": 99.8}, [0.0, 0.5], "camera distance 99.8 m + randomize camera_distance high (+0.5) must be in"),
])
def test_a_drawn_camera_distance_is_held_to_the_fixed_cameras_bounds(camera, offsets, words):
    """A camera_distance range that could put the camera at distance 0 (a blank image) or past
    100 m is refused at make time, as the same distance given fixed is."""
    with pytest.raises(ValueError) as err:
        gym.make("Arm6RBallGraspViaPoint-v0", obs_mode="rgb", camera=camera, randomize={"camera_distance": offsets})
    assert words in str(err.value)
    env = gym.make("Arm6RBallGraspViaPoint-v0", obs_mode="rgb", camera={"distance": 0.5},
                   randomize={"camera_distance": [-0.45, 0.5]})          # distances in [0.05, 1] m
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        assert 0.05 <= 0.5 + info["randomization"]["camera_distance"] <= 1.0
        assert obs["image"].std() > 1.0                                  # a picture, not a blank
    env.close()


def test_a_generator_set_through_gymnasiums_np_random_setter_randomizes_reproducibly():
    """``env.unwrapped.np_random = rng`` leaves no seed (Gymnasium's ``np_random_seed`` -1): the
    generator's state stands in for one, so the same generator gives the same worlds, another
    other worlds, and the task's draws (the ball) stay those of the fixed world given it."""
    def episodes(rng, randomize="strong"):
        env = gym.make("Arm6RBallGraspViaPoint-v0", randomize=randomize)
        env.unwrapped.np_random = rng
        out = [env.reset() for _ in range(2)]
        env.unwrapped.np_random = np.random.default_rng(5)        # a new generator: drawn from anew
        out.append(env.reset())
        env.close()
        return [(obs["achieved_goal"][:2].tolist(), info.get("randomization")) for obs, info in out]

    a, again, other = (episodes(np.random.default_rng(s)) for s in (5, 5, 6))
    assert a == again and a[0][1] != other[0][1] and a[0][1] != a[1][1]
    assert a[2] == a[0]                                           # default_rng(5) again: its first world
    fixed = episodes(np.random.default_rng(5), randomize="none")
    assert [ball for ball, _ in a] == [ball for ball, _ in fixed]


@pytest.mark.parametrize("task", ["Grasp", "Place", "OverWall", "Intercept"])
def test_a_randomized_env_passes_the_gymnasium_checker_on_every_id(task):
    from arm6r_gym.envs.registry import ENV_IDS

    for env_id in [i for i in ENV_IDS if i.startswith(f"Arm6RBall{task}")]:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            env = gym.make(env_id, randomize="strong")
            check_env(env.unwrapped, skip_render_check=True)
            env.close()


def test_a_randomized_env_is_deterministic_across_processes():
    ids = ["Arm6RBallGraspEEDelta-v0", "Arm6RBallPlaceViaPoint-v0", "Arm6RBallOverWallViaSequence-v0",
           "Arm6RBallInterceptJointDelta-v0"]
    code = ("import gymnasium as gym, arm6r_gym, sys; sys.path.insert(0, '.');"
            "from tests.test_envs import _rollout, _digest;"
            f"print(';'.join(_digest(_rollout(gym.make(i, randomize='strong'), 3, 5)) for i in {ids!r}))")
    outs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                           check=True).stdout.strip().splitlines()[-1] for _ in range(2)]
    here = ";".join(_digest(_rollout(gym.make(i, randomize="strong"), 3, 5)) for i in ids)
    assert outs[0] == outs[1] == here


def test_the_planner_reads_the_episodes_true_ball_radius():
    from arm6r_gym.agents.planner import PlannerPolicy

    env = gym.make("Arm6RBallGraspViaPoint-v0", randomize={"ball_radius": [0.02, 0.03]})
    planner = PlannerPolicy(env)
    seen = set()
    for seed in range(8):
        _, info = env.reset(seed=seed)
        assert planner.ball_radius == info["randomization"]["ball_radius"]
        seen.add(planner.ball_radius)
    assert len(seen) > 1
    env.close()


def test_eval_builds_the_planner_from_the_env_it_runs():
    """`arm6r eval` gives the planner the env whose episodes it plays, so it reads their ball:
    with a 1.5 cm ball the EEDelta planner built from another env (the nominal 2.5 cm ball in
    its task) grasped 0 of these 10; and a planner cannot read the balls of worker processes."""
    from arm6r_gym.agents.evaluate import evaluate

    small = {"randomize": {"ball_radius": 0.015}}
    assert evaluate("Arm6RBallGraspEEDelta-v0", episodes=10, seed=100000, progress=False,
                    env_kwargs=small)["success_rate"] >= 0.9
    with pytest.raises(ValueError, match="evaluate it with --n-envs 1 where ball_radius is randomized"):
        evaluate("Arm6RBallGraspEEDelta-v0", episodes=2, n_envs=2, progress=False, env_kwargs=small)


def _planner_successes(env_id: str, randomize, seeds) -> int:
    """Episodes of ``seeds`` the reference planner ends in success on ``env_id``."""
    from arm6r_gym.agents.planner import PlannerPolicy

    env = gym.make(env_id, randomize=randomize)
    planner = PlannerPolicy(env)
    wins = 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(planner.predict(obs)[0])
            done = terminated or truncated
        wins += bool(info["is_success"])
    env.close()
    return wins


@pytest.mark.parametrize("env_id", ["Arm6RBallGraspEEDelta-v0", "Arm6RBallGraspJointDelta-v0",
                                    "Arm6RBallPlaceJointDelta-v0"])
def test_the_closed_loop_planners_settle_with_a_control_period_of_latency(env_id):
    """With the motors a control period late, a loop that steps the whole way left to its target
    rings (JointDelta, which adds its step to the commanded joints and reads the measured ones,
    grasped 3 and placed 0 of these 10 episodes so); the planner's loops settle and succeed."""
    assert _planner_successes(env_id, {"latency": 1}, range(200, 210)) >= 9


@pytest.mark.parametrize("env_id", ["Arm6RBallInterceptViaPoint-v0", "Arm6RBallInterceptViaSequence-v0"])
def test_the_intercept_planner_keeps_its_path_under_velocity_noise(env_id):
    """The ball rolls straight through the goal's foot: the intercept planner heads there while
    the ball is short of it, so noise on the observed velocity does not turn the catch (heading
    along the noisy velocity, ViaPoint caught 5 and ViaSequence 7 of these 10 episodes)."""
    assert _planner_successes(env_id, {"obs_velocity_noise": 0.01}, range(200, 210)) >= 9


def test_the_intercept_closed_loop_catches_under_latency_and_position_noise():
    """A control period late, EEDelta's hand comes down fast and stands a few millimetres low
    (its integral loop winds against the late commands): its palm stopped the ball short of the
    pads, and a ball caught off the pads' centre, 2 cm from H under 2 mm of position noise, read
    as not held, so the fingers let it go. The planner holds H ``CATCH_RISE`` above the ball's
    centre and takes a ball within ``HELD_RADIUS`` of H between closed fingers as held (with
    2 cm and no rise it caught 15 of these 20 episodes)."""
    assert _planner_successes("Arm6RBallInterceptEEDelta-v0", {"latency": 1, "obs_position_noise": 0.002},
                              range(200, 220)) >= 18


def test_the_one_shot_intercept_catches_balls_rolling_with_half_or_one_and_a_half_the_model_friction():
    """ViaSequence decides at reset, some 2 s before the catch: a ball with half the model's
    rolling friction comes ~90 ms early, one with 1.5x ~110 ms late. A late ball rolls into the
    closing fingers, an early one has gone through the pads, so the plan closes
    ``SEQUENCE_EARLY`` before the model's arrival: both ends of the mild range are caught
    (closing on the model's arrival caught 4 and 20 of these 20)."""
    env_id, seeds = "Arm6RBallInterceptViaSequence-v0", range(400, 420)
    slippery = _planner_successes(env_id, {"ball_rolling_friction_scale": 0.5}, seeds)
    sticky = _planner_successes(env_id, {"ball_rolling_friction_scale": 1.5}, seeds)
    assert slippery >= 13 and sticky >= 13, (slippery, sticky)


def test_a_signal_stops_the_robustness_run_keeping_every_finished_cell_and_the_same_command_goes_on(tmp_path):
    """SIGINT after the first cell is on disk: the run stops with 130 and names what it kept,
    the cells on disk are whole and finished, no table is written; the same command then runs
    only the cells left. (One job at a time used to run every cell before writing any, and a
    signal cut one cell short and went on with the next.)"""
    import signal
    import time

    out = tmp_path / "rob"
    cmd = [sys.executable, "-m", "arm6r_gym.apps.robustness", "--out", str(out), "--episodes", "10",
           "--factors", "action_position_noise", "--policies", "planner"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 600
    while not list(out.glob("cells/*.json")) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 130, err
    kept = sorted(out.glob("cells/*.json"))
    assert 1 <= len(kept) < 5 and f"{len(kept)} cells of this run kept" in err
    assert all(json.loads(p.read_text())["episodes"] == 10 for p in kept)
    assert not list(out.glob("cells/*.tmp")) and not (out / "robustness.json").exists()
    again = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert f"{5 - len(kept)} cells to run, {len(kept)} already done" in again.stderr
    assert len(json.loads((out / "robustness.json").read_text())["cells"]) == 5


def test_eval_randomize_and_the_robustness_table_at_a_small_size(tmp_path):
    from arm6r_gym.apps import cli
    from arm6r_gym.apps.robustness import main as robustness

    out = tmp_path / "e.json"
    assert cli.main(["eval", "--episodes", "2", "--randomize", "mild", "--json", str(out), "--no-progress"]) == 0
    report = json.loads(out.read_text())
    assert report["env_kwargs"] == {"randomize": "mild"} and report["episodes"] == 2
    assert cli.main(["eval", "--episodes", "1", "--randomize", "mild", "--env-kwargs", "{randomize: none}"]) == 2
    assert robustness(["--out", str(tmp_path / "rob"), "--episodes", "2", "--factors", "action_position_noise",
                       "--policies", "planner,sac_viapoint_dense"]) == 0
    data = json.loads((tmp_path / "rob" / "robustness.json").read_text())
    conditions = [c["condition"] for c in data["cells"]]
    assert conditions == [c for c in ["nominal", "action_position_noise mild", "action_position_noise strong",
                                      "all mild", "all strong"]
                          for _ in range(2)]
    nominal = [c for c in data["cells"] if c["condition"] == "nominal"]
    assert all(c["success_rate"] == 1.0 for c in nominal), "the fixed world: both succeed"
    assert (tmp_path / "rob" / "robustness.png").stat().st_size > 10_000
    assert "| action_position_noise strong | [0, 0.005] |" in (tmp_path / "rob" / "robustness.md").read_text()
    assert robustness(["--out", str(tmp_path / "rob"), "--episodes", "2", "--factors", "action_position_noise"]) == 0, \
        "resumes: the cells done are read back"
    assert robustness(["--out", str(tmp_path / "x"), "--factors", "camera_yaw"]) == 2

"""The motion pipeline: plan (pure) then execute at the servo rate, so what the planner
promises reaches the joints; the torque meter; the observation table; action-mode options."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import arm6r_gym  # noqa: F401
from arm6r_gym import UnreachablePose
from arm6r_gym.agents import PlannerPolicy
from arm6r_gym.apps.experiments import scenario_from_seed, torque_metrics
from arm6r_gym.envs import observation
from arm6r_gym.envs.robot import Motion
from arm6r_gym.trajectory import plan

#: Setpoints track the plan within this RMS joint error (rad) at the servo rate.
TRACKING_RMS_BOUND = 0.005


def _via_sequence_episode(method: str, seed: int = 3, **kwargs):
    env = gym.make("Arm6RBallGraspViaSequence-v0", interpolation=method, **kwargs)
    base = env.unwrapped
    obs, _ = env.reset(seed=seed)
    action, _ = PlannerPolicy(env).predict(obs)
    _, durations = base.action_mode.decode(action)
    with base.sim.recording() as rec:           # every physics step: torques, velocities, setpoints
        _, _, _, _, info = env.step(action)
    env.close()
    return rec, info, rec["setpoints"], durations, base.sim.physics_dt


def test_via_sequence_setpoints_follow_the_plan_every_physics_step_and_the_polynomials_differ():
    dt = 1 / 240
    result = {}
    for method in ("cubic", "quintic"):
        rec, info, setpoints, durations, dt = _via_sequence_episode(method)
        n_path = int(round(float(np.sum(durations)) / dt))
        # one setpoint per physics step along the path (the servo rate), not one per 50 ms
        assert len(setpoints) >= n_path
        steps = np.abs(np.diff(setpoints[:n_path], axis=0)).max()
        assert steps < 0.01, "consecutive setpoints are 1/240 s apart on a smooth plan"
        assert info["tracking_error"] < TRACKING_RMS_BOUND and info["is_success"]
        t = dt * np.arange(1, n_path + 1)
        result[method] = torque_metrics(rec["torques"][:n_path], rec["qd"][:n_path], t,
                                        np.cumsum(durations)[:-1], dt)
    # the source's claim now holds inside the env: the cubic's acceleration jumps at the
    # via-points shake the motors, the quintic's continuous acceleration does not
    ratio = result["cubic"]["torque_step_at_vias"] / result["quintic"]["torque_step_at_vias"]
    assert ratio >= 5, result
    assert result["quintic"]["peak_torque"] < 5.0, "no setpoint staircase: the peak is the arm's weight"


def test_the_50ms_staircase_is_still_available_for_comparison():
    rec, info, setpoints, durations, dt = _via_sequence_episode("quintic", setpoint_period=0.05)
    n_path = int(round(float(np.sum(durations)) / dt))
    path = setpoints[:n_path]
    changes = np.flatnonzero(np.any(np.diff(path, axis=0) != 0, axis=1)) + 1
    assert len(changes) < n_path / 6, "a new setpoint every 12 physics steps, not every step"
    assert set(np.diff(changes)) == {12}
    t = dt * np.arange(1, n_path + 1)
    coarse = torque_metrics(rec["torques"][:n_path], rec["qd"][:n_path], t, np.cumsum(durations)[:-1], dt)
    assert coarse["max_torque_step"] > 1.0                          # the staircase shakes the arm


@pytest.mark.parametrize("mode", ["ViaPoint", "ViaSequence", "EEDelta"])
def test_info_reports_what_the_motors_did_and_agrees_with_a_recording(mode):
    # ViaSequence executes two motions (path, lift) and holds between them: info covers all of it
    env = gym.make(f"Arm6RBallGrasp{mode}-v0")
    base = env.unwrapped
    obs, _ = env.reset(seed=5)
    action, _ = PlannerPolicy(env).predict(obs)
    with base.sim.recording() as rec:
        _, _, _, _, info = env.step(action)
    tau, qd = rec["torques"], rec["qd"]
    assert info["peak_torque"] == pytest.approx(np.abs(tau).max())
    assert info["peak_torque_step"] == pytest.approx(np.abs(np.diff(tau, axis=0)).max())
    assert info["work"] == pytest.approx(np.sum(np.abs(tau * qd)) * base.sim.physics_dt)
    # simulated time and recorded physics steps agree
    assert len(tau) == pytest.approx(info["sim_time"] / base.sim.physics_dt, abs=1)
    env.close()


def test_plan_through_is_pure_and_execute_runs_it():
    env = gym.make("Arm6RBallGraspViaSequence-v0")
    base = env.unwrapped
    env.reset(seed=1)
    robot = base.robot
    sc = scenario_from_seed(1)
    state = base.sim.scene.save_state()
    q_before = robot.joints()[0]
    poses = [base.arm.fk(q) for q in sc.q_via[1:]]
    motion = robot.plan_through(poses, np.diff(sc.times))
    assert isinstance(motion, Motion)
    np.testing.assert_allclose(robot.joints()[0], q_before)          # nothing moved
    assert base.sim.time == 0.0
    np.testing.assert_allclose(motion.q_via[1:], sc.q_via[1:], atol=1e-9)
    stats = robot.execute(motion, settle=0.5)
    np.testing.assert_allclose(robot.joints()[0], sc.q_via[-1], atol=5e-3)
    assert stats.sim_time == pytest.approx(3.5)
    with pytest.raises(UnreachablePose):
        robot.plan_through([base.arm.pose(3.0, 0, 0, 0, 0, 0)], [1.0])
    base.sim.scene.restore_state(state)
    env.close()


def test_spline_planner_is_c2_with_rest_at_both_ends_and_beats_the_quintic_on_jerk():
    sc = scenario_from_seed(0)
    spline = plan(sc.q_via, sc.times, method="spline", dt=0.01)
    quintic = plan(sc.q_via, sc.times, method="quintic", dt=0.01)
    np.testing.assert_allclose(spline.at(sc.times)[0], sc.q_via, atol=1e-12)
    np.testing.assert_allclose(spline.at(sc.times[[0, -1]])[1], 0.0, atol=1e-12)     # rest at both ends
    for t in sc.times[1:-1]:                                                          # C² at the via-points
        for d in (0, 1, 2):
            np.testing.assert_allclose(spline.evaluate(t, "left")[d], spline.evaluate(t, "right")[d], atol=1e-9)
    t_fine = np.linspace(sc.times[0], sc.times[-1], 3001)
    assert np.abs(spline.evaluate(t_fine)[3]).max() < np.abs(quintic.evaluate(t_fine)[3]).max()
    # an independent truth: SciPy's own evaluation of the same spline
    from scipy.interpolate import CubicSpline

    ref = CubicSpline(sc.times, sc.q_via, bc_type="clamped")
    np.testing.assert_allclose(spline.at(t_fine)[0], ref(t_fine), atol=1e-12)
    np.testing.assert_allclose(spline.at(t_fine)[2], ref(t_fine, 2), atol=1e-9)


@pytest.mark.parametrize("mode", ["ViaPoint", "ViaSequence"])
def test_spline_interpolation_in_the_envs(mode):
    env = gym.make(f"Arm6RBallGrasp{mode}-v0", interpolation="spline")
    policy = PlannerPolicy(env)
    wins = 0
    for seed in range(5):
        obs, _ = env.reset(seed=200 + seed)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            done = term or trunc
        wins += info["is_success"]
    env.close()
    assert wins == 5


def test_observation_table_is_the_layout_of_the_vector():
    env = gym.make("Arm6RBallGraspEEDelta-v0")
    base = env.unwrapped
    obs, _ = env.reset(seed=4)
    o = obs["observation"]
    assert o.shape == (observation.SIZE,) and env.observation_space["observation"].shape == o.shape
    s = observation.SLICES
    # each named slice holds what the simulator's own frames say
    np.testing.assert_allclose(o[s["hand"]], base.sim.scene.hand_pose()[:3, 3], atol=1e-6)
    np.testing.assert_allclose(o[s["ball"]], obs["achieved_goal"], atol=1e-7)
    np.testing.assert_allclose(o[s["ball_from_hand"]], o[s["ball"]] - o[s["hand"]], atol=1e-6)
    np.testing.assert_allclose(o[s["joints"]], base.sim.scene.joint_state()[0], atol=1e-6)
    assert o[s["opening"]][0] == pytest.approx(base.sim.scene.gripper_opening(), abs=1e-6)
    np.testing.assert_allclose(env.observation_space["observation"].high, observation.bounds())
    table = observation.markdown_table()
    assert "| 22-24 | `ball` |" in table and table.count("\n") == len(observation.FIELDS) + 1
    env.close()


@pytest.mark.parametrize("env_id,kwargs,name", [
    ("Arm6RBallGraspJointDelta-v0", {"frame": "moon"}, "frame"),
    ("Arm6RBallGraspEEDelta-v0", {"n_points": 2}, "n_points"),
    ("Arm6RBallGraspViaPoint-v0", {"action_mode_kwargs": {"durration": 1.0}}, "durration"),
    ("Arm6RBallGraspViaSequence-v0", {"n_points": 0}, "n_points"),
    ("Arm6RBallGraspViaPoint-v0", {"frame": "moon"}, "frame"),
])
def test_action_mode_options_are_validated(env_id, kwargs, name):
    with pytest.raises((TypeError, ValueError), match=name):
        gym.make(env_id, **kwargs)


def test_action_mode_kwargs_reach_the_mode():
    env = gym.make("Arm6RBallGraspViaPoint-v0", action_mode_kwargs={"duration": 1.5, "settle": 0.2})
    mode = env.unwrapped.action_mode
    assert (mode.duration, mode.settle) == (1.5, 0.2)
    env.close()
    env = gym.make("Arm6RBallGraspViaSequence-v0", n_points=2)
    assert env.action_space.shape == (10,)
    env.close()


@pytest.mark.parametrize("mode", ["EEDelta", "JointDelta"])
def test_low_level_ramp_lowers_torque_steps(mode):
    # one target per control period either way; the ramp feeds it as a straight line over
    # the period (a setpoint every physics step) instead of a jump at its start
    steps = {}
    for ramp in (True, False):
        env = gym.make(f"Arm6RBallGrasp{mode}-v0", servo_ramp=ramp)
        policy = PlannerPolicy(env)
        obs, _ = env.reset(seed=0)
        peaks = []
        for _ in range(30):
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            peaks.append(info["peak_torque_step"])
        steps[ramp] = float(np.mean(peaks))
        env.close()
    assert steps[True] < 0.5 * steps[False], steps


def test_the_docs_observation_table_is_generated_from_the_same_table():
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("docs_conf", root / "docs" / "conf.py")
    conf = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conf)
    assert conf.generated_pages()["observation.md"] == observation.markdown_table()
    page = (root / "docs" / "environments" / "ball-grasp.md").read_text()
    assert "_generated/observation.md" in page and "| 22-24 | `ball` |" in conf.generated_pages()["observation.md"]

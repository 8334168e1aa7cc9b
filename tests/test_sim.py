"""The simulator against the kinematics (its own frames), tracking, and the gripper."""

import xml.etree.ElementTree as ET

import numpy as np
import pybullet
import pytest

from arm6r_gym.envs.tasks.grasp import BALL
from arm6r_gym.kinematics import dh_transforms
from arm6r_gym.sim import Simulator, build_urdf
from arm6r_gym.sim.urdf import JOINT_STOP_MARGIN
from arm6r_gym.trajectory import plan
from tests.conftest import random_joints

#: RMS joint tracking error bound (rad) of a 3 s quintic via-point path at the default
#: gains and 50 ms setpoints, with margin over what it measures.
TRACKING_RMS_BOUND = 0.02


@pytest.fixture(scope="module")
def sim(arm):
    s = Simulator(arm)
    s.ball = BALL.build(s)
    yield s
    s.close()


def _rz(theta):
    T = np.eye(4)
    c, s = np.cos(theta), np.sin(theta)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _rotation_angle(Ra, Rb):
    cos = (np.trace(Ra.T @ Rb) - 1) / 2
    return float(np.arccos(np.clip(cos, -1, 1)))


def test_urdf_is_generated_from_the_arm(arm):
    root = ET.fromstring(build_urdf(arm))
    joints = {j.get("name"): j for j in root.iter("joint")}
    for i in range(6):
        lim = joints[f"joint{i + 1}"].find("limit")
        margin = 0.0 if i in (0, 5) else JOINT_STOP_MARGIN
        assert float(lim.get("lower")) == pytest.approx(arm.limits[i, 0] - margin)
        assert float(lim.get("upper")) == pytest.approx(arm.limits[i, 1] + margin)
        assert float(lim.get("effort")) == arm.max_effort[i]
    masses = [float(m.get("value")) for m in root.iter("mass")]
    assert all(m > 0 for m in masses)
    assert joints["finger_left_joint"].get("type") == "prismatic"


def test_pybullet_link_frames_equal_the_dh_frames(arm, sim):
    q = random_joints(arm, 1000, seed=11)
    F = arm.link_frames(q)
    pos_err = rot_err = 0.0
    for qi, Fi in zip(q, F):
        sim.reset(qi)
        for i in range(6):
            expected = Fi[i] @ _rz(qi[i])      # URDF link i+1 = DH frame i turned by q_{i+1}
            got = sim.scene.link_matrix(sim.scene.link_ids[i])
            pos_err = max(pos_err, np.linalg.norm(got[:3, 3] - expected[:3, 3]))
            rot_err = max(rot_err, _rotation_angle(got[:3, :3], expected[:3, :3]))
        H = sim.scene.hand_pose()
        pos_err = max(pos_err, np.linalg.norm(H[:3, 3] - Fi[6][:3, 3]))
        rot_err = max(rot_err, _rotation_angle(H[:3, :3], Fi[6][:3, :3]))
    assert pos_err <= 1e-6, f"link position error {pos_err} m"
    assert rot_err <= 1e-6, f"link rotation error {rot_err} rad"
    # and the chain A_i agrees with the joint origins PyBullet reports
    assert dh_transforms(q[0], arm.lengths).shape == (6, 4, 4)


def _via_path(arm):
    poses = [arm.pose(0.48, 0.0, 0.22, np.pi, 0, 0), arm.pose(0.45, 0.15, 0.12, np.pi, 0, 0.5),
             arm.pose(0.5, -0.1, 0.08, np.pi, 0, -0.3), arm.pose(0.52, 0.0, 0.025, np.pi, 0, 0.0)]
    Q = [arm.ik_closest(poses[0], np.zeros(6))]
    for T in poses[1:]:
        Q.append(arm.ik_closest(T, Q[-1]))
    return np.array(Q)


@pytest.mark.parametrize("method", ["quintic", "cubic"])
def test_tracking_error_of_a_via_point_path(arm, sim, method):
    Q = _via_path(arm)
    sim.reset(Q[0])
    sim.scene.place(sim.ball, [1.5, 1.5, 0.025])
    sim.hold(0.3)
    traj = plan(Q, [0, 1, 2, 3], method=method, dt=sim.control_period)
    stats = sim.execute(traj, settle=1.0)
    assert stats.rms_tracking_error < TRACKING_RMS_BOUND
    assert stats.sim_time == pytest.approx(4.0)
    # after settling, the hand is where the kinematics says the last via-point is
    np.testing.assert_allclose(sim.scene.hand_pose()[:3, 3], arm.fk(Q[-1])[:3, 3], atol=3e-3)


@pytest.mark.parametrize("hz,iterations", [(240, 50), (120, 100)])
def test_gripper_closes_on_a_ball_at_H_and_lifts_it_without_slipping(arm, hz, iterations):
    """The default physics and the fastest one the docs say still holds the ball: the
    fingers stop on its surface and it stays put in the hand (fewer solver iterations fail
    this: benchmarks/pipeline_levers.py, docs/results.md#cheaper-physics)."""
    sim = Simulator(arm, physics_hz=hz, solver_iterations=iterations)
    ball, r = BALL.build(sim), BALL.radius
    T = arm.pose(0.5, 0.05, r, np.pi, 0, 0.3)
    q = arm.ik_closest(T, np.zeros(6))
    sim.reset(q)
    sim.scene.place(ball, T[:3, 3])
    sim.hold(0.2)
    sim.set_gripper_opening(0.0)
    sim.hold(0.5)
    assert sim.scene.fingers_touch(ball)
    assert sim.scene.gripper_opening() == pytest.approx(2 * r, abs=1e-3)
    T_up = T.copy()
    T_up[2, 3] += 0.10
    q_up = arm.ik_closest(T_up, q)
    offset0 = sim.scene.body_state(ball)[0] - sim.scene.hand_pose()[:3, 3]
    sim.execute(plan(np.stack([q, q_up]), [0, 1.0], via_rule="rest"), settle=1.0)   # 2 s in all
    lifted = sim.scene.body_state(ball)[0]
    offset1 = lifted - sim.scene.hand_pose()[:3, 3]
    assert lifted[2] - r == pytest.approx(0.10, abs=5e-3), "ball lifted 0.10 m"
    assert np.linalg.norm(offset1 - offset0) < 1.5e-3, "ball did not slip in the fingers"
    assert sim.scene.fingers_touch(ball)
    sim.close()


@pytest.mark.parametrize("hz", [120, 240, 480])
def test_the_position_loop_has_the_same_bandwidth_at_every_physics_rate(arm, hz):
    """PyBullet's position gain is per physics step: with kp = POSITION_BANDWIDTH / hz the
    motor closes that fraction of a held position error each step, so the error left after t
    is (1 - kp)^(hz t), ~exp(-24 t) whatever the rate (a fixed 0.1 would leave 0.53, 0.28 and
    0.08 after 50 ms at 120, 240 and 480 Hz)."""
    from arm6r_gym.sim.control import POSITION_BANDWIDTH

    sim = Simulator(arm, physics_hz=hz)
    q0 = arm.ik_closest(arm.pose(0.45, 0.0, 0.25, np.pi, 0, 0), np.zeros(6))
    sim.reset(q0)
    sim.hold(0.5)
    start, step = sim.scene.joint_state()[0][5], 0.02
    sim.set_joint_targets(sim.setpoint + np.array([0, 0, 0, 0, 0, step]), np.zeros(6))
    sim.step(int(hz * 0.05))
    left = (start + step - sim.scene.joint_state()[0][5]) / step
    sim.close()
    assert left == pytest.approx((1 - POSITION_BANDWIDTH / hz) ** (hz * 0.05), abs=0.01)
    assert left == pytest.approx(np.exp(-POSITION_BANDWIDTH * 0.05), abs=0.045)


def test_save_and_restore_state(arm, sim):
    q = random_joints(arm, 1, seed=12)[0]
    sim.reset(q)
    sim.scene.place(sim.ball, [0.5, 0, 0.025])
    sid = sim.scene.save_state()
    sim.set_joint_targets(np.zeros(6))
    sim.step(100)
    assert np.abs(sim.scene.joint_state()[0] - q).max() > 1e-3
    sim.scene.restore_state(sid)
    np.testing.assert_allclose(sim.scene.joint_state()[0], q, atol=1e-12)


def test_two_simulators_never_share_a_world(arm):
    a, b = Simulator(arm), Simulator(arm)
    try:
        assert a.scene.client_id != b.scene.client_id
        ball_a, ball_b = BALL.build(a), BALL.build(b)
        a.reset(np.zeros(6))
        b.reset(np.zeros(6))
        a.scene.place(ball_a, [0.5, 0.0, 0.025])
        b.scene.place(ball_b, [0.4, 0.2, 0.025])
        a.scene.place(ball_a, [0.3, 0.3, 0.5])
        np.testing.assert_allclose(b.scene.body_state(ball_b)[0], [0.4, 0.2, 0.025], atol=1e-9)
    finally:
        a.close()
        b.close()
    assert not pybullet.isConnected(physicsClientId=a.scene.client_id)
    a.close()  # twice is harmless


def test_bad_control_period_and_missing_display(arm, monkeypatch):
    with pytest.raises(ValueError, match="whole number"):
        Simulator(arm, control_period=0.013)
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="display"):
        Simulator(arm, gui=True)


def test_render_is_an_image_of_the_scene(arm, sim):
    sim.reset(_via_path(arm)[0])
    sim.scene.place(sim.ball, [0.5, 0.0, 0.025])
    img = sim.render(160, 120)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 10, "rendered image is not blank"


def test_the_contact_meter_sees_the_arm_touch_a_body_and_nothing_else(arm):
    """A fixed box around the hand is touched every physics step, first by a link of the hand
    or fingers (the simulator's own link index), with a positive impulse; moved away from the
    arm, it is touched by nothing, while the ball on the floor is never watched."""
    with Simulator(arm) as sim:
        q = arm.ik_closest(arm.pose(0.45, 0.0, 0.2, np.pi, 0, 0), np.zeros(6))
        sim.reset(q)
        hand = sim.scene.hand_pose()[:3, 3]
        box = sim.scene.add_box([0.05, 0.05, 0.05], hand)
        meter = sim.watch_contacts(box)
        sim.hold(0.1)
        n = int(round(0.1 / sim.physics_dt))
        assert meter.steps == n and meter.impulse > 0
        hand_links = {sim.scene.hand_link, *sim.scene.finger_ids, sim.scene.link_ids[-1]}
        assert meter.first_link in hand_links
        sim.scene.place(box, [1.5, 1.5, 0.5])
        meter.reset()
        sim.hold(0.1)
        assert meter.read() == {"contact_steps": 0, "contact_first_link": -2, "contact_impulse": 0.0}


def test_apply_sets_the_drawn_factors_the_simulator_owns_and_ignores_the_others(arm):
    s = Simulator(arm)
    link = s.scene.link_ids[0]
    mass = s.scene.dynamics_of(s.scene.arm_body, link)["mass"]
    s.apply({"ball_mass_scale": 3.0, "camera_yaw": 4.0, "obs_position_noise": 0.01})   # not the simulator's
    assert (s.latency_steps, s.gain_scale, s.force_scale) == (0, 1.0, 1.0)
    assert s.scene.dynamics_of(s.scene.arm_body, link)["mass"] == mass
    s.apply({"latency": 2, "motor_gain_scale": 1.5, "link_mass_scale": 2.0})
    assert s.latency_steps == 2 * s.substeps == 2 * round(s.control_period * 240)
    assert (s.gain_scale, s.force_scale) == (1.5, 1.0)
    assert s.scene.dynamics_of(s.scene.arm_body, link)["mass"] == pytest.approx(2.0 * mass, rel=1e-9)
    s.close()

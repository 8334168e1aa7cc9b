"""The parallel-axes family (arm6r_gym.kinematics.family): the UR presets' FK and IK against
independent oracles (Universal Robots' analytic C++ solver `ur-analytic-ik`, Robotics Toolbox's
DH models, a DH chain written here), the source's arm as a member of the family, the singular
families, the presets' files and URDFs."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from arm6r_gym import Arm6R, kinematics
from arm6r_gym.kinematics.family import FamilyDH, family_fk, family_ik_batch
from arm6r_gym.robot import PRESETS, preset_path

UR = ("ur3e", "ur5e", "ur10e")


def _wrap(q):
    return (np.asarray(q) + np.pi) % (2 * np.pi) - np.pi


def _dh_chain(q, d, a, alpha):
    """A plain standard-DH chain, written out here, independent of the package's."""
    T = np.eye(4)
    for i in range(6):
        ct, st, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(alpha[i]), np.sin(alpha[i])
        T = T @ np.array([[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st],
                          [0, sa, ca, d[i]], [0, 0, 0, 1]])
    return T


def _tz(z):
    T = np.eye(4)
    T[2, 3] = z
    return T


def _same_sets(A, B, tol=1e-7) -> bool:
    """Two solution sets equal after wrapping angles into [-pi, pi)."""
    A, B = _wrap(np.asarray(A).reshape(-1, 6)), _wrap(np.asarray(B).reshape(-1, 6))
    if len(A) != len(B):
        return False

    def covered(X, Y):
        return all(np.min(np.abs(_wrap(Y - x)).max(axis=1)) < tol for x in X)

    return covered(A, B) and covered(B, A)


@pytest.mark.parametrize("name", UR)
def test_ur_fk_matches_ur_analytic_ik_and_a_dh_chain(name):
    uik = pytest.importorskip("ur_analytic_ik")
    arm = Arm6R.preset(name)
    oracle = getattr(uik, name)
    d, a, alpha = arm.dh_table()
    rng = np.random.default_rng(1)
    for q in rng.uniform(-2 * np.pi, 2 * np.pi, (200, 6)):
        H = arm.fk(q)
        flange = H @ _tz(-arm.dh.tool)
        assert np.abs(flange - oracle.forward_kinematics(*q)).max() < 1e-12
        assert np.abs(H - _dh_chain(q, d, a, alpha)).max() < 1e-12


@pytest.mark.parametrize("name", UR)
def test_ur_fk_matches_robotics_toolbox(name):
    rtb = pytest.importorskip("roboticstoolbox")
    arm = Arm6R.preset(name)
    d, a, alpha = arm.dh_table()
    robot = rtb.DHRobot([rtb.RevoluteDH(d=d[i], a=a[i], alpha=alpha[i]) for i in range(6)])
    q = np.random.default_rng(2).uniform(-np.pi, np.pi, (100, 6))
    for qi in q:
        assert np.abs(robot.fkine(qi).A - arm.fk(qi)).max() < 1e-12


@pytest.mark.parametrize("name", UR)
def test_ur_ik_same_solution_sets_as_ur_analytic_ik_on_10000_poses(name):
    """10,000 random poses (FK of random joints): the family solver's in-limit branches are the
    C++ solver's solutions, after wrapping, and each reproduces its pose to 1e-9 m."""
    uik = pytest.importorskip("ur_analytic_ik")
    arm = Arm6R.preset(name)
    oracle = getattr(uik, name)
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (10_000, 6))
    H = arm.fk(q)
    Q, valid = arm.ik_batch(H)
    err = np.abs(arm.fk(Q) - H[:, None]).max(axis=(-1, -2))
    assert err[valid].max() <= 1e-9
    assert valid.any(axis=1).all()
    flange = H @ _tz(-arm.dh.tool)
    mismatched = [i for i in range(len(q)) if not _same_sets(Q[i][valid[i]], oracle.inverse_kinematics(flange[i]))]
    assert not mismatched, f"{len(mismatched)} poses differ, first {mismatched[:5]}"
    counts = valid.sum(axis=1)
    assert (counts == 8).mean() > 0.5           # most random poses have all eight branches


def test_source_arm_as_a_family_member_matches_the_source_solver():
    """The source's arm (d4 = d5 = 0, a link a4 = L4, alpha4 = -90, alpha5 = +90) through the
    family solver: the same valid branches and joints as the source's own solver."""
    arm = Arm6R.default()
    dh = FamilyDH.source(arm.lengths)
    rng = np.random.default_rng(4)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (5000, 6))
    T = arm.fk(q)
    assert np.abs(family_fk(q, dh) - T).max() < 1e-13
    Q, _, valid = family_ik_batch(T, dh, arm.limits)
    res = kinematics.ik_batch(T, arm.lengths, arm.limits)
    assert (valid == res.valid).all()
    assert np.abs(_wrap(Q - res.q))[valid].max() < 1e-9


def test_least_joint_change_follows_a_reference_past_a_turn():
    """A UR joint turns ±360°: the closest solution to a reference near q (joints past ±π)
    is q itself, not its wrapped twin."""
    arm = Arm6R.preset("ur5e")
    rng = np.random.default_rng(5)
    for _ in range(200):
        q = rng.uniform(-2 * np.pi + 0.1, 2 * np.pi - 0.1, 6)
        got = arm.ik_closest(arm.fk(q), q + rng.normal(0, 1e-3, 6))
        assert np.abs(got - q).max() < 1e-7


def test_wrist_singular_family_keeps_the_reference_split():
    """q5 = 0 puts the approach axis along joints 2-4: q234 and q6 trade freely. The chosen
    member reproduces the pose, is in limits and keeps the reference's q2 + q3 + q4."""
    arm = Arm6R.preset("ur5e")
    rng = np.random.default_rng(6)
    for _ in range(20):
        q = rng.uniform(-2.5, 2.5, 6)
        q[4] = 0.0
        T = arm.fk(q)
        Q, branches = arm.ik(T, q_ref=q, return_branches=True)
        assert len(Q) >= 1 and np.all(np.isfinite(Q))
        assert np.abs(arm.fk(Q) - T).max() < 1e-9
        best = arm.ik_closest(T, q)
        assert np.abs(best - q).max() < 1e-6


def test_shoulder_offset_leaves_a_cylinder_unreachable():
    """With a shoulder offset d4 the frame-5 origin can not come nearer the base axis than d4:
    such a pose is refused with a reason, never NaN."""
    arm = Arm6R.preset("ur5e")
    T = arm.pose(0.0, 0.0, 0.4, np.pi, 0.0, 0.0)
    with pytest.raises(kinematics.UnreachablePose):
        arm.ik_closest(T, np.zeros(6))
    Q, valid = arm.ik_batch(T[None])
    assert not valid.any() and np.all(np.isfinite(Q))


@pytest.mark.parametrize("name", PRESETS)
def test_presets_load_and_name_their_joints(name):
    arm = Arm6R.preset(name)
    assert preset_path(name).is_file()
    assert len(arm.joint_names) == 6
    if name != "source":
        assert arm.joint_names[0] == "shoulder_pan_joint"
        assert np.allclose(np.degrees(arm.limits), [[-360, 360]] * 6)


#: Universal Robots' published limits, transcribed from their ROS 2 description
#: (github.com/UniversalRobots/Universal_Robots_ROS2_Description, config/NAME/joint_limits.yaml at
#: 2221ec0f, which cites each arm's User Manual v5.8 and UR's "Max. joint torques" article):
#: max_effort N·m and max_velocity deg/s, joints 1-6.
UR_PUBLISHED = {
    "ur3e": ((54, 54, 28, 9, 9, 9), (180, 180, 180, 360, 360, 360)),
    "ur5e": ((150, 150, 150, 28, 28, 28), (180,) * 6),
    "ur10e": ((330, 330, 150, 54, 54, 54), (120, 120, 180, 180, 180, 180)),
}


@pytest.mark.parametrize("name", UR)
def test_preset_torques_and_speeds_are_universal_robots_published_values(name):
    arm = Arm6R.preset(name)
    effort, speed = UR_PUBLISHED[name]
    assert arm.max_effort == pytest.approx(effort, abs=1e-9)
    assert np.degrees(arm.max_velocity) == pytest.approx(speed, abs=0.01)
    assert f"config/{name}/joint_limits.yaml" in preset_path(name).read_text()      # the source is cited


def test_a_family_file_outside_the_family_is_refused(tmp_path):
    text = preset_path("ur5e").read_text().replace("a: [0, -0.425", "a: [0.1, -0.425")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"key 'dh.a\[0\]'.*parallel-axes"):
        Arm6R.from_yaml(path)
    path.write_text(preset_path("ur5e").read_text().replace("alpha_deg: [90, 0, 0, 90", "alpha_deg: [90, 0, 0, 45"))
    with pytest.raises(ValueError, match=r"dh.alpha_deg\[3\]"):
        Arm6R.from_yaml(path)


def test_unknown_preset_names_the_presets():
    with pytest.raises(ValueError, match="ur5e"):
        Arm6R.preset("ur5")


@pytest.mark.parametrize("name", UR)
def test_preset_urdf_passes_check_urdf_and_matches_the_dh_model(name, tmp_path):
    """The URDF generated from a preset: urdfdom's check_urdf accepts it, and PyBullet's hand
    link at random joints sits where the DH model puts H."""
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    from arm6r_gym.sim.urdf import HAND_LINK, build_urdf

    arm = Arm6R.preset(name)
    path = tmp_path / f"{name}.urdf"
    path.write_text(build_urdf(arm))
    if shutil.which("check_urdf"):
        out = subprocess.run(["check_urdf", str(path)], capture_output=True, text=True)
        assert out.returncode == 0, out.stdout + out.stderr
        assert "Successfully Parsed XML" in out.stdout
    c = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        body = c.loadURDF(str(path), useFixedBase=True)
        names = {c.getJointInfo(body, j)[1].decode(): j for j in range(c.getNumJoints(body))}
        links = {c.getJointInfo(body, j)[12].decode(): j for j in range(c.getNumJoints(body))}
        ids = [names[n] for n in arm.joint_names]
        for q in np.random.default_rng(7).uniform(-np.pi, np.pi, (20, 6)):
            for j, v in zip(ids, q):
                c.resetJointState(body, j, v)
            pos, orn = c.getLinkState(body, links[HAND_LINK], computeForwardKinematics=True)[4:6]
            T = arm.fk(q)
            assert np.abs(np.array(pos) - T[:3, 3]).max() < 1e-6
            R = np.array(c.getMatrixFromQuaternion(orn)).reshape(3, 3)
            assert np.abs(R - T[:3, :3]).max() < 1e-6
    finally:
        c.disconnect()


# ----------------------------------------------------------------------------- the envs on a UR5e

_UR5E_IDS = [f"Arm6RBall{t}{m}-v0" for t in ("Grasp", "Place", "Intercept", "OverWall")
             for m in ("ViaPoint", "ViaSequence", "EEDelta", "JointDelta")]


@pytest.mark.parametrize("env_id", _UR5E_IDS)
def test_reference_policy_succeeds_on_a_ur5e(env_id):
    """A smoke check of what scripts measure over many episodes: the reference policy on a
    UR5e in every task and mode, two unseen episodes each."""
    import gymnasium as gym

    from arm6r_gym.agents import PlannerPolicy

    env = gym.make(env_id, robot="ur5e")
    try:
        assert env.spec.kwargs["robot"] == "ur5e" and env.unwrapped.robot_name == "ur5e"
        assert env.observation_space["observation"].contains(env.reset(seed=0)[0]["observation"])
        policy = PlannerPolicy(env)
        for seed in (424_242, 424_243):
            obs, info = env.reset(seed=seed)
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step(policy.predict(obs, deterministic=True)[0])
                done = terminated or truncated
            assert info["is_success"], (env_id, seed)
    finally:
        env.close()


def test_intercept_jointdelta_on_a_ur5e_steps_the_hand_first_and_catches_a_near_ball():
    """Seed 300050 of the intercept's JointDelta id: the ball rolls to a catch point near its
    start while the hand must turn by about a right angle. With the whole step scaled by the
    wrist's turn (the source's arm's rule) the hand crawls and comes over the catch point after
    the ball has passed; with the hand's step first (a UR preset's default) it catches it. The
    source's arm keeps the whole step."""
    import gymnasium as gym

    from arm6r_gym.agents import PlannerPolicy

    env = gym.make("Arm6RBallInterceptJointDelta-v0", robot="ur5e")
    try:
        results = {}
        for first in (True, False):
            policy = PlannerPolicy(env)
            assert policy.translation_first                      # on for a family arm
            policy.translation_first = first
            obs, info = env.reset(seed=300_050)
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step(policy.predict(obs, deterministic=True)[0])
                done = terminated or truncated
            results[first] = bool(info["is_success"])
        assert results == {True: True, False: False}
    finally:
        env.close()
    source = gym.make("Arm6RBallInterceptJointDelta-v0")
    try:
        assert not PlannerPolicy(source).translation_first
    finally:
        source.close()


def _closest_to_wall(c, arm_body, wall_body, n_links: int) -> float:
    """PyBullet's own least distance (m) between the arm's links and the wall."""
    points = [p for j in range(-1, n_links) for p in c.getClosestPoints(arm_body, wall_body, 1.0, linkIndexA=j)]
    return min(p[8] for p in points)


def test_over_the_wall_on_a_ur5e_draws_walls_clear_of_the_arm_at_the_ball():
    """The wall task on a UR5e: every drawn wall keeps the arm at the top-down grasp and lift
    poses of the ball clear of it by the task's margin, as PyBullet measures the simulated arm
    set to those joints (not the capsules the draw uses); without the arm's check a third of
    the draws would cut the arm."""
    import gymnasium as gym

    from arm6r_gym.envs.robot import top_down_pose
    from arm6r_gym.envs.tasks.wall import ARM_MARGIN, BallOverWallTask

    env = gym.make("Arm6RBallOverWallViaPoint-v0", robot="ur5e")
    try:
        u = env.unwrapped
        task, scene = u.task, u.sim.scene
        c = scene.client
        n_links = c.getNumJoints(scene.arm_body)
        for seed in range(12):
            env.reset(seed=seed)
            for dz in (0.0, task.lift_height):
                q = u.arm.ik_closest(top_down_pose(task.ball_start + [0.0, 0.0, dz], 0.0), u.q_home)
                for j, v in zip(scene.joint_ids, q):
                    c.resetJointState(scene.arm_body, j, v)
                assert _closest_to_wall(c, scene.arm_body, task.wall_body, n_links) >= ARM_MARGIN - 1e-6, seed
        # the draws of a task that knows no arm: many would come within the margin of the arm
        plain, rng = BallOverWallTask(None), np.random.default_rng(0)
        near = 0
        for _ in range(60):
            ball, wall = plain.draw(rng)
            near += not task.arm_at_ball.clear(task.arm_at_ball.postures(ball), wall.box())
        assert near >= 15
    finally:
        env.close()


def test_over_the_wall_draws_on_the_source_arm_are_those_without_the_arm_check():
    """On the source's arm the arm's check never redraws a wall: the balls and walls of a task
    checked against the arm are, draw for draw, those of a task without an arm."""
    from arm6r_gym.envs.tasks.wall import BallOverWallTask

    checked = BallOverWallTask(None)
    checked.check_reachable(Arm6R.default())
    assert checked.arm_at_ball is not None
    plain = BallOverWallTask(None)
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    for _ in range(300):
        (ball_a, wall_a), (ball_b, wall_b) = checked.draw(a), plain.draw(b)
        assert np.array_equal(ball_a, ball_b) and np.array_equal(wall_a.centre, wall_b.centre)
        assert wall_a.yaw == wall_b.yaw and wall_a.level == wall_b.level
    assert a.bit_generator.state == b.bit_generator.state


def test_robot_keyword_is_checked():
    import gymnasium as gym

    with pytest.raises(ValueError, match="robot must be one of 'source', 'ur3e', 'ur5e', 'ur10e', got 'ur5'"):
        gym.make("Arm6RBallGraspViaPoint-v0", robot="ur5")
    with pytest.raises(ValueError, match="not both"):
        gym.make("Arm6RBallGraspViaPoint-v0", robot="ur5e", robot_config=str(preset_path("ur5e")))


def test_a_model_records_its_robot_and_eval_refuses_another(tmp_path):
    """What `arm6r train` saves in every zip (trained_on.record: the robot and its arm) is
    checked by load_policy: a model of the UR5e is refused on the source's arm, naming both
    and the flag that overrides."""
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import SAC

    from arm6r_gym.agents.evaluate import load_policy
    from arm6r_gym.agents.train import TrainArgs, _env_kwargs
    from arm6r_gym.agents.trained_on import describe, record

    env_id = "Arm6RBallGraspViaPointDense-v0"
    ur = gym.make(env_id, robot="ur5e")
    src = gym.make(env_id)
    try:
        model = SAC("MultiInputPolicy", ur, policy_kwargs={"net_arch": [16]}, learning_starts=10_000,
                    buffer_size=100, device="cpu")
        record(model, describe(ur, env_id))
        path = tmp_path / "ur5e.zip"
        model.save(path)
        assert load_policy(str(path), ur, env_id=env_id) is not None
        with pytest.raises(ValueError, match="trained on the arm 'ur5e'.*, not this env's 'arm6r-source'.*: "
                                             "run it with --robot ur5e"):
            load_policy(str(path), src, env_id=env_id)
        assert load_policy(str(path), src, env_id=env_id, allow_env_mismatch=True) is not None
    finally:
        ur.close()
        src.close()
    assert _env_kwargs(None, TrainArgs(robot="ur5e", interpolation="quintic"), {})["robot"] == "ur5e"
    with pytest.raises(ValueError, match="contradicts --robot"):
        _env_kwargs(None, TrainArgs(robot="ur5e"), {"env_kwargs": {"robot": "ur10e"}})

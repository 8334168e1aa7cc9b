"""The ball-over-wall task: where its wall stands, what the contact meter reports against
PyBullet's own contact points, the success rule (no success after a wall contact), rewards
HER can recompute, the observation's wall rows against the simulator's body, the geometry's
distances against PyBullet's closest points, Gymnasium's checker on its eight ids, the
reference planner in every mode, and the options it refuses at make time."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pybullet
import pytest

import arm6r_gym
from arm6r_gym.agents import PlannerPolicy
from arm6r_gym.agents.wall_planner import OverWallPlanner
from arm6r_gym.envs.geometry import ArmShape, Box, point_box_distance, segment_box_distance
from arm6r_gym.envs.observation import ROBOT_FIELDS, SLICES, ObservationTable
from arm6r_gym.envs.robot import HOME_HAND_POSITION, top_down_pose
from arm6r_gym.envs.tasks.grasp import SpawnRegion
from arm6r_gym.envs.tasks.wall import PARKED, BallOverWallTask
from arm6r_gym.sim import Simulator

ROOT = Path(__file__).resolve().parents[1]
WALL_IDS = [i for i in arm6r_gym.ENV_IDS if i.startswith("Arm6RBallOverWall")]
TABLE = ObservationTable(ROBOT_FIELDS + BallOverWallTask.obs_fields)


def _quat_yaw(q) -> float:
    x, y, z, w = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _draws(n=300, seed=0, **kwargs):
    task = BallOverWallTask(**kwargs)
    rng = np.random.default_rng(seed)
    return task, [task.draw(rng) for _ in range(n)]


# ---------------------------------------------------------------------------- placement
def test_the_wall_stands_between_home_and_ball_clear_of_both_and_of_the_base():
    task, draws = _draws()
    home = np.array(HOME_HAND_POSITION)
    heights, levels = [], set()
    for ball, wall in draws:
        box = wall.box()
        t, w, h = 2 * wall.half_extents
        heights.append(h)
        levels.add(round(t, 6))
        assert 0.10 <= h <= 0.25 and w == pytest.approx(0.30) and wall.centre[2] == pytest.approx(h / 2)
        # clear of the ball (its centre, horizontally, lies at the ball's height inside the wall's)
        assert point_box_distance(ball, box) >= task.ball_clearance - 1e-9
        # clear of the home hand and of the base's axis
        assert point_box_distance([home[0], home[1], h / 2], box) >= task.home_clearance - 1e-9
        assert point_box_distance([0.0, 0.0, h / 2], box) >= task.base_clearance - 1e-9
        # across the line from home to the ball: the line crosses it, its thickness axis along the line
        along = (ball[:2] - home[:2]) / np.linalg.norm(ball[:2] - home[:2])
        assert segment_box_distance([home[0], home[1], h / 2], [ball[0], ball[1], h / 2], box) == 0.0
        axis = box.rotation[:2, 0]
        assert abs(axis[0] * along[1] - axis[1] * along[0]) < 1e-9
        assert -math.pi / 2 <= wall.yaw < math.pi / 2
    assert levels == {0.02, 0.03, 0.04, 0.05}
    assert min(heights) < 0.12 and max(heights) > 0.23          # the whole range is drawn


def test_reset_with_a_seed_places_the_same_wall_and_other_seeds_others():
    env = gym.make("Arm6RBallOverWallEEDelta-v0")
    walls = SLICES["ball"].start, TABLE.slices["wall_yaw"].stop
    first = env.reset(seed=7)[0]["observation"][slice(*walls)]
    env.reset(seed=8)
    again = env.reset(seed=7)[0]["observation"][slice(*walls)]
    other = env.reset(seed=9)[0]["observation"][slice(*walls)]
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)
    env.close()


def test_the_observation_holds_the_walls_pose_and_size_as_the_simulator_has_them():
    env = gym.make("Arm6RBallOverWallViaPoint-v0")
    base = env.unwrapped
    task, client = base.task, base.sim.scene.client_id
    assert base.obs_table.slices == TABLE.slices and TABLE.size == 38
    for name in ("joints", "hand", "opening", "ball", "ball_velocity", "ball_from_hand"):
        assert TABLE.slices[name] == SLICES[name]                        # the grasp's rows keep their indices
    for seed in range(5):
        o = env.reset(seed=seed)[0]["observation"]
        position, quaternion = pybullet.getBasePositionAndOrientation(task.wall_body, physicsClientId=client)
        full = pybullet.getCollisionShapeData(task.wall_body, -1, physicsClientId=client)[0][3]
        half = o[TABLE.slices["wall_half_extents"]]
        np.testing.assert_allclose(half[:2], np.array(full[:2]) / 2, atol=1e-6)
        np.testing.assert_allclose(o[TABLE.slices["wall"]][:2], position[:2], atol=1e-6)
        assert position[2] + full[2] / 2 == pytest.approx(2 * half[2], abs=1e-6)          # its top, above the floor
        assert o[TABLE.slices["wall"]][2] == pytest.approx(half[2], abs=1e-6)
        yaw = o[TABLE.slices["wall_yaw"]][0]
        assert math.sin(2 * (_quat_yaw(quaternion) - yaw)) == pytest.approx(0.0, abs=1e-6)
        for body in task.walls:
            if body != task.wall_body:
                assert pybullet.getBasePositionAndOrientation(body, physicsClientId=client)[0] == PARKED
    env.close()


# ---------------------------------------------------------------------------- contacts
def test_the_contact_info_is_what_pybullets_contact_points_say_every_physics_step():
    env = gym.make("Arm6RBallOverWallEEDelta-v0")
    base = env.unwrapped
    env.reset(seed=1)
    task, sim, scene = base.task, base.sim, base.sim.scene
    # the hand pressed down on the wall's top from above
    top = task.wall.centre + [0.0, 0.0, task.wall.half_extents[2]]
    hand_at = base.arm.ik_closest(base.arm.pose(*(top + [0.0, 0.0, 0.012]), np.pi, 0, 0), base.q_home)
    base.robot.reset(hand_at)
    target = base.arm.ik_closest(base.arm.pose(*(top - [0.0, 0.0, 0.03]), np.pi, 0, 0), hand_at)
    sim.set_joint_targets(target)
    steps, first, impulse = 0, None, 0.0
    for _ in range(30):
        sim.step(1)
        points = pybullet.getContactPoints(scene.arm_body, task.wall_body, physicsClientId=scene.client_id)
        if points:
            steps += 1
            first = points[0][3] if first is None else first
            impulse += sim.physics_dt * sum(p[9] for p in points)
    info = {}
    o = base.observe()["observation"]
    task.step_info({f.name: o[base.obs_table.slices[f.name]] for f in task.obs_fields}, info)
    assert steps > 0 and info["wall_contacts"] == steps and info["wall_first_link"] == first
    assert info["wall_impulse"] == pytest.approx(impulse, rel=1e-9) and info["wall_touched"]
    # the window starts again after the read; the episode's flag stays
    info = {}
    task.step_info({f.name: o[base.obs_table.slices[f.name]] for f in task.obs_fields}, info)
    assert info["wall_contacts"] == 0 and info["wall_first_link"] == -2 and info["wall_touched"]
    # a reset starts a new episode: untouched, nothing counted
    env.reset(seed=2)
    _, _, _, _, info = env.step(np.zeros(5, dtype=np.float32))
    assert info["wall_contacts"] == 0 and not info["wall_touched"] and info["wall_impulse"] == 0.0
    env.close()


def _direct_episode(env_id, seeds):
    """The first episode among ``seeds`` in which the grasp planner's direct path (no detour)
    touches the wall and still brings the ball to the goal: (rewards, achieved, desired, infos)."""
    env = gym.make(env_id)
    planner = PlannerPolicy(action_mode=env.unwrapped.action_mode, arm=env.unwrapped.arm)
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        rewards, achieved, infos, done = [], [], [], False
        while not done:
            obs, r, term, trunc, info = env.step(planner.predict(obs)[0])
            rewards.append(r), achieved.append(obs["achieved_goal"]), infos.append(info)
            done = term or trunc
        at_goal = np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]) <= env.unwrapped.task.distance_threshold
        if info["wall_touched"] and at_goal:
            env.close()
            return np.array(rewards), np.array(achieved), obs["desired_goal"], infos
    env.close()
    raise AssertionError(f"no episode of {env_id} touched the wall and lifted the ball over seeds {seeds}")


@pytest.mark.parametrize("env_id", ["Arm6RBallOverWallViaPoint-v0", "Arm6RBallOverWallViaPointDense-v0"])
def test_a_grasp_after_a_wall_contact_is_no_success_and_compute_reward_is_the_step_reward(env_id):
    rewards, achieved, desired, infos = _direct_episode(env_id, range(100000, 100010))
    env = gym.make(env_id)
    task = env.unwrapped.task
    last = infos[-1]
    assert last["wall_touched"] and not last["is_success"]
    assert len(infos) == 10                                  # never terminated: no success to end on
    desired = np.repeat(desired[None], len(rewards), axis=0)
    np.testing.assert_allclose(env.unwrapped.compute_reward(achieved, desired, np.array(infos)), rewards, atol=1e-6)
    for a, r, info in zip(achieved, rewards, infos):
        assert env.unwrapped.compute_reward(a, desired[0], info) == pytest.approx(r, abs=1e-6)
    np.testing.assert_array_equal(task.is_success(achieved, desired, np.array(infos)),
                                  [i["is_success"] for i in infos])
    if task.reward_type == "sparse":
        assert rewards[-1] == -1.0
        # the same transition relabelled as untouched is a success (HER reads the flag from info)
        assert task.compute_reward(achieved[-1], desired[-1], {**last, "wall_touched": False}) == 0.0
    else:
        touching = [i for i in infos if i["wall_contacts"] > 0][0]
        calm = {**touching, "wall_contacts": 0}
        assert (task.compute_reward(achieved[0], desired[0], calm)
                - task.compute_reward(achieved[0], desired[0], touching)) == pytest.approx(task.contact_weight)
    env.close()


# ---------------------------------------------------------------------------- geometry
def _capsule(client, a, b, radius):
    length = float(np.linalg.norm(b - a))
    z = (b - a) / length
    axis = np.cross([0.0, 0.0, 1.0], z)
    angle = math.atan2(np.linalg.norm(axis), z[2])
    axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-9 else np.array([1.0, 0.0, 0.0])
    shape = pybullet.createCollisionShape(pybullet.GEOM_CAPSULE, radius=radius, height=length, physicsClientId=client)
    return pybullet.createMultiBody(0, shape, -1, ((a + b) / 2).tolist(),
                                    pybullet.getQuaternionFromAxisAngle(axis.tolist(), angle), physicsClientId=client)


def _box(client, box: Box):
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(box.half_extents), physicsClientId=client)
    return pybullet.createMultiBody(0, shape, -1, list(box.centre), pybullet.getQuaternionFromEuler([0, 0, box.yaw]),
                                    physicsClientId=client)


def _random_box(rng, around=(0.0, 0.0, 0.0), spread=0.2):
    return Box(tuple(np.asarray(around) + rng.normal(0, spread, 3)), tuple(rng.uniform(0.01, 0.15, 3)),
               float(rng.uniform(-np.pi, np.pi)))


def test_segment_box_distances_are_pybullets_closest_points_between_a_capsule_and_the_box():
    client = pybullet.connect(pybullet.DIRECT)
    try:
        rng = np.random.default_rng(0)
        checked = 0
        for _ in range(80):
            box = _random_box(rng)
            a, b, r = rng.uniform(-0.4, 0.4, 3), rng.uniform(-0.4, 0.4, 3), float(rng.uniform(0.005, 0.04))
            bodies = _box(client, box), _capsule(client, a, b, r)
            ours = float(segment_box_distance(a, b, box)) - r
            theirs = min(p[8] for p in pybullet.getClosestPoints(*bodies, 2.0, physicsClientId=client))
            if theirs > 0:                          # apart: the distance itself; PyBullet's depth is not ours
                assert ours == pytest.approx(theirs, abs=2e-3)
                checked += 1
            else:
                assert ours <= 1e-3
            for body in bodies:
                pybullet.removeBody(body, physicsClientId=client)
        assert checked > 40
    finally:
        pybullet.disconnect(client)


def test_the_arm_shape_never_claims_more_room_than_pybullet_finds_around_the_simulated_arm(arm):
    shape = ArmShape(arm)
    rng = np.random.default_rng(1)
    with Simulator(arm) as sim:
        scene, client = sim.scene, sim.scene.client_id
        apart = 0
        for _ in range(120):
            q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1])
            sim.reset(q, opening=float(rng.choice([0.0, arm.gripper.max_opening / 2, arm.gripper.max_opening])))
            frames = arm.link_frames(q)
            box = _random_box(rng, frames[rng.integers(1, 7), :3, 3], 0.08)
            body = _box(client, box)
            theirs = min([p[8] for p in pybullet.getClosestPoints(scene.arm_body, body, 1.0, physicsClientId=client)],
                         default=1.0)
            ours = float(shape.clearance(q, box))
            if theirs > 0:
                assert theirs - 0.03 <= ours <= theirs + 2e-3            # never optimistic, not far off
                apart += 1
            else:
                assert ours <= 2e-3                                      # a contact is seen as one
            if ours > 2e-3:
                assert not pybullet.getContactPoints(scene.arm_body, body, physicsClientId=client)
            pybullet.removeBody(body, physicsClientId=client)
        assert apart > 30


# ---------------------------------------------------------------------------- ids and planner
def test_the_registry_row_gives_eight_ids_and_the_planner_its_subclass():
    assert len(WALL_IDS) == 8
    env = gym.make("Arm6RBallOverWallViaSequence-v0")
    assert env.unwrapped.action_mode.n_points == 5
    assert isinstance(PlannerPolicy(env), OverWallPlanner)
    env.close()


@pytest.mark.parametrize("interpolation", ["cubic", "quintic", "spline"])
def test_the_planner_checks_the_trajectory_the_envs_robot_plans(interpolation):
    env = gym.make("Arm6RBallOverWallViaSequence-v0", interpolation=interpolation)
    planner = PlannerPolicy(env)
    robot = env.unwrapped.robot
    env.reset(seed=4)
    q = robot.joints()[0]
    points = [[0.45, 0.1, 0.28], [0.42, 0.2, 0.28], [0.40, 0.25, 0.1]]
    ours = planner.planned(q, points, [1.0, 1.0, 1.0], "source")
    theirs = robot.plan_through([top_down_pose(p, 0.0) for p in points], [1.0, 1.0, 1.0], q_start=q).trajectory
    np.testing.assert_array_equal(ours.q, theirs.q)
    assert ours.method == theirs.method == interpolation
    env.close()


@pytest.mark.parametrize("mode", ["ViaPoint", "ViaSequence", "EEDelta", "JointDelta"])
def test_the_planner_passes_over_the_wall_in_every_mode(mode):
    env = gym.make(f"Arm6RBallOverWall{mode}-v0")
    planner = PlannerPolicy(env)
    success = untouched = 0
    for seed in range(200, 210):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(planner.predict(obs)[0])
            done = term or trunc
        success += info["is_success"]
        untouched += not info["wall_touched"]
    assert success >= 9 and untouched >= 9, (success, untouched)
    env.close()


# ---------------------------------------------------------------------------- make time
@pytest.mark.parametrize("kwargs, match", [
    ({"height": (0.10, 0.30)}, r"height\[1\] must be in \[0.1, 0.25\]"),
    ({"height": (0.20, 0.10)}, r"height\[1\] must be in \[0.2, 0.25\] m \(at least height\[0\]\)"),
    ({"height": 0.2}, r"height must be \(low, high\)"),
    ({"thickness": (0.0, 0.05)}, r"thickness\[0\] must be in \[0.005, 0.1\]"),
    ({"thickness_levels": 0}, r"thickness_levels must be in \[1, 8\]"),
    ({"width": 2.0}, r"width must be in \[0.05, 1\]"),
    ({"lateral_offset": 0.2}, r"lateral_offset must be in \[0, 0.15\]"),
    ({"ball_clearance": 0.03}, r"ball_clearance must be in \[0.06, 0.3\]"),
    ({"home_clearance": float("nan")}, r"home_clearance must be finite"),
    ({"base_clearance": 1.0}, r"base_clearance must be in \[0.05, 0.4\]"),
    ({"contact_weight": -1}, r"contact_weight must be in \[0, inf\)"),
    ({"spawn": SpawnRegion(0.45, 0.55, -0.2, 0.2)}, r"of the spawn region lies .* for the wall to fit"),
])
def test_options_out_of_range_are_refused_at_make_naming_them(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        gym.make("Arm6RBallOverWallViaPoint-v0", task_kwargs=kwargs)


def test_an_arm_whose_home_pose_meets_the_wall_is_refused_at_make(tmp_path):
    robot = (ROOT / "configs" / "robot" / "default.yaml").read_text().replace("- [-90, 90]\n", "- [-90, 30]\n", 1)
    path = tmp_path / "short_shoulder.yaml"
    path.write_text(robot)
    gym.make("Arm6RBallGraspViaPoint-v0", robot_config=str(path)).close()        # the grasp alone is fine
    with pytest.raises(ValueError, match="touches the arm at home"):
        gym.make("Arm6RBallOverWallViaPoint-v0", robot_config=str(path))


def test_the_docs_page_shows_the_tasks_observation_table():
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_conf", ROOT / "docs" / "conf.py")
    conf = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conf)
    assert conf.generated_pages()["observation_OverWall.md"] == TABLE.markdown()
    page = (ROOT / "docs" / "environments" / "ball-over-wall.md").read_text()
    assert "_generated/observation_OverWall.md" in page

"""Action noise in physical units (issue 34): one preset is the same disturbance in every action
mode, measured on what each mode then commands the arm (via-point positions and durations in
metres and seconds from the mode's own decoder, an EEDelta target and a JointDelta joint target
as the robot is asked for them), not on the noise's own per-entry scale; and the presets: mild
without latency, strong with it, the ball's rolling and spinning friction x0.75-1.25 under mild."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import arm6r_gym  # noqa: F401
from arm6r_gym.envs.actions import ACTION_MODES, EEDelta, JointDelta, ViaPoint, ViaSequence, noise_table
from arm6r_gym.envs.randomize import PRESETS, Randomization
from arm6r_gym.envs.robot import top_down_pose

#: The physical standard deviations asked (fixed, one value each).
SIZES = {"action_position_noise": 0.004, "action_rotation_noise": 0.02, "action_joint_noise": 0.006,
         "action_duration_noise": 0.01}
N = 3000          # draws: a standard deviation within about 1.3% (1/sqrt(2N)), checked to 5%


class _Recorder:
    """The part of a :class:`~arm6r_gym.envs.robot.Robot` the step modes use, recording what
    they ask of it: the hand pose for the IK (EEDelta) and the joint targets (JointDelta)."""

    def __init__(self):
        self.q_cmd = np.array([0.0, -0.6, 1.2, 0.0, 1.0, 0.0])
        self.T = top_down_pose(np.array([0.45, 0.05, 0.15]), 0.3)
        self.solved, self.servoed, self.gripper = [], [], []

    def hand_pose(self):
        return self.T.copy()

    def solve(self, T):
        self.solved.append(T)
        return self.q_cmd.copy(), 0

    def clip_to_limits(self, q):
        return np.asarray(q)

    def set_gripper_closed(self, closed):
        self.gripper.append(bool(closed))

    def servo(self, q):
        self.servoed.append(np.asarray(q, dtype=float).copy())
        return 0.05


def _yaw(T):
    return np.arctan2(T[1, 0], T[0, 0])


def _disturbed(mode, action, n=N, seed=0):
    """``n`` disturbed copies of ``action`` under the drawn :data:`SIZES` (through
    :class:`Randomization`, as an env draws them)."""
    rng = np.random.default_rng(seed)
    drawn = Randomization(dict(SIZES)).sample(rng)
    out = np.array([mode.disturb(action, drawn, rng) for _ in range(n)])
    return out


def _check_std(samples, expected, what):
    std = np.std(samples, axis=0)
    np.testing.assert_allclose(std, expected, rtol=0.05, err_msg=what)


def test_a_via_points_position_yaw_and_duration_are_disturbed_by_the_stated_metres_radians_and_seconds():
    """World frame (one action unit: 0.2, 0.45, 0.15 m on x, y, z) and hand frame (0.1 m): the
    decoded via-point spreads by 4 mm on every axis either way; its yaw by 0.02 rad; its duration
    by 10 ms; the gripper entry is exact, and the action at the box's edge is disturbed both ways."""
    hand = top_down_pose(np.array([0.45, 0.05, 0.15]), 0.3)
    for mode in (ViaPoint(variable_duration=True), ViaPoint(frame="hand", variable_duration=True)):
        action = np.array([0.1, -0.2, 0.3, 0.1, 1.0, 0.0])
        noisy = _disturbed(mode, action)
        decoded = [mode.decode(a, hand) for a in noisy]
        positions = np.array([T[:3, 3] for T, _, _ in decoded])
        _check_std(positions, [0.004] * 3, f"{mode.frame} position")
        _check_std([_yaw(T) for T, _, _ in decoded], 0.02, "yaw")
        _check_std([d for _, _, d in decoded], 0.01, "duration")
        assert all(close for _, close, _ in decoded) and np.all(noisy[:, 4] == 1.0), "the gripper stays exact"
    edge = _disturbed(ViaPoint(), np.array([1.0, 1.0, 1.0, 0.0, -1.0]))
    assert (edge[:, 0] > 1).mean() == pytest.approx(0.5, abs=0.05), "not clipped back into the box"


def test_a_fixed_duration_via_point_has_no_duration_entry_to_disturb():
    mode = ViaPoint()
    noisy = _disturbed(mode, np.zeros(5), n=50)
    assert all(mode.decode(a, np.eye(4))[2] == 1.0 for a in noisy)


def test_every_via_point_of_a_sequence_and_of_its_place_leg_is_disturbed_by_the_stated_sizes():
    mode = ViaSequence(place_points=2)
    action = np.zeros(mode.space.shape)
    action[-1] = 1.0
    noisy = _disturbed(mode, action)
    grasp = [mode.decode(a) for a in noisy]
    place = [mode.decode_place(a) for a in noisy]
    for name, legs in (("grasp", grasp), ("place", place)):
        poses = np.array([[T[:3, 3] for T in leg[0]] for leg in legs])                 # (N, K, 3)
        yaws = np.array([[_yaw(T) for T in leg[0]] for leg in legs])
        durations = np.array([leg[1] for leg in legs])
        _check_std(poses.reshape(N, -1), 0.004, f"{name} positions")
        _check_std(yaws, 0.02, f"{name} yaws")
        _check_std(durations, 0.01, f"{name} durations")
    assert all(release for _, _, release in place), "the release entry stays exact"


def test_an_eedelta_steps_displacement_and_yaw_change_are_disturbed_by_the_stated_metres_and_radians():
    """What the IK is asked for: the target hand position spreads by 4 mm on each axis around
    the hand plus the commanded step (3 mm per axis here), the target yaw by 0.02 rad."""
    mode, robot = EEDelta(), _Recorder()
    action = np.array([0.15, 0.15, -0.15, 0.0, 1.0])
    rng = np.random.default_rng(1)
    drawn = Randomization(dict(SIZES)).sample(rng)
    for _ in range(N):
        mode.apply(mode.disturb(action, drawn, rng), robot)
    targets = np.array([T[:3, 3] for T in robot.solved])
    _check_std(targets, [0.004] * 3, "EEDelta target position")
    np.testing.assert_allclose(targets.mean(axis=0), robot.T[:3, 3] + [0.003, 0.003, -0.003], atol=3e-4)
    _check_std([_yaw(T) for T in robot.solved], 0.02, "EEDelta target yaw")
    assert all(robot.gripper), "the gripper stays exact"


def test_a_jointdelta_steps_joint_angles_are_disturbed_by_the_stated_radians():
    mode, robot = JointDelta(), _Recorder()
    action = np.array([0.5, -0.5, 0.0, 1.0, 0.0, 0.0, -1.0])
    rng = np.random.default_rng(2)
    drawn = Randomization(dict(SIZES)).sample(rng)
    for _ in range(N):
        mode.apply(mode.disturb(action, drawn, rng), robot)
    steps = np.array(robot.servoed) - robot.q_cmd
    _check_std(steps, [0.006] * 6, "JointDelta joint targets")
    np.testing.assert_allclose(steps.mean(axis=0), 0.05 * action[:6], atol=5e-4)
    assert not any(robot.gripper), "the gripper stays exact"


def test_a_mode_untouched_by_the_drawn_factors_takes_the_action_as_it_is_and_draws_nothing():
    rng = np.random.default_rng(3)
    state = rng.bit_generator.state
    action = np.full(7, 0.3)
    assert JointDelta().disturb(action, {"action_position_noise": 0.01, "latency": 1}, rng) is action
    assert rng.bit_generator.state == state


def test_the_env_disturbs_an_eedelta_step_under_position_noise():
    """Through ``env.step``: with zero steps and no noise the commanded hand stays where it is;
    with 4 mm of position noise it wanders (a random walk of 10 steps: about 13 mm per axis)."""
    drift = {}
    for std in (0.0, 0.004):
        env = gym.make("Arm6RBallGraspEEDelta-v0", randomize={"action_position_noise": std})
        env.reset(seed=0)
        robot = env.unwrapped.robot
        start = robot.commanded_pose()[:3, 3].copy()
        for _ in range(10):
            env.step(np.zeros(5))
        drift[std] = np.abs(robot.commanded_pose()[:3, 3] - start).max()
        env.close()
    assert drift[0.0] < 1e-3 < 3e-3 < drift[0.004]


def test_mild_has_no_latency_strong_has_it_and_mild_varies_the_balls_rolling_and_spinning_friction_by_a_quarter():
    assert "latency" not in PRESETS["mild"] and PRESETS["strong"]["latency"] == (0, 2)
    assert PRESETS["mild"]["ball_rolling_friction_scale"] == PRESETS["mild"]["ball_spinning_friction_scale"] == \
        (0.75, 1.25)
    env = gym.make("Arm6RBallInterceptViaSequence-v0", randomize="mild")
    core = env.unwrapped
    rolling, spinning = [], []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        assert "latency" not in info["randomization"] and core.sim.latency_steps == 0
        ball, spec = core.sim.scene.dynamics_of(core.task.ball), core.task.ball_spec
        rolling.append(ball["rolling_friction"] / spec.rolling_friction)
        spinning.append(ball["spinning_friction"] / spec.spinning_friction)
    env.close()
    for name, scales in (("rolling", rolling), ("spinning", spinning)):
        assert 0.75 - 1e-5 <= min(scales) and max(scales) <= 1.25 + 1e-5, name
        assert max(scales) - min(scales) > 0.25, f"{name}: the range is drawn, not fixed"
    env = gym.make("Arm6RBallGraspViaPoint-v0", randomize="strong")
    core = env.unwrapped
    periods = []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        periods.append(info["randomization"]["latency"])
        assert core.sim.latency_steps == periods[-1] * core.sim.substeps
    env.close()
    assert set(periods) == {0, 1, 2}


def test_the_docs_mapping_table_names_every_modes_noise_terms():
    table = noise_table({name: mode() for name, mode in ACTION_MODES.items()})
    for name in ACTION_MODES:
        assert f"| {name} |" in table
    assert "| JointDelta | 0-5: joint angle changes | `action_joint_noise` | 0.05 rad |" in table
    assert "| EEDelta | 0-2: hand displacement dx, dy, dz | `action_position_noise` | 0.02 m |" in table


def test_the_robustness_table_measures_again_a_cell_kept_under_other_ranges_and_leaves_out_idle_noise():
    """A cell kept before issue 34's presets says ``randomize: "mild"`` (then with latency and
    x0.5-1.5 frictions) or holds the retired ``action_noise``: it is measured again; a kept
    factor-alone cell whose ranges are today's, and the fixed world's, are read back. The
    ViaPoint grasp has no joint entries and a fixed duration, so no row of those factors."""
    from arm6r_gym.apps.robustness import _ranges, _reusable, conditions

    assert not _reusable({"episodes": 500, "randomize": "mild"}, 500, "mild")
    assert not _reusable({"episodes": 500, "randomize": {"action_noise": [0, 0.02]}}, 500,
                         {"action_position_noise": [0, 0.002]})
    assert not _reusable({"episodes": 500, "randomize": {"ball_rolling_friction_scale": [0.5, 1.5]}}, 500,
                         {"ball_rolling_friction_scale": [0.75, 1.25]})
    assert _reusable({"episodes": 500, "randomize": {"joint_damping": [0.03, 0.08]}}, 500,
                     {"joint_damping": [0.03, 0.08]})
    assert _reusable({"episodes": 500, "randomize": "none"}, 500, "none")
    assert not _reusable({"episodes": 100, "randomize": "none"}, 500, "none")
    assert _reusable({"episodes": 500, "randomize": "mild", "ranges": _ranges("mild")}, 500, "mild")
    names = [c[0] for c in conditions()]
    assert "action_position_noise mild" in names and "latency strong" in names and "latency mild" not in names
    assert not any(n.startswith(("action_joint_noise", "action_duration_noise")) for n in names)

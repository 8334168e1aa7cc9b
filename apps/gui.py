"""``arm6r gui``: the source's interactive simulator in PyBullet's GUI (SPEC §5).

Its four parts: (1) forward kinematics, six joint sliders the arm follows live; (2) inverse
kinematics, X Y Z roll pitch yaw sliders, the arm takes the SPEC §3 solution, a "branch"
slider cycles through the valid ones, on-screen text says when a pose is unreachable and
why; (3) the ball grasp, a cubic/quintic/spline switch and a "go" button that runs start →
via-point 1 → via-point 2 → ball → grasp → lift with the planned path drawn; (4) settings,
the robot config file and the control period, from the command line.

:class:`GuiController` holds all of the mode logic and reads plain parameter values, so it
runs (and is tested) without a display; :func:`run_gui` only adds the sliders around it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from arm6r_gym.kinematics import BRANCH_NAMES
from arm6r_gym.robot import Arm6R

__all__ = ["MODES", "GuiController", "run_gui"]

MODES = ("forward kinematics", "inverse kinematics", "ball grasp")


@dataclass
class Slider:
    name: str
    low: float
    high: float
    start: float


def sliders(arm: Arm6R, home_pose: np.ndarray) -> list[Slider]:
    """Every GUI parameter: its name, range and starting value (degrees for angles)."""
    deg = np.degrees(arm.limits)
    x, y, z, roll, pitch, yaw = home_pose
    out = [Slider("mode: 0 FK, 1 IK, 2 ball grasp", 0, 2, 0)]
    out += [Slider(f"q{i + 1} (deg)", deg[i, 0], deg[i, 1], 0.0) for i in range(6)]
    out += [Slider("X (m)", -0.8, 0.8, x), Slider("Y (m)", -0.8, 0.8, y), Slider("Z (m)", -0.2, 1.0, z),
            Slider("roll (deg)", -180, 180, np.degrees(roll)), Slider("pitch (deg)", -90, 90, np.degrees(pitch)),
            Slider("yaw (deg)", -180, 180, np.degrees(yaw)),
            Slider("IK branch: 0 = least joint change, k = k-th valid", 0, 8, 0),
            Slider("interpolation: 0 cubic, 1 quintic, 2 spline", 0, 2, 1)]
    return out


class GuiController:
    """The GUI's logic over a :class:`~arm6r_gym.sim.Simulator` (GUI or DIRECT)."""

    def __init__(self, sim, ball_seed: int = 0):
        from arm6r_gym.envs.actions import ViaSequence
        from arm6r_gym.envs.core import HOME_HAND_POSITION
        from arm6r_gym.envs.robot import Robot
        from arm6r_gym.envs.task import SpawnRegion

        self.sim = sim
        self.arm = sim.arm
        self.robot = Robot(self.arm, sim)
        self.home = self.arm.ik_closest(Robot.top_down_pose(HOME_HAND_POSITION, 0.0), np.zeros(6))
        self.rng = np.random.default_rng(ball_seed)
        self.spawn = SpawnRegion()
        self.ball = self.spawn.sample(self.rng, sim.ball_radius)
        self.sequence = ViaSequence()
        self.q = self.home.copy()
        self.last_go = 0.0
        self.path_ids: list[int] = []
        self.status = ""
        self.robot.reset(self.q)
        self.sim.place_ball(self.ball)

    def home_pose(self) -> np.ndarray:
        return self.arm.xyzrpy(self.arm.fk(self.home))

    # ---------------------------------------------------------------- modes
    def update(self, p: dict) -> str:
        """One GUI tick from the parameter values ``p`` (names as in :func:`sliders`, or the
        short keys mode, q1..q6, x, y, z, roll, pitch, yaw, branch, quintic, go)."""
        mode = int(round(p.get("mode", 0)))
        if mode == 0:
            self.status = self.forward(np.radians([p.get(f"q{i}", 0.0) for i in range(1, 7)]))
        elif mode == 1:
            self.status = self.inverse(p["x"], p["y"], p["z"], *np.radians([p["roll"], p["pitch"], p["yaw"]]),
                                       branch=int(round(p.get("branch", 0))))
        else:
            go = p.get("go", 0.0)
            if go != self.last_go:
                self.last_go = go
                self.status = self.grasp(("cubic", "quintic", "spline")[int(np.clip(round(p.get("quintic", 1)), 0, 2))])
            elif not self.status.startswith("ball grasp"):
                self.status = "ball grasp: choose cubic, quintic or spline, press go"
        return self.status

    def _drive_to(self, q: np.ndarray, duration: float = 0.05) -> None:
        self.robot.q_cmd = q.copy()
        self.sim.set_joint_targets(q, np.zeros(6))
        self.sim.hold(duration)
        self.q = q.copy()

    def forward(self, q: np.ndarray) -> str:
        """Part 1: the arm follows the joint sliders; reports the hand pose."""
        q = np.clip(q, self.arm.limits[:, 0], self.arm.limits[:, 1])
        self._drive_to(q)
        x, y, z, r, pi, yw = self.arm.xyzrpy(self.arm.fk(q))
        return (f"FK: hand at ({x:.3f}, {y:.3f}, {z:.3f}) m, "
                f"rpy ({np.degrees(r):.1f}, {np.degrees(pi):.1f}, {np.degrees(yw):.1f}) deg")

    def inverse(self, x, y, z, roll, pitch, yaw, branch: int = 0) -> str:
        """Part 2: the SPEC §3 solution (branch 0) or the branch-th valid one; or why none."""
        from arm6r_gym.kinematics import ik, select_closest

        T = self.arm.pose(x, y, z, roll, pitch, yaw)
        Q, branches, reason = ik(T, self.arm.lengths, self.arm.limits, self.q)
        if reason is not None:
            return f"IK: pose unreachable ({reason.replace('_', ' ')}); the arm stays"
        closest = int(select_closest(Q, np.ones(len(Q), dtype=bool), self.q)[0])
        pick = closest if branch == 0 else (branch - 1) % len(Q)
        self._drive_to(Q[pick], 0.1)
        rule = "least joint change" if branch == 0 else f"valid solution {(branch - 1) % len(Q) + 1}"
        return f"IK: {len(Q)} valid solutions; showing {rule}: {BRANCH_NAMES[branches[pick]]}"

    def grasp(self, interpolation: str) -> str:
        """Part 3: start → via-point 1 → via-point 2 → ball, grasp, lift, path drawn."""
        from arm6r_gym.agents.planner import reference_via_points
        from arm6r_gym.kinematics import UnreachablePose

        self.robot.interpolation = interpolation
        self.ball = self.spawn.sample(self.rng, self.sim.ball_radius)
        self.robot.reset(self.home)
        self.sim.place_ball(self.ball)
        goal = self.ball + np.array([0.0, 0.0, self.sequence.lift_height])
        hand = self.arm.fk(self.home)[:3, 3]
        action = self.sequence.encode(*reference_via_points(hand, self.ball, self.sequence.n_points))
        poses, durations = self.sequence.decode(action)
        try:
            motion = self.robot.plan_through(poses, list(durations), q_start=self.home)
        except UnreachablePose as err:
            return f"ball grasp: unreachable ({err.reason})"
        if self.sim.gui:
            for i in self.path_ids:
                self.sim.client.removeUserDebugItem(i)
            self.path_ids = self.sim.draw_path(self.arm.fk(motion.trajectory.q)[:, :3, 3])
        info = self.sequence.apply(action, self.robot)
        self.q = self.robot.joints()[0]
        ball = self.sim.ball_state()[0]
        lifted = ball[2] - self.sim.ball_radius
        return (f"ball grasp ({interpolation}): {'success' if np.linalg.norm(ball - goal) < 0.03 else 'missed'}, "
                f"ball lifted {lifted:.3f} m in {info['sim_time']:.2f} s simulated")


def run_gui(robot_config: str | None = None, control_period: float = 0.05, exit_after: float | None = None,
            screenshot: str | None = None, ball_seed: int = 0) -> int:
    """Open the PyBullet GUI with the sliders and buttons and run until closed (or
    ``exit_after`` s); ``screenshot`` saves an image of the X screen just before exiting."""
    import pybullet

    from arm6r_gym.sim import Simulator

    arm = Arm6R.from_yaml(robot_config) if robot_config else Arm6R.default()
    sim = Simulator(arm, gui=True, control_period=control_period)
    c = sim.client
    c.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 1)
    for flag in (pybullet.COV_ENABLE_RGB_BUFFER_PREVIEW, pybullet.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
                 pybullet.COV_ENABLE_SEGMENTATION_MARK_PREVIEW):
        c.configureDebugVisualizer(flag, 0)
    c.resetDebugVisualizerCamera(1.3, 50, -25, [0.3, 0.0, 0.2])
    ctl = GuiController(sim, ball_seed)
    specs = sliders(arm, ctl.home_pose())
    keys = ["mode"] + [f"q{i}" for i in range(1, 7)] + ["x", "y", "z", "roll", "pitch", "yaw", "branch", "quintic"]
    ids = {k: c.addUserDebugParameter(s.name, s.low, s.high, s.start) for k, s in zip(keys, specs)}
    ids["go"] = c.addUserDebugParameter("go (ball grasp)", 1, 0, 0)
    text_id = -1
    t_end = None if exit_after is None else time.monotonic() + exit_after
    try:
        while c.isConnected() and (t_end is None or time.monotonic() < t_end):
            params = {k: c.readUserDebugParameter(i) for k, i in ids.items()}
            status = ctl.update(params)
            text_id = c.addUserDebugText(f"[{MODES[int(round(params['mode']))]}] {status}", [-0.2, -0.5, 0.75],
                                         textColorRGB=[0.1, 0.1, 0.1], textSize=1.3,
                                         replaceItemUniqueId=text_id if text_id >= 0 else -1)
            time.sleep(control_period)
        if screenshot:
            _screenshot(screenshot)
    finally:
        sim.close()
    return 0


def _screenshot(path: str) -> None:
    """Grab the X display (Pillow's ImageGrab over XCB) into ``path``."""
    import os

    from PIL import ImageGrab

    ImageGrab.grab(xdisplay=os.environ.get("DISPLAY")).save(path)

"""``arm6r gui``: the source's interactive simulator in PyBullet's GUI
(docs/mathematics.md#the-simulator).

Its four parts: (1) forward kinematics, six joint sliders the arm follows live; (2) inverse
kinematics, X Y Z roll pitch yaw sliders, the arm takes the closed-form solution
(docs/mathematics.md#inverse-kinematics), a "branch" slider cycles through the valid ones,
on-screen text says when a pose is unreachable and why; (3) a ball task (``--task``: Grasp, the
source's, or Place, OverWall, Intercept), a cubic/quintic/spline switch and a "go" button
that runs the task's reference planner on a new ball (for Grasp: start → via-point 1 →
via-point 2 → ball → grasp → lift) with the hand's path drawn, and the task's objects (the
wall, the goal marker, the rolling ball) in the world; (4) settings, the robot config file
and the control period, from the command line.

:class:`GuiController` holds all of the mode logic over an env of the task and reads plain
parameter values, so it runs (and is tested) without a display; :func:`run_gui` only adds
the sliders around it (through the simulator's :class:`~arm6r_gym.sim.DebugItems`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from arm6r_gym import checks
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
    """The GUI's logic over an env of the ball task ``task`` (a row of
    :data:`~arm6r_gym.envs.registry.TASKS`, in ViaSequence mode: one decision, the whole
    via-point path), rendered in PyBullet's GUI or DIRECT. FK and IK drive that env's arm;
    "go" runs one episode of the task's reference planner: the wall, the goal marker and the
    rolling ball are the task's own objects, so the GUI shows them as the env has them."""

    def __init__(self, task: str = "Grasp", ball_seed: int = 0, render_mode: str | None = None,
                 robot_config: str | None = None, control_period: float = 0.05):
        import gymnasium as gym

        from arm6r_gym.agents.planner import PlannerPolicy
        from arm6r_gym.envs.registry import TASKS
        from arm6r_gym.envs.robot import home_joints

        checks.choice("task", task, list(TASKS))
        self.task_name = task
        self.env = gym.make(f"Arm6RBall{task}ViaSequence-v0", render_mode=render_mode,
                            robot_config=robot_config, control_period=control_period)
        core = self.env.unwrapped
        self.sim, self.arm, self.robot = core.sim, core.arm, core.robot
        self.planner = PlannerPolicy(self.env)
        self.home = home_joints(self.arm)
        self.seeds = np.random.SeedSequence(ball_seed)
        self.q = self.home.copy()
        self.last_go = 0.0
        self.path_ids: list[int] = []
        self.status = ""
        self.env.reset(seed=self._next_seed())
        #: where the episode's ball started (m)
        self.ball = core.task.ball_start.copy()

    def _next_seed(self) -> int:
        return int(self.seeds.spawn(1)[0].generate_state(1)[0])

    def close(self) -> None:
        self.env.close()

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
            elif not self.status.startswith(self.label):
                self.status = f"{self.label}: choose cubic, quintic or spline, press go"
        return self.status

    @property
    def label(self) -> str:
        """What the GUI calls the ball task ("ball grasp", "ball Place", ...)."""
        return "ball grasp" if self.task_name == "Grasp" else f"ball {self.task_name}"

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
        """Part 2: the closed-form IK's least-joint-change solution (branch 0) or the
        branch-th valid one; or why none (docs/mathematics.md#inverse-kinematics)."""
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
        """Part 3: one episode of the task's reference planner on a new ball (for Grasp the
        source's start → via-point 1 → via-point 2 → ball → grasp → lift), the hand's path
        drawn; reports success and what the task measures (wall contacts, goal distance)."""
        self.robot.interpolation = interpolation
        obs, _ = self.env.reset(seed=self._next_seed())
        core = self.env.unwrapped
        self.ball = core.task.ball_start.copy()
        joints: list[np.ndarray] = []
        done, info = False, {}
        with core.every_control_period(lambda: joints.append(self.robot.joints()[0])):
            while not done:
                action, _ = self.planner.predict(obs, deterministic=True)
                obs, _, terminated, truncated, info = self.env.step(action)
                done = terminated or truncated
        self.q = self.robot.joints()[0]
        if self.sim.gui and joints:
            self.sim.debug.remove(self.path_ids)
            self.path_ids = self.sim.debug.draw_path(self.arm.fk(np.array(joints))[:, :3, 3])
        if info.get("ik_failed"):
            return f"{self.label} ({interpolation}): a via-point is unreachable; the arm stays"
        ball = obs["achieved_goal"]
        words = [f"{self.label} ({interpolation}): {'success' if info.get('is_success') else 'missed'}",
                 f"ball {np.linalg.norm(ball - obs['desired_goal']):.3f} m from the goal"]
        if "wall_contacts" in info:
            words.append(f"{info['wall_contacts']} physics steps touching the wall")
        return ", ".join(words) + f", {info['sim_time']:.2f} s simulated"


def run_gui(robot_config: str | None = None, control_period: float = 0.05, exit_after: float | None = None,
            screenshot: str | None = None, ball_seed: int = 0, task: str = "Grasp") -> int:
    """Open the PyBullet GUI with the sliders and buttons and run until closed (or
    ``exit_after`` s); ``screenshot`` saves an image of the X screen just before exiting."""
    ctl = GuiController(task, ball_seed, render_mode="human", robot_config=robot_config,
                        control_period=control_period)
    debug = ctl.sim.debug
    debug.show_controls(distance=1.3, yaw=50, pitch=-25, target=(0.3, 0.0, 0.2))
    specs = sliders(ctl.arm, ctl.home_pose())
    keys = ["mode"] + [f"q{i}" for i in range(1, 7)] + ["x", "y", "z", "roll", "pitch", "yaw", "branch", "quintic"]
    ids = {k: debug.slider(s.name, s.low, s.high, s.start) for k, s in zip(keys, specs)}
    ids["go"] = debug.slider(f"go ({ctl.label})", 1, 0, 0)          # low > high: a button
    text_id = -1
    t_end = None if exit_after is None else time.monotonic() + exit_after
    try:
        while debug.connected() and (t_end is None or time.monotonic() < t_end):
            params = {k: debug.read(i) for k, i in ids.items()}
            status = ctl.update(params)
            text_id = debug.text(f"[{MODES[int(round(params['mode']))]}] {status}", (-0.2, -0.5, 0.75),
                                 replace=text_id, color=(0.1, 0.1, 0.1), size=1.3)
            time.sleep(control_period)
        if screenshot:
            _screenshot(screenshot)
    finally:
        ctl.close()
    return 0


def _screenshot(path: str) -> None:
    """Grab the X display (Pillow's ImageGrab over XCB) into ``path``."""
    import os

    from PIL import ImageGrab

    ImageGrab.grab(xdisplay=os.environ.get("DISPLAY")).save(path)

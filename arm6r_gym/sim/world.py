"""The PyBullet world of the arm and the ball, behind one facade that owns its own client.

Never the global ``pybullet`` module: every call goes through this object's
``BulletClient``, so two worlds in one process never share state (STYLE.md).
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from arm6r_gym.robot import Arm6R
from arm6r_gym.sim._quiet import BulletClient, pybullet
from arm6r_gym.sim.urdf import ARM_JOINTS, FINGER_JOINTS, HAND_LINK, build_urdf
from arm6r_gym.trajectory import Trajectory


class _QuietClient(BulletClient):
    """``BulletClient`` that connects without options: BulletClient passes ``options=''``,
    which makes PyBullet print "argv[0]=" on stdout for every world."""

    def __init__(self, connection_mode: int):
        self._shapes = {}
        self._pid = os.getpid()
        self._client = pybullet.connect(connection_mode)
        if self._client < 0:
            raise RuntimeError("PyBullet could not connect")

__all__ = ["BALL_RADIUS", "ExecutionStats", "Simulator", "TorqueMeter"]

#: Outer integral loop on the joint setpoints: gain per control period at rest (hold) and
#: while servoing (low-level modes), and the largest bias it may build, rad.
HOLD_INTEGRAL_GAIN = 0.8
#: Radius of the ball, m (the source's ball; a Simulator argument).
BALL_RADIUS = 0.025
SERVO_INTEGRAL_GAIN = 0.2
BIAS_LIMIT = 0.1
#: Iterations of PyBullet's constraint solver per physics step (motors, joint stops, contacts).
#: The grasp needs them: with 50 the fingers closed on the ball stand 0.05 mm off its
#: diameter and it moves 0.5 mm in the hand over a 0.10 m lift; with 40 it slips 2.7 mm, with
#: 30 or fewer the fingers sink 1.5-4.7 mm into it and it slips 10-15 mm (free motion alone
#: would do with 20). README "Cheaper physics?", benchmarks/pipeline_levers.py.
SOLVER_ITERATIONS = 50
#: Position bandwidth of the joint motors, 1/s. PyBullet's POSITION_CONTROL gain is per
#: physics step (the motor closes ``kp`` of the position error each step), so the simulator
#: sets ``kp = POSITION_BANDWIDTH / physics_hz`` (0.1 at 240 Hz; at most 1, the whole error
#: in one step): another physics rate changes the integration step, not the controller.
POSITION_BANDWIDTH = 24.0
#: The same for the finger motors (gain 0.3 at 240 Hz).
FINGER_BANDWIDTH = 72.0


@dataclass
class ExecutionStats:
    """What executing a trajectory did, measured in the physics.

    sim_time: simulated seconds; rms_tracking_error / max_tracking_error: joint error
    between the plan and the measured joints after every setpoint, rad; peak_torque: largest
    applied joint torque, N·m; peak_torque_step: largest change of an applied joint torque
    between two physics steps, N·m; work: Σ|τ·q̇|·Δt over joints and physics steps, J;
    torques / qd: (S, 6) applied torques (N·m) and measured velocities (rad/s) at every
    physics step (only with ``record_torques``).
    """

    sim_time: float = 0.0
    rms_tracking_error: float = 0.0
    max_tracking_error: float = 0.0
    peak_torque: float = 0.0
    peak_torque_step: float = 0.0
    work: float = 0.0
    torques: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    qd: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))


class TorqueMeter:
    """Running peak torque, peak torque step and work of the arm's motors, read after every
    physics step by the simulator's one stepping path. ``reset`` starts a new window (the
    torque of the step before is kept, so a step across the boundary still counts)."""

    __slots__ = ("peak", "peak_step", "work", "last", "records")

    def __init__(self):
        self.last = None
        self.records = None
        self.reset()

    def reset(self) -> None:
        self.peak = self.peak_step = self.work = 0.0

    def read(self) -> dict:
        return {"peak_torque": self.peak, "peak_torque_step": self.peak_step, "work": self.work}

    @contextlib.contextmanager
    def window(self):
        """A window inside the current one: yields a dict that holds the window's readings
        when the block ends; the outer window keeps counting through it."""
        outer = self.read()
        self.reset()
        out: dict = {}
        try:
            yield out
        finally:
            out.update(self.read())
            self.peak = max(outer["peak_torque"], self.peak)
            self.peak_step = max(outer["peak_torque_step"], self.peak_step)
            self.work += outer["work"]


class Simulator:
    """Arm, gripper, floor and ball in one PyBullet world.

    arm: the :class:`Arm6R` to build (its URDF is generated); gui: open the PyBullet GUI
    instead of DIRECT; physics_hz: physics rate (240 Hz); control_period: setpoint period
    of the joint PD controllers, s; ball_radius (m), ball_mass (kg); kp, kd: the motors'
    per-step position and velocity gains (kp default ``POSITION_BANDWIDTH / physics_hz``);
    solver_iterations: PyBullet's constraint-solver iterations per physics step.

    The joints run PyBullet's PD position motors (``POSITION_CONTROL`` with position and
    velocity setpoints, gains ``kp``/``kd``, torque capped at the arm's ``max_effort``).
    :meth:`execute` feeds them a trajectory at the servo rate: a setpoint every physics step,
    or every ``setpoint_period`` s where one asks for a coarser staircase (for comparison).
    :meth:`servo` takes one target per control period; with ``servo_ramp`` it is fed as a
    straight-line ramp over the period, a setpoint every physics step.
    """

    def __init__(self, arm: Arm6R, gui: bool = False, physics_hz: float = 240.0,
                 control_period: float = 0.05, ball_radius: float = BALL_RADIUS,
                 ball_mass: float = 0.05, kp: float | None = None, kd: float = 1.0,
                 solver_iterations: int = SOLVER_ITERATIONS, setpoint_period: float | None = None,
                 servo_ramp: bool = True):
        n_sub = control_period * physics_hz
        if abs(n_sub - round(n_sub)) > 1e-9 or round(n_sub) < 1:
            raise ValueError(f"control_period {control_period} s must be a whole number of "
                             f"physics steps at {physics_hz} Hz")
        if isinstance(solver_iterations, bool) or not isinstance(solver_iterations, (int, np.integer)) \
                or solver_iterations < 1:
            raise ValueError(f"solver_iterations must be a whole number >= 1, got {solver_iterations!r}")
        #: constraint-solver iterations per physics step
        self.solver_iterations = int(solver_iterations)
        n_set = 1.0 if setpoint_period is None else setpoint_period * physics_hz
        if not math.isfinite(n_set) or abs(n_set - round(n_set)) > 1e-9 or round(n_set) < 1:
            raise ValueError(f"setpoint_period {setpoint_period} s must be a whole number of "
                             f"physics steps at {physics_hz} Hz")
        #: physics steps per trajectory setpoint in :meth:`execute` (1: the servo rate)
        self.setpoint_substeps = int(round(n_set))
        self.servo_ramp = servo_ramp
        self.meter = TorqueMeter()
        self._ramp = np.arange(1, int(round(n_sub)) + 1) / int(round(n_sub))
        #: read the motors after every physics step (peak torque, torque step, work); off
        #: only to measure what it costs
        self.metering = True
        self._period_step = 0
        self.arm = arm
        self.physics_dt = 1.0 / physics_hz
        self.control_period = control_period
        self.substeps = int(round(n_sub))
        self.ball_radius = ball_radius
        self.kp, self.kd = (min(1.0, POSITION_BANDWIDTH / physics_hz) if kp is None else kp), kd
        self._finger_gain = min(1.0, FINGER_BANDWIDTH / physics_hz)
        self.gui = gui
        self._closed = False
        if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise RuntimeError("the PyBullet GUI (render_mode='human', arm6r gui) needs a display: "
                               "set DISPLAY, e.g. run under `xvfb-run -a`")
        self.client = _QuietClient(pybullet.GUI if gui else pybullet.DIRECT)
        c = self.client
        # Hot calls bound once to this client's id: BulletClient's __getattr__ builds a
        # partial on every call, which costs more than the call itself in the step loop.
        cid = c._client
        self._fast = {name: functools.partial(getattr(pybullet, name), physicsClientId=cid)
                      for name in ("stepSimulation", "getJointStates", "getLinkState", "getContactPoints",
                                   "getBasePositionAndOrientation", "getBaseVelocity",
                                   "setJointMotorControlArray", "setJointMotorControl2")}
        c.setTimeStep(self.physics_dt)
        c.setGravity(0, 0, -9.81)
        c.setPhysicsEngineParameter(numSolverIterations=self.solver_iterations, deterministicOverlappingPairs=1)
        with self.no_rendering():
            self._build(ball_mass)
        self.time = 0.0
        self.physics_wall = 0.0
        self._cache: dict = {}       # readings of the current physics state, cleared on change

    # ------------------------------------------------------------------ building
    def _build(self, ball_mass: float) -> None:
        c = self.client
        plane_col = c.createCollisionShape(pybullet.GEOM_PLANE)
        plane_vis = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=[1.0, 1.0, 0.001],
                                        rgbaColor=[0.86, 0.86, 0.82, 1], visualFramePosition=[0, 0, -0.001])
        self.floor = c.createMultiBody(0, plane_col, plane_vis)
        c.changeDynamics(self.floor, -1, lateralFriction=1.0)
        fd, path = tempfile.mkstemp(suffix=".urdf", prefix="arm6r_")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(build_urdf(self.arm))
            self.robot = c.loadURDF(path, useFixedBase=True,
                                    flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        finally:
            os.unlink(path)
        names = {}
        for j in range(c.getNumJoints(self.robot)):
            info = c.getJointInfo(self.robot, j)
            names[info[1].decode()] = j
            names["link:" + info[12].decode()] = j
        self.joint_ids = [names[n] for n in ARM_JOINTS]
        #: setpoints for the six arm motors, gains and effort bound once (the stepping path's call)
        self._control = functools.partial(self._fast["setJointMotorControlArray"], self.robot, self.joint_ids,
                                          pybullet.POSITION_CONTROL, positionGains=[self.kp] * 6,
                                          velocityGains=[self.kd] * 6, forces=list(self.arm.max_effort))
        self.finger_ids = [names[n] for n in FINGER_JOINTS]
        self.hand_link = names["link:" + HAND_LINK]
        self.link_ids = [names[f"link:link{i}"] for i in range(1, 7)]
        for j in self.finger_ids:
            c.changeDynamics(self.robot, j, lateralFriction=1.5, spinningFriction=0.01)
        # The fixed base and the column (link1) stand on the floor: their contact carries no
        # load (the base is fixed) but joins the arm to the floor's contact island, so when the
        # hand's bounding box first overlaps the ball's the island of the resting ball merges
        # in and the motors' torques jump by ~1 N·m for no physical reason. Filter it out.
        for link in (-1, self.link_ids[0]):
            c.setCollisionFilterPair(self.robot, self.floor, link, -1, 0)
        for j in range(-1, c.getNumJoints(self.robot)):
            c.changeDynamics(self.robot, j, linearDamping=0.0, angularDamping=0.0)
        r = self.ball_radius
        ball_col = c.createCollisionShape(pybullet.GEOM_SPHERE, radius=r)
        ball_vis = c.createVisualShape(pybullet.GEOM_SPHERE, radius=r, rgbaColor=[0.85, 0.1, 0.1, 1])
        self.ball = c.createMultiBody(ball_mass, ball_col, ball_vis, basePosition=[0.5, 0, r])
        c.changeDynamics(self.ball, -1, lateralFriction=1.0, rollingFriction=2e-3,
                         spinningFriction=1e-3, restitution=0.0)
        self._finger_target = self.arm.gripper.max_opening / 2
        self._finger_commanded = False
        self._bias = np.zeros(6)
        self._q_goal = np.zeros(6)
        #: called after every control period of execute/hold/servo (e.g. to grab video frames)
        self.on_control_period = None

    @contextlib.contextmanager
    def no_rendering(self):
        """Pause GUI rendering while a scene is built or reset."""
        if self.gui:
            self.client.configureDebugVisualizer(pybullet.COV_ENABLE_RENDERING, 0)
        try:
            yield
        finally:
            if self.gui:
                self.client.configureDebugVisualizer(pybullet.COV_ENABLE_RENDERING, 1)

    # ------------------------------------------------------------------ state
    def reset(self, q: np.ndarray, opening: float | None = None, ball_position=None) -> None:
        """Teleport the arm to joints q (rad) and the gripper to ``opening`` (m, default fully
        open), hold them there, and place the ball (m) at rest."""
        c = self.client
        q = np.asarray(q, dtype=float)
        opening = self.arm.gripper.max_opening if opening is None else opening
        for j, qi in zip(self.joint_ids, q):
            c.resetJointState(self.robot, j, float(qi), 0.0)
        for j in self.finger_ids:
            c.resetJointState(self.robot, j, opening / 2, 0.0)
        self._bias = np.zeros(6)
        self.set_joint_targets(q, np.zeros(6))
        self._finger_commanded = False                  # always re-send the finger command
        self.set_gripper(opening)
        if ball_position is not None:
            self.place_ball(ball_position)
        self.time = 0.0
        self.meter.last = None
        self._period_step = 0
        self._cache.clear()

    @contextlib.contextmanager
    def recording(self):
        """Record the applied torques and measured velocities of every physics step inside the
        block: yields a dict whose "torques" and "qd" are (S, 6) arrays once the block ends."""
        out: dict = {}
        outer, self.meter.records = self.meter.records, []
        try:
            yield out
        finally:
            records = self.meter.records
            if outer is not None:
                outer.extend(records)
            self.meter.records = outer
            out["torques"] = np.concatenate([r[0] for r in records]) if records else np.zeros((0, 6))
            out["qd"] = np.concatenate([r[1] for r in records]) if records else np.zeros((0, 6))

    def place_ball(self, position) -> None:
        """Put the ball at ``position`` (m), at rest."""
        c = self.client
        c.resetBasePositionAndOrientation(self.ball, list(map(float, position)), [0, 0, 0, 1])
        c.resetBaseVelocity(self.ball, [0, 0, 0], [0, 0, 0])
        self._cache.clear()

    def save_state(self) -> int:
        """Snapshot of the whole world (PyBullet ``saveState``); returns its id."""
        return self.client.saveState()

    def restore_state(self, state_id: int) -> None:
        """Return to a snapshot made by :meth:`save_state` (motor targets are not part of it)."""
        self.client.restoreState(stateId=state_id)
        self._cache.clear()

    def snapshot(self) -> tuple:
        """The physics state and the controller's (setpoints, integral bias, finger target):
        :meth:`restore` returns to it with the motors already carrying the arm, so the first
        step after it has no start-up torque jump."""
        return (self.save_state(), self._q_goal.copy(), self._bias.copy(), self._finger_target)

    def restore(self, snap: tuple) -> None:
        """Return to a :meth:`snapshot`: physics, setpoints, bias and gripper command; time 0."""
        state, q_goal, bias, finger = snap
        self.restore_state(state)
        self._bias = bias.copy()
        self.set_joint_targets(q_goal, np.zeros(6))
        self._finger_commanded = False
        self.set_gripper(2.0 * finger)
        self.time = 0.0
        self.meter.last = None
        self._period_step = 0

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured arm joints (6,) rad and velocities (6,) rad/s."""
        if "joints" not in self._cache:
            states = self._fast["getJointStates"](self.robot, self.joint_ids)
            self._cache["joints"] = (np.array([s[0] for s in states]), np.array([s[1] for s in states]))
        q, qd = self._cache["joints"]
        return q.copy(), qd.copy()

    def joint_torques(self) -> np.ndarray:
        """Torques (6,) N·m the motors applied in the last physics step."""
        return np.array([s[3] for s in self.client.getJointStates(self.robot, self.joint_ids)])

    @property
    def setpoint(self) -> np.ndarray:
        """The last joint position setpoint (6,) rad, before the integral loop's bias."""
        return self._q_goal.copy()

    @property
    def gripper_target(self) -> float:
        """The gap (m) the fingers are being driven to."""
        return 2.0 * self._finger_target

    def gripper_opening(self) -> float:
        """Gap between the finger pads, m."""
        if "opening" not in self._cache:
            states = self._fast["getJointStates"](self.robot, self.finger_ids)
            self._cache["opening"] = float(states[0][0] + states[1][0])
        return self._cache["opening"]

    def link_matrix(self, link: int) -> np.ndarray:
        """URDF frame of a link as a 4×4 matrix."""
        s = self._fast["getLinkState"](self.robot, link, computeForwardKinematics=True)
        (px, py, pz), (x, y, z, w) = s[4], s[5]
        # rotation matrix of the quaternion (x, y, z, w), written out; k = 2/|q|² normalises it
        k = 2.0 / (x * x + y * y + z * z + w * w)
        return np.array([
            [1 - k * (y * y + z * z), k * (x * y - z * w), k * (x * z + y * w), px],
            [k * (x * y + z * w), 1 - k * (x * x + z * z), k * (y * z - x * w), py],
            [k * (x * z - y * w), k * (y * z + x * w), 1 - k * (x * x + y * y), pz],
            [0.0, 0.0, 0.0, 1.0]])

    def hand_pose(self) -> np.ndarray:
        """The hand frame H as a 4×4 matrix (m)."""
        if "hand" not in self._cache:
            self._cache["hand"] = self.link_matrix(self.hand_link)
        return self._cache["hand"].copy()

    def ball_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Ball position (3,) m and linear velocity (3,) m/s."""
        if "ball" not in self._cache:
            pos, _ = self._fast["getBasePositionAndOrientation"](self.ball)
            vel, _ = self._fast["getBaseVelocity"](self.ball)
            self._cache["ball"] = (np.array(pos), np.array(vel))
        pos, vel = self._cache["ball"]
        return pos.copy(), vel.copy()

    def ball_touches_fingers(self) -> bool:
        """The ball is held: both finger pads touch it and it lies between them (the gap is
        wider than its radius; closed fingertips pressing on its top touch it too, but hold
        nothing)."""
        if "held" not in self._cache:
            contacts = self._fast["getContactPoints"]
            self._cache["held"] = (self.gripper_opening() > self.ball_radius
                                   and all(len(contacts(self.robot, self.ball, j, -1)) > 0 for j in self.finger_ids))
        return self._cache["held"]

    # ------------------------------------------------------------------ control
    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """New PD setpoints for the six arm joints: position (rad) and velocity (rad/s).

        The motors receive ``q + bias``: the bias is the outer integral loop of :meth:`hold`
        and :meth:`servo` that removes the steady-state sag of PyBullet's position motors
        under gravity (about 6 mm at the hand without it).
        """
        qd = np.zeros(6) if qd is None else qd
        self._q_goal = np.asarray(q, dtype=float).copy()
        self._control(targetPositions=(self._q_goal + self._bias).tolist(),
                      targetVelocities=np.asarray(qd, dtype=float).tolist())

    def set_gripper(self, opening: float) -> None:
        """Drive the fingers towards a gap of ``opening`` m at the configured speed and force."""
        g = self.arm.gripper
        target = float(np.clip(opening, 0.0, g.max_opening)) / 2
        if target == self._finger_target and self._finger_commanded:
            return                                     # the motors already hold this target
        self._finger_target = target
        self._finger_commanded = True
        # stop 0.5 mm short of the finger joints' hard stops, so an open gripper does not ride them
        target = min(target, g.max_opening / 2 - 5e-4)
        for j in self.finger_ids:
            self._fast["setJointMotorControl2"](self.robot, j, pybullet.POSITION_CONTROL,
                                              targetPosition=target, force=g.force,
                                              maxVelocity=g.speed, positionGain=self._finger_gain, velocityGain=1.0)

    def step(self, n: int = 1) -> None:
        """Advance the physics by n steps of 1/physics_hz s, setpoints unchanged."""
        self._run(n)

    def _run(self, n: int, q_targets=None, qd_targets=None, every: int = 1) -> np.ndarray:
        """The one stepping path: ``n`` physics steps; before step ``k`` with ``k % every ==
        0`` the motors get setpoint ``k // every`` of ``q_targets`` ((m, 6) rad, the bias of
        the integral loop added) and ``qd_targets`` (m lists of 6). After every step the
        torque meter reads the motors (unless ``metering`` is off); the readings are reduced
        with NumPy once the run ends. ``physics_wall`` accumulates the wall time inside
        ``stepSimulation`` (for the overhead benchmark). Returns the measured joints
        (n // substeps, 6) at the end of every control period of the run."""
        fast = self._fast
        step, states_of = fast["stepSimulation"], fast["getJointStates"]
        robot, joints, meter, substeps = self.robot, self.joint_ids, self.meter, self.substeps
        if q_targets is not None:
            control = self._control
            q_targets = (np.asarray(q_targets, dtype=float) + self._bias).tolist()
        measured, taus, qds = [], [], []
        metering = self.metering or meter.records is not None
        callback, phase = self.on_control_period, self._period_step
        clock = time.perf_counter
        stepping = 0.0
        states = None
        for k in range(n):
            if q_targets is not None and k % every == 0:
                j = k // every
                control(targetPositions=q_targets[j], targetVelocities=qd_targets[j])
            t0 = clock()
            step()
            stepping += clock() - t0
            boundary = (k + 1) % substeps == 0
            if metering:
                states = states_of(robot, joints)
                _, qd, _, tau = zip(*states)
                taus.append(tau)
                qds.append(qd)
            elif boundary or k == n - 1:
                states = states_of(robot, joints)
            if boundary:
                measured.append([s[0] for s in states])
            if callback is not None and (phase + k + 1) % substeps == 0:
                self._cache.clear()
                callback()
        if taus:
            self._meter_update(np.array(taus), np.array(qds))
        self._period_step = (phase + n) % substeps
        self.physics_wall += stepping
        self.time += n * self.physics_dt
        self._cache.clear()
        if states is not None:
            self._cache["joints"] = (np.array([s[0] for s in states]), np.array([s[1] for s in states]))
        return np.array(measured).reshape(-1, 6)

    def _meter_update(self, tau: np.ndarray, qd: np.ndarray) -> None:
        """Fold the torques (S, 6) N·m and velocities (S, 6) rad/s of S physics steps into the meter."""
        meter = self.meter
        abs_tau = np.abs(tau)
        meter.peak = max(meter.peak, float(abs_tau.max()))
        meter.work += self.physics_dt * float(np.abs(tau * qd).sum())
        steps = np.abs(np.diff(tau, axis=0)).max() if len(tau) > 1 else 0.0
        if meter.last is not None:
            steps = max(steps, np.abs(tau[0] - meter.last).max())
        meter.peak_step = max(meter.peak_step, float(steps))
        meter.last = tau[-1].copy()
        if meter.records is not None:
            meter.records.append((tau, qd))

    def hold(self, duration: float) -> float:
        """Hold the last position setpoint for ``duration`` s (whole control periods), with the
        integral loop pulling the measured joints onto it; returns the simulated time."""
        periods = max(1, int(round(duration / self.control_period)))
        for _ in range(periods):
            self.servo(self._q_goal, integral_gain=HOLD_INTEGRAL_GAIN, velocity=np.zeros(6), ramp=False)
        return periods * self.control_period

    def servo(self, q: np.ndarray, integral_gain: float = SERVO_INTEGRAL_GAIN,
              velocity: np.ndarray | None = None, ramp: bool | None = None) -> float:
        """One control period towards joint setpoint q (rad): the bias integrates the joint
        error of the previous period, then the physics runs; returns the simulated time.

        With ``ramp`` (default: the simulator's ``servo_ramp``) the setpoint moves from the
        previous one to ``q`` in a straight line over the period, a new setpoint every
        physics step, at the constant velocity that takes it there; without, it jumps to
        ``q`` at the start of the period."""
        q_meas, _ = self.joint_state()
        self._bias = np.clip(self._bias + integral_gain * (self._q_goal - q_meas), -BIAS_LIMIT, BIAS_LIMIT)
        q = np.asarray(q, dtype=float)
        if velocity is None:
            velocity = (q - self._q_goal) / self.control_period
        ramp = self.servo_ramp if ramp is None else ramp
        n = self.substeps
        if ramp and n > 1:
            targets = self._q_goal + self._ramp[:, None] * (q - self._q_goal)
            velocities = [np.asarray(velocity, dtype=float).tolist()] * n
            self._q_goal = q.copy()
            self._run(n, targets, velocities, every=1)
        else:
            self.set_joint_targets(q, velocity)
            self._run(n)
        return self.control_period

    def grip(self, opening: float, duration: float) -> float:
        """Move the fingers towards ``opening`` (m) and wait ``duration`` s; returns sim time."""
        self.set_gripper(opening)
        return self.hold(duration)

    def execute(self, traj: Trajectory, record_torques: bool = False, settle: float = 0.0) -> ExecutionStats:
        """Track a joint trajectory with the PD controllers, a setpoint ``(q, q̇)`` sampled from
        the plan every ``setpoint_period`` (default: every physics step, the servo rate).

        Setpoint k is the plan at the end of its span, ``t0 + (k + 1)·T_s``: the motors aim
        where the plan will be when the next setpoint arrives (the bias of the integral loop
        is kept from before). Tracking error is measured against the plan at the end of
        every control period. ``settle`` then holds the final setpoint (see :meth:`hold`).
        The fingers keep their last command. The stats' torque figures cover the trajectory
        (not the settle); the simulator's meter keeps counting through it."""
        every = self.setpoint_substeps
        period = every * self.physics_dt
        n_set = int(np.ceil(traj.duration / period - 1e-9))
        t_set = traj.times[0] + period * np.arange(1, n_set + 1)
        q_set, qd_set, _ = traj.at(t_set)
        with self.meter.window() as motors, self.recording() if record_torques else contextlib.nullcontext({}) as rec:
            measured = self._run(n_set * every, q_set, qd_set.tolist(), every=every)
        if n_set:
            self._q_goal = q_set[-1].copy()
        # tracking error at the end of every control period, against the plan there
        t_meas = traj.times[0] + self.control_period * np.arange(1, len(measured) + 1)
        errors = measured - traj.at(t_meas)[0] if len(measured) else np.zeros((0, 6))
        settle_time = self.hold(settle) if settle > 0 else 0.0
        torques, qd = rec.get("torques", np.zeros((0, 6))), rec.get("qd", np.zeros((0, 6)))
        return ExecutionStats(
            sim_time=n_set * period + settle_time,
            rms_tracking_error=float(np.sqrt(np.mean(errors**2))) if n_set else 0.0,
            max_tracking_error=float(np.abs(errors).max()) if n_set else 0.0,
            torques=torques, qd=qd, **motors)

    # ------------------------------------------------------------------ rendering
    def camera(self, width: int, height: int, target=(0.35, 0.0, 0.2), distance: float = 1.25,
               yaw: float = 50.0, pitch: float = -25.0) -> tuple[list, list]:
        """PyBullet view and projection matrices (column-major, 16 floats each)."""
        view = self.client.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2)
        proj = self.client.computeProjectionMatrixFOV(50, width / height, 0.05, 5.0)
        return view, proj

    @staticmethod
    def project(points: np.ndarray, view, proj, width: int, height: int) -> np.ndarray:
        """Pixel coordinates (N, 2) of world points (N, 3) m in an image from :meth:`camera`."""
        V = np.asarray(view).reshape(4, 4).T
        P = np.asarray(proj).reshape(4, 4).T
        hom = np.column_stack([points, np.ones(len(points))]) @ (P @ V).T
        ndc = hom[:, :3] / hom[:, 3:4]
        return np.column_stack([(ndc[:, 0] + 1) * 0.5 * width, (1 - ndc[:, 1]) * 0.5 * height])

    def render(self, width: int = 480, height: int = 360, **camera) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 from PyBullet's TinyRenderer (works headless);
        ``camera`` keywords as :meth:`camera`."""
        view, proj = self.camera(width, height, **camera)
        _, _, rgba, _, _ = self.client.getCameraImage(width, height, view, proj,
                                                      renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]

    def draw_path(self, points: np.ndarray, color=(0.1, 0.4, 0.9), width: float = 2.0) -> list[int]:
        """Draw a polyline (N, 3) m in the GUI (debug lines); returns their ids."""
        return [self.client.addUserDebugLine(list(a), list(b), list(color), width)
                for a, b in zip(points[:-1], points[1:])]

    # ------------------------------------------------------------------ life cycle
    def close(self) -> None:
        """Disconnect; calling it again does nothing."""
        if not self._closed:
            self._closed = True
            with contextlib.suppress(pybullet.error):
                self.client.disconnect()

    def __reduce_ex__(self, protocol):
        raise TypeError("a Simulator owns a live PyBullet connection and cannot be copied or pickled; "
                        "build a new one from the same arguments")

    def __deepcopy__(self, memo):
        return self.__reduce_ex__(2)

    def __enter__(self) -> Simulator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        with contextlib.suppress(Exception):
            self.close()

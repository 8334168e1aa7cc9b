"""The simulator: one PyBullet world (:class:`~arm6r_gym.sim.scene.Scene`) stepped under the
arm's joint motors. It feeds planned trajectories to the motors at the servo rate, holds and
servos them with an outer integral loop, drives the gripper, and meters the torques of every
physics step; :attr:`Simulator.scene` holds the bodies and readings, :attr:`Simulator.camera`
the renderer and :attr:`Simulator.debug` the GUI's items."""

from __future__ import annotations

import contextlib
import functools
import math
import time
from collections import deque
from collections.abc import Callable

import numpy as np

from arm6r_gym import checks
from arm6r_gym.robot import Arm6R
from arm6r_gym.sim._quiet import pybullet
from arm6r_gym.sim.camera import Camera, DebugItems
from arm6r_gym.sim.meter import ContactMeter, ExecutionStats, TorqueMeter
from arm6r_gym.sim.scene import Scene
from arm6r_gym.trajectory import Trajectory

__all__ = ["SOLVER_ITERATIONS", "Simulator"]

#: Outer integral loop on the joint setpoints: gain per control period at rest (hold) and
#: while servoing (low-level modes), and the largest bias it may build, rad.
HOLD_INTEGRAL_GAIN = 0.8
SERVO_INTEGRAL_GAIN = 0.2
BIAS_LIMIT = 0.1
#: Iterations of PyBullet's constraint solver per physics step (motors, joint stops, contacts).
#: A firm grasp needs this many: with fewer the closed fingers sink into the ball and it slips
#: in the hand (docs/results.md#cheaper-physics).
SOLVER_ITERATIONS = 50
#: Position bandwidth of the joint motors, 1/s. PyBullet's POSITION_CONTROL gain is per
#: physics step (the motor closes ``kp`` of the position error each step), so the simulator
#: sets ``kp = POSITION_BANDWIDTH / physics_hz`` (0.1 at 240 Hz; at most 1, the whole error
#: in one step): another physics rate changes the integration step, not the controller.
POSITION_BANDWIDTH = 24.0
#: The same for the finger motors (gain 0.3 at 240 Hz).
FINGER_BANDWIDTH = 72.0


class Simulator:
    """The arm's world, stepped under its motors.

    arm: the :class:`Arm6R` to build (its URDF is generated); gui: open the PyBullet GUI
    instead of DIRECT; physics_hz: physics rate (240 Hz); control_period: setpoint period
    of the joint PD controllers, s; kp, kd: the motors' per-step position and velocity gains
    (kp default ``POSITION_BANDWIDTH / physics_hz``); solver_iterations: PyBullet's
    constraint-solver iterations per physics step.

    The joints run PyBullet's PD position motors (``POSITION_CONTROL`` with position and
    velocity setpoints, gains ``kp``/``kd``, torque capped at the arm's ``max_effort``).
    :meth:`execute` feeds them a trajectory at the servo rate: a setpoint every physics step,
    or every ``setpoint_period`` s where one asks for a coarser staircase (for comparison).
    :meth:`servo` takes one target per control period; with ``servo_ramp`` it is fed as a
    straight-line ramp over the period, a setpoint every physics step.

    Counters for benchmarks: :attr:`time` (simulated s since the last reset) and
    :attr:`physics_wall` (wall s spent inside PyBullet's ``stepSimulation``).
    """

    def __init__(self, arm: Arm6R, gui: bool = False, physics_hz: float = 240.0,
                 control_period: float = 0.05, kp: float | None = None, kd: float = 1.0,
                 solver_iterations: int = SOLVER_ITERATIONS, setpoint_period: float | None = None,
                 servo_ramp: bool = True):
        n_sub = control_period * physics_hz
        if abs(n_sub - round(n_sub)) > 1e-9 or round(n_sub) < 1:
            raise ValueError(f"control_period {control_period} s must be a whole number of "
                             f"physics steps at {physics_hz} Hz")
        checks.integer("solver_iterations", solver_iterations, low=1)
        n_set = 1.0 if setpoint_period is None else setpoint_period * physics_hz
        if not math.isfinite(n_set) or abs(n_set - round(n_set)) > 1e-9 or round(n_set) < 1:
            raise ValueError(f"setpoint_period {setpoint_period} s must be a whole number of "
                             f"physics steps at {physics_hz} Hz")
        self.arm = arm
        #: constraint-solver iterations per physics step
        self.solver_iterations = int(solver_iterations)
        #: physics steps per trajectory setpoint in :meth:`execute` (1: the servo rate)
        self.setpoint_substeps = int(round(n_set))
        self.servo_ramp = servo_ramp
        self.physics_dt = 1.0 / physics_hz
        self.control_period = control_period
        self.substeps = int(round(n_sub))
        self.kp, self.kd = (min(1.0, POSITION_BANDWIDTH / physics_hz) if kp is None else kp), kd
        self._finger_gain = min(1.0, FINGER_BANDWIDTH / physics_hz)
        self._ramp = np.arange(1, self.substeps + 1) / self.substeps
        self.meter = TorqueMeter()
        #: read the motors after every physics step (peak torque, torque step, work); off
        #: only to measure what it costs
        self.metering = True
        self.gui = gui
        self._closed = False
        #: the bodies and their readings
        self.scene = Scene(arm, gui, self.physics_dt, self.solver_iterations)
        self.camera = Camera(self.scene.client)
        self.debug = DebugItems(self.scene.client)
        fast = self.scene.fast
        self._step, self._states_of = fast["stepSimulation"], fast["getJointStates"]
        self._finger_control = fast["setJointMotorControl2"]
        #: the motors' position gain and torque bound as multiples of the nominal ones
        self.gain_scale, self.force_scale = 1.0, 1.0
        self._bind_motors()
        #: actuation latency, physics steps: commands reach the motors this late (0: at once)
        self.latency_steps = 0
        self._pending: deque = deque()                  # (due tick, call, args, kwargs) under latency
        self._tick = 0
        #: the joint position setpoints last sent to the motors (bias included), for recordings
        self._sent = [0.0] * 6
        self._finger_target = arm.gripper.max_opening / 2
        self._finger_commanded = False
        self._bias = np.zeros(6)
        self._q_goal = np.zeros(6)
        self._period_step = 0
        self._callbacks: list[Callable[[], object]] = []
        self._contacts: list[ContactMeter] = []
        self.time = 0.0
        self.physics_wall = 0.0

    def _bind_motors(self) -> None:
        """Setpoints for the six arm motors, gains and effort bound once (the stepping path's call)."""
        body, joints = self.scene.arm_body, self.scene.joint_ids
        self._control = functools.partial(self.scene.fast["setJointMotorControlArray"], body, joints,
                                          pybullet.POSITION_CONTROL,
                                          positionGains=[self.kp * self.gain_scale] * 6,
                                          velocityGains=[self.kd] * 6,
                                          forces=(np.asarray(self.arm.max_effort) * self.force_scale).tolist())

    # ------------------------------------------------------------------ what can vary
    def set_motor_scales(self, gain: float = 1.0, force: float = 1.0) -> None:
        """The arm motors' position gain and torque bound as ``gain`` and ``force`` times the
        nominal ones (``kp``, the arm's ``max_effort``), at once: the motors get the last
        position setpoint again under the new ones (at rest)."""
        self.gain_scale = checks.number("motor gain scale", gain, low=0, low_open=True)
        self.force_scale = checks.number("motor force scale", force, low=0, low_open=True)
        self._bind_motors()
        self._control(targetPositions=list(self._sent), targetVelocities=[0.0] * 6)

    def set_latency(self, control_periods: int) -> None:
        """Actuation latency: every command to the motors (arm setpoints and the gripper)
        takes effect ``control_periods`` control periods after it is given (0: at once).
        Commands still on their way are dropped by :meth:`reset` and :meth:`restore`."""
        periods = checks.integer("latency", control_periods, low=0)
        self.latency_steps = periods * self.substeps
        self._pending.clear()

    def apply(self, drawn: dict) -> None:
        """Apply an episode's draws of the factors the simulator owns (domain randomization,
        :mod:`arm6r_gym.envs.randomize`; other keys are not its own): ``link_mass_scale`` and
        ``joint_damping`` (:meth:`Scene.set_arm_dynamics`), ``motor_gain_scale`` and
        ``motor_force_scale`` (:meth:`set_motor_scales`), ``latency`` (:meth:`set_latency`)."""
        if "link_mass_scale" in drawn or "joint_damping" in drawn:
            self.scene.set_arm_dynamics(drawn.get("link_mass_scale", 1.0), drawn.get("joint_damping"))
        if "motor_gain_scale" in drawn or "motor_force_scale" in drawn:
            self.set_motor_scales(drawn.get("motor_gain_scale", 1.0), drawn.get("motor_force_scale", 1.0))
        if "latency" in drawn:
            self.set_latency(drawn["latency"])

    def _command(self, call: Callable, *args, **kwargs) -> None:
        """Send a motor command now, or queue it for :attr:`latency_steps` physics steps."""
        if self.latency_steps:
            self._pending.append((self._tick + self.latency_steps, call, args, kwargs))
        else:
            call(*args, **kwargs)

    def _release(self) -> None:
        """Under latency, before a physics step: send the commands now due."""
        pending = self._pending
        while pending and pending[0][0] <= self._tick:
            _, call, args, kwargs = pending.popleft()
            call(*args, **kwargs)
        self._tick += 1

    @contextlib.contextmanager
    def _at_once(self):
        """Commands inside the block reach the motors at once (teleports: reset, restore)."""
        latency, self.latency_steps = self.latency_steps, 0
        self._pending.clear()
        try:
            yield
        finally:
            self.latency_steps = latency

    # ------------------------------------------------------------------ state
    def reset(self, q: np.ndarray, opening: float | None = None) -> None:
        """Teleport the arm to joints q (rad) and the gripper to ``opening`` (m, default fully
        open), at rest, and hold them there."""
        c, scene = self.scene.client, self.scene
        q = np.asarray(q, dtype=float)
        opening = self.arm.gripper.max_opening if opening is None else opening
        for j, qi in zip(scene.joint_ids, q):
            c.resetJointState(scene.arm_body, j, float(qi), 0.0)
        for j in scene.finger_ids:
            c.resetJointState(scene.arm_body, j, opening / 2, 0.0)
        self._bias = np.zeros(6)
        with self._at_once():
            self.set_joint_targets(q, np.zeros(6))
            self._finger_commanded = False              # always re-send the finger command
            self.set_gripper_opening(opening)
        self.time = 0.0
        self.meter.last = None
        self._period_step = 0
        scene.changed()

    def recording(self):
        """Record every physics step inside the block (see :meth:`TorqueMeter.recording`)."""
        return self.meter.recording()

    def snapshot(self) -> tuple:
        """The physics state and the controller's (setpoints, integral bias, finger target):
        :meth:`restore` returns to it with the motors already carrying the arm, so the first
        step after it has no start-up torque jump."""
        return (self.scene.save_state(), self._q_goal.copy(), self._bias.copy(), self._finger_target)

    def restore(self, snap: tuple) -> None:
        """Return to a :meth:`snapshot`: physics, setpoints, bias and gripper command; time 0."""
        state, q_goal, bias, finger = snap
        self.scene.restore_state(state)
        self._bias = bias.copy()
        with self._at_once():
            self.set_joint_targets(q_goal, np.zeros(6))
            self._finger_commanded = False
            self.set_gripper_opening(2.0 * finger)
        self.time = 0.0
        self.meter.last = None
        self._period_step = 0

    @property
    def setpoint(self) -> np.ndarray:
        """The last joint position setpoint (6,) rad, before the integral loop's bias."""
        return self._q_goal.copy()

    @property
    def gripper_target(self) -> float:
        """The gap (m) the fingers are being driven to."""
        return 2.0 * self._finger_target

    def watch_contacts(self, body: int) -> ContactMeter:
        """Measure the arm's contacts with ``body`` after every physics step from now on; the
        returned meter holds them (its ``reset`` starts a new window)."""
        meter = ContactMeter(body)
        self._contacts.append(meter)
        return meter

    @contextlib.contextmanager
    def every_control_period(self, callback: Callable[[], object]):
        """Call ``callback()`` at the end of every control period simulated inside the block
        (the readings are fresh then), e.g. to grab video frames."""
        self._callbacks.append(callback)
        try:
            yield
        finally:
            self._callbacks.remove(callback)

    # ------------------------------------------------------------------ control
    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """New PD setpoints for the six arm joints: position (rad) and velocity (rad/s).

        The motors receive ``q + bias``: the bias is the outer integral loop of :meth:`hold`
        and :meth:`servo` that removes the steady-state sag of PyBullet's position motors
        under gravity.
        """
        qd = np.zeros(6) if qd is None else qd
        self._q_goal = np.asarray(q, dtype=float).copy()
        self._sent = (self._q_goal + self._bias).tolist()
        self._command(self._control, targetPositions=self._sent,
                      targetVelocities=np.asarray(qd, dtype=float).tolist())

    def set_gripper_opening(self, opening: float) -> None:
        """Drive the fingers towards a gap of ``opening`` m at the configured speed and force."""
        g = self.arm.gripper
        target = float(np.clip(opening, 0.0, g.max_opening)) / 2
        if target == self._finger_target and self._finger_commanded:
            return                                     # the motors already hold this target
        self._finger_target = target
        self._finger_commanded = True
        # stop 0.5 mm short of the finger joints' hard stops, so an open gripper does not ride them
        target = min(target, g.max_opening / 2 - 5e-4)
        for j in self.scene.finger_ids:
            self._command(self._finger_control, self.scene.arm_body, j, pybullet.POSITION_CONTROL,
                          targetPosition=target, force=g.force, maxVelocity=g.speed,
                          positionGain=self._finger_gain, velocityGain=1.0)

    def step(self, n: int = 1) -> None:
        """Advance the physics by n steps of 1/physics_hz s, setpoints unchanged."""
        self._run(n)

    def _run(self, n: int, q_targets=None, qd_targets=None, every: int = 1) -> np.ndarray:
        """The one stepping path: ``n`` physics steps; before step ``k`` with ``k % every ==
        0`` the motors get setpoint ``k // every`` of ``q_targets`` ((m, 6) rad, the bias of
        the integral loop added) and ``qd_targets`` (m lists of 6). After every step the
        torque meter reads the motors (unless ``metering`` is off); the readings are reduced
        with NumPy once the run ends. Returns the measured joints (n // substeps, 6) at the
        end of every control period of the run."""
        step, states_of = self._step, self._states_of
        body, joints, meter, substeps = self.scene.arm_body, self.scene.joint_ids, self.meter, self.substeps
        delayed = self.latency_steps > 0
        if q_targets is not None:
            control = functools.partial(self._command, self._control) if delayed else self._control
            q_targets = (np.asarray(q_targets, dtype=float) + self._bias).tolist()
        measured, taus, qds = [], [], []
        recording = meter.records is not None
        sent: list | None
        sent, current = ([] if recording else None), self._sent
        metering = self.metering or recording
        callbacks, phase = self._callbacks, self._period_step
        contacts, contact_points, dt = self._contacts, self.scene.fast["getContactPoints"], self.physics_dt
        clock = time.perf_counter
        stepping = 0.0
        states = None
        for k in range(n):
            if q_targets is not None and k % every == 0:
                j = k // every
                current = q_targets[j]
                control(targetPositions=current, targetVelocities=qd_targets[j])
            if delayed:
                self._release()
            t0 = clock()
            step()
            stepping += clock() - t0
            boundary = (k + 1) % substeps == 0
            for watched in contacts:
                watched.update(contact_points(body, watched.body), dt)
            if metering:
                states = states_of(body, joints)
                _, qd, _, tau = zip(*states)
                taus.append(tau)
                qds.append(qd)
                if recording:
                    sent.append(current)  # type: ignore[union-attr]  # a list when recording
            elif boundary or k == n - 1:
                states = states_of(body, joints)
            if boundary:
                measured.append([s[0] for s in states])  # type: ignore[union-attr]  # read at a boundary
            if callbacks and (phase + k + 1) % substeps == 0:
                self.scene.changed()
                for callback in list(callbacks):
                    callback()
        self._sent = current
        if taus:
            meter.update(np.array(taus), np.array(qds), self.physics_dt,
                         np.array(sent) if recording else None)
        self._period_step = (phase + n) % substeps
        self.physics_wall += stepping
        self.time += n * self.physics_dt
        self.scene.changed(joint_states=states)
        return np.array(measured).reshape(-1, 6)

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
        q_meas, _ = self.scene.joint_state()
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

    def render(self, width: int = 480, height: int = 360, **camera) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of the world (see :meth:`Camera.render`)."""
        return self.camera.render(width, height, **camera)

    # ------------------------------------------------------------------ life cycle
    def close(self) -> None:
        """Disconnect; calling it again does nothing."""
        if not self._closed:
            self._closed = True
            self.scene.close()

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

    # ------------------------------------------------------------------ benchmarks
    def time_primitives(self, physics_steps: int = 0, repeat: int = 0, min_time: float = 0.2) -> dict[str, float]:
        """Wall seconds of the stepping path's primitives, each alone, for the benchmarks.

        ``stepping``: ``physics_steps`` physics steps in a row (PyBullet's stepSimulation and
        nothing else: no setpoints, no readings; the world advances), measured when
        ``physics_steps`` > 0. ``control`` and ``read``, measured when ``repeat`` > 0: the
        median of at least ``repeat`` calls (and ``min_time`` s of them, after one warm-up
        call) of one setpoint to the six arm motors (the present setpoint again, so the
        motors' targets do not change) and of one read of their joint states, as the
        stepping path makes them once per physics step."""
        clock = time.perf_counter
        out: dict[str, float] = {}
        if physics_steps > 0:
            step = self._step
            t0 = clock()
            for _ in range(int(physics_steps)):
                step()
            out["stepping"] = clock() - t0
            self.scene.changed()
        if repeat > 0:
            targets, zero = (self._q_goal + self._bias).tolist(), [0.0] * 6
            body, joints, states_of = self.scene.arm_body, self.scene.joint_ids, self._states_of
            calls = {"control": lambda: self._control(targetPositions=targets, targetVelocities=zero),
                     "read": lambda: states_of(body, joints)}
            for key, fn in calls.items():
                fn()
                samples: list[float] = []
                start = clock()
                while len(samples) < repeat or clock() - start < min_time:
                    t0 = clock()
                    fn()
                    samples.append(clock() - t0)
                    if len(samples) > 100 * repeat:
                        break
                out[key] = float(np.median(samples))
        return out

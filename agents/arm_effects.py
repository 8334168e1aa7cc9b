"""What a policy does to the arm (the action-space study's second table): every physics step of
its episodes recorded by the simulator's 240 Hz meter, folded into figures a reviewer of an
action-space comparison asks for beside success (VICES, Aljalbout et al. 2024).

Per episode (:func:`episode_effects`), from the motors' torques τ, measured velocities q̇ and
position setpoints q* at every physics step of Δt, and the env's ``info`` at every decision:

* ``success`` and ``time_to_success_s``: the task's rule, and the simulated robot time until it
  first held (None where it never did);
* ``torque_step_boundary``: the largest torque change between consecutive physics steps,
  max over joints, within ±30 ms of a decision's start (where one mode's command ends and the
  next begins: a via-point, or a control period of the low-level modes), N·m; the step at the
  episode's first command after reset is left out (the arm's start-up, the same in every mode);
* ``torque_step_max``: the same over the whole episode after its first 20 ms, N·m;
* ``peak_jerk_cmd``: the peak commanded joint jerk, max |Δ³q*| / Δt³ over joints and steps,
  rad/s³ (a cubic through via-points has a jump of acceleration there, a Dirac of jerk that this
  reads as one step's worth; a delta action is a jump of velocity);
* ``energy_j``: Σ |τ · q̇| Δt over joints and steps, J (the meter's work);
* ``limit_steps``: the share of physics steps with a setpoint within :data:`LIMIT_MARGIN` rad of
  a joint limit it was not that close to at the episode's first step (the source arm's top-down
  hand has joint 5 at its +90° limit throughout: sitting there is the task's pose, not a hit),
  and ``ik_failures``: the decisions whose target had no in-limit IK solution;
* ``wall_touched`` / ``wall_contact_steps`` (the over-the-wall task only, else None);
* ``tracking_error``: the largest joint tracking error the env reports over the episode, rad
  (its ``info["tracking_error"]``: commanded against measured joints).

:func:`summarize` gives each figure's mean over episodes (success's rate), and for the time to
success, the median over the episodes that succeeded.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["BOUNDARY_S", "LIMIT_MARGIN", "FIGURES", "episode_effects", "figures", "summarize"]

#: the window each side of a decision's start in which a torque step counts as the boundary's, s
BOUNDARY_S = 0.03
#: the start-up left out of ``torque_step_max``, s
STARTUP_S = 0.02
#: how close to a joint limit a setpoint counts as on it, rad (0.5°)
LIMIT_MARGIN = math.radians(0.5)
#: the figures, their units and what they are (the report's column heads)
FIGURES = (("success", "", "success"), ("time_to_success_s", "s", "robot time to success (median)"),
           ("torque_step_boundary", "N·m", "torque step at decision boundaries"),
           ("torque_step_max", "N·m", "largest torque step"), ("peak_jerk_cmd", "rad/s³", "peak commanded jerk"),
           ("energy_j", "J", "energy ∫ abs(τ·q̇) dt"), ("limit_steps", "", "steps at a joint limit"),
           ("ik_failures", "", "IK failures per episode"), ("wall_touched", "", "wall touched"),
           ("tracking_error", "rad", "largest tracking error"))


def figures(torques: np.ndarray, setpoints: np.ndarray, qd: np.ndarray, dt: float, starts: list[int],
            limits: np.ndarray) -> dict:
    """The torque, jerk, energy and limit figures of one recorded episode: ``torques``, ``qd``,
    ``setpoints`` (S, 6) at every physics step of ``dt`` s, ``starts`` the physics-step index
    at which each decision began, ``limits`` (6, 2) rad."""
    steps = np.abs(np.diff(torques, axis=0)).max(axis=1) if len(torques) > 1 else np.zeros(0)
    # steps[k] is the change from step k to k + 1
    w = int(round(BOUNDARY_S / dt))
    at_boundaries = [float(steps[max(0, b - w): b + w].max()) for b in starts[1:] if len(steps[max(0, b - w): b + w])]
    skip = int(round(STARTUP_S / dt))
    jerk = np.abs(np.diff(setpoints, n=3, axis=0)).max() / dt**3 if len(setpoints) > 3 else 0.0
    near = (setpoints <= limits[:, 0] + LIMIT_MARGIN) | (setpoints >= limits[:, 1] - LIMIT_MARGIN)
    if len(near):
        near &= ~near[0]                     # a joint that starts on its limit: that is the pose
    return {"torque_step_boundary": max(at_boundaries) if at_boundaries else 0.0,
            "torque_step_max": float(steps[skip:].max()) if len(steps) > skip else 0.0,
            "peak_jerk_cmd": float(jerk), "energy_j": float(dt * np.abs(torques * qd).sum()),
            "limit_steps": float(near.any(axis=1).mean()) if len(near) else 0.0}


def episode_effects(env, policy, seed: int) -> dict:
    """One episode of ``policy`` (SB3's ``predict``) in ``env`` (an arm6r-gym env, any
    wrapper), seeded ``seed``, recorded at every physics step: :func:`figures` and the
    episode's success, time to success, IK failures, wall contacts and tracking error."""
    base = env.unwrapped
    sim = base.sim
    obs, _ = env.reset(seed=seed)
    starts, infos, t, first_success, done = [], [], 0.0, None, False
    with sim.recording() as rec:
        while not done:
            starts.append(sum(len(r[0]) for r in sim.meter.records))
            action, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            infos.append(info)
            t += float(info.get("sim_time", 0.0))
            if first_success is None and bool(info.get("is_success", False)):
                first_success = t
            done = terminated or truncated
    row = figures(rec["torques"], rec["setpoints"], rec["qd"], sim.physics_dt, starts, np.asarray(base.arm.limits))
    walls = [i for i in infos if "wall_touched" in i]
    row.update(success=float(bool(infos[-1].get("is_success", False))), time_to_success_s=first_success,
               ik_failures=float(sum(bool(i.get("ik_failed", False)) for i in infos)),
               wall_touched=float(bool(walls[-1]["wall_touched"])) if walls else None,
               wall_contact_steps=float(walls[-1]["wall_contacts"]) if walls else None,
               tracking_error=float(max(float(i.get("tracking_error", 0.0)) for i in infos)),
               decisions=len(infos), sim_time_s=t)
    return row


def summarize(rows: list[dict]) -> dict:
    """The figures over episodes: means (success's is its rate), the time to success's median
    over the episodes that succeeded (None if none did); None for figures no episode has."""
    out: dict = {"episodes": len(rows)}
    for key in {k for r in rows for k in r}:
        values = [r[key] for r in rows if r.get(key) is not None]
        if key == "time_to_success_s":
            out[key] = float(np.median(values)) if values else None
        else:
            out[key] = float(np.mean(values)) if values else None
    return out

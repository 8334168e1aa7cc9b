"""ViaPoint: one via-point (gripper pose) per step."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from arm6r_gym import checks
from arm6r_gym.envs.actions.base import (
    ActionMode,
    DurationRange,
    NoiseTerm,
    Workspace,
    _executed,
    _plan,
    _positive,
    _repeat,
)
from arm6r_gym.kinematics import pose_from_xyzrpy

__all__ = ["UNREACHABLE", "ViaPoint"]

#: What a ViaPoint does with a via-point that has no IK solution.
UNREACHABLE = ("clip", "stay")


class ViaPoint(ActionMode):
    """One via-point (gripper pose) per step; rest-to-rest cubic/quintic segment; then the
    gripper acts."""

    name = "ViaPoint"
    #: the segment duration's encoding, with ``variable_duration``
    DURATIONS = DurationRange(0.5, 2.0)
    TABLE = """\
| index | meaning (`frame="world"`, `orientation="top_down"`) | maps [-1, 1] to |
|---|---|---|
| 0-2 | hand position x, y, z | the workspace box, x 0.25-0.65, y -0.45-0.45, z 0-0.30 m (`frame="hand"`: a step of ±0.10 m from the current hand position; the orientation stays absolute) |
| 3 | yaw of a downward-pointing hand | ±π rad (`orientation="full"`: indices 3-5 are roll ±π, pitch ±π/2, yaw ±π) |
| next | gripper | > 0 close, ≤ 0 open, after the motion (fingers closed on nothing open while the arm moves, `reopen_empty=True`) |
| last (`variable_duration=True`) | segment duration | 0.5-2.0 s (else fixed `duration`, 1.0 s) |

A via-point without an in-limit IK solution (`info["ik_failed"]`, penalised by `ik_penalty`)
is, with `unreachable="clip"` (the default), replaced by the last reachable pose on the
straight way to it: bisection (to 1/1024 of the way) over the positions on the segment from
the commanded hand pose to the via-point, the orientation slerped alike; `info["clipped"]` is
the distance (m) from the asked position to the one executed. With `unreachable="stay"` the
arm does not move (`clipped` is then the whole distance asked)."""

    def __init__(self, frame: str = "world", orientation: str = "top_down",
                 variable_duration: bool = False, duration: float = 1.0,
                 workspace: Workspace | None = None, max_delta: float = 0.10,
                 gripper_time: float = 0.4, settle: float = 0.1, unreachable: str = "clip",
                 reopen_empty: bool = True):
        if frame not in ("world", "hand"):
            raise ValueError(f"frame must be 'world' or 'hand', got {frame!r}")
        if orientation not in ("top_down", "full"):
            raise ValueError(f"orientation must be 'top_down' or 'full', got {orientation!r}")
        checks.flag("variable_duration", variable_duration)
        _positive(duration=duration, max_delta=max_delta, gripper_time=gripper_time)
        if not (isinstance(settle, (int, float)) and 0 <= settle < 60):
            raise ValueError(f"settle must be in [0, 60) s, got {settle!r}")
        if unreachable not in UNREACHABLE:
            raise ValueError(f"unreachable must be one of {UNREACHABLE}, got {unreachable!r}")
        checks.flag("reopen_empty", reopen_empty)
        self.frame, self.orientation, self.unreachable = frame, orientation, unreachable
        self.reopen_empty = bool(reopen_empty)
        self.variable_duration = variable_duration
        self.duration, self.max_delta = duration, max_delta
        self.gripper_time, self.settle = gripper_time, settle
        self.workspace = workspace or Workspace()
        n = 3 + (1 if orientation == "top_down" else 3) + 1 + (1 if variable_duration else 0)
        self.space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)

    def decode(self, action: np.ndarray, hand_pose: np.ndarray) -> tuple[np.ndarray, bool, float]:
        """(4×4 target pose, close gripper?, duration s) from an action."""
        a = np.asarray(action, dtype=float)
        if self.frame == "world":
            p = self.workspace.to_world(a[:3])
        else:
            p = hand_pose[:3, 3] + self.max_delta * a[:3]
        if self.orientation == "top_down":
            rpy = (np.pi, 0.0, np.pi * a[3])
            k = 4
        else:
            rpy = (np.pi * a[3], 0.5 * np.pi * a[4], np.pi * a[5])
            k = 6
        close = bool(a[k] > 0)
        duration = self.DURATIONS.decode(a[k + 1]) if self.variable_duration else self.duration
        return pose_from_xyzrpy(p[0], p[1], p[2], *rpy), close, float(duration)

    def encode(self, position, yaw: float, close: bool, duration: float | None = None) -> np.ndarray:
        """The action that asks for a top-down, world-frame via-point (for scripted policies)."""
        if self.frame != "world" or self.orientation != "top_down":
            raise ValueError("encode() supports frame='world', orientation='top_down'")
        yaw = (yaw + np.pi) % (2 * np.pi) - np.pi
        a = [*self.workspace.to_action(position), yaw / np.pi, 1.0 if close else -1.0]
        if self.variable_duration:
            a.append(self.DURATIONS.encode(duration or self.duration))
        return np.clip(np.array(a, dtype=np.float32), -1, 1)

    def noise_terms(self) -> list[NoiseTerm]:
        """Position noise on the via-point's x, y, z (frame "world": one action unit is the
        workspace box's half-width on that axis; "hand": ``max_delta``), rotation noise on its
        yaw (``orientation="full"``: on roll, pitch and yaw, each angle alike), duration noise on
        the segment's duration (``variable_duration``: 0.75 s an action unit; a fixed duration
        is no action entry and stays exact). The gripper entry stays exact."""
        per_m = self.workspace.per_unit if self.frame == "world" else self.max_delta
        terms = [_repeat(range(3), "action_position_noise", per_m, "0-2: via-point position x, y, z")]
        if self.orientation == "top_down":
            terms.append(_repeat([3], "action_rotation_noise", np.pi, "3: via-point yaw"))
            k = 4
        else:
            terms.append(_repeat([3, 4, 5], "action_rotation_noise", (np.pi, np.pi / 2, np.pi),
                                 "3-5: via-point roll, pitch, yaw"))
            k = 6
        if self.variable_duration:
            terms.append(_repeat([k + 1], "action_duration_noise", self.DURATIONS.per_unit,
                                 "last (`variable_duration=True`): segment duration"))
        return terms

    def apply(self, action, robot):
        T, close, duration = self.decode(action, robot.hand_pose())
        motion, failure = _plan(robot, [T], [duration], via_rule="rest")
        if failure and self.unreachable == "clip":
            reached = robot.last_reachable_toward(T)
            if reached is not None:
                motion, _ = _plan(robot, [reached], [duration], via_rule="rest")
        if motion is None:
            failure["clipped"] = float(np.linalg.norm(T[:3, 3] - robot.commanded_pose()[:3, 3]))
            return failure
        if self.reopen_empty and robot.gripper_empty:
            robot.set_gripper_closed(False)    # closed on nothing: open on the way, to grasp at the end
        info = _executed(robot, motion, self.settle)
        info["clipped"] = 0.0
        if failure:
            info.update(ik_failed=True, ik_reason=failure["ik_reason"],
                        planning_time=info["planning_time"] + failure["planning_time"],
                        clipped=float(np.linalg.norm(T[:3, 3] - robot.pose_of(motion.q_via[-1])[:3, 3])))
        was_closed = robot.gripper_closed
        robot.set_gripper_closed(close)
        if close != was_closed:
            info["sim_time"] += robot.hold(self.gripper_time)
        return info

"""EEDelta: a small Cartesian step of the hand per control period."""

from __future__ import annotations

import time

import numpy as np
from gymnasium import spaces

from arm6r_gym.envs.actions.base import ActionMode, NoiseTerm, Workspace, _positive, _repeat
from arm6r_gym.envs.robot import top_down_pose
from arm6r_gym.kinematics import UnreachablePose

__all__ = ["EEDelta"]


class EEDelta(ActionMode):
    """A small Cartesian step of the hand (and yaw) per control period, solved by the
    closed-form IK every period (the low-level baseline, like panda-gym's "ee")."""

    name = "EEDelta"
    TABLE = """\
| index | meaning | maps [-1, 1] to |
|---|---|---|
| 0-2 | hand displacement dx, dy, dz this control period | ±0.02 m each (target clipped to the workspace box) |
| 3 | yaw change of the downward-pointing hand | ±0.1 rad |
| 4 | gripper | > 0 close, ≤ 0 open |

A target whose nearest IK solution needs more than 0.3 rad of any joint in one period (a
jump to another branch) counts as an IK failure (`ik_reason="joint_jump"`): the arm holds."""

    def __init__(self, max_step: float = 0.02, max_yaw_step: float = 0.1,
                 workspace: Workspace | None = None, max_joint_step: float = 0.3):
        _positive(max_step=max_step, max_yaw_step=max_yaw_step, max_joint_step=max_joint_step)
        self.max_step, self.max_yaw_step = max_step, max_yaw_step
        self.max_joint_step = max_joint_step
        self.workspace = workspace or Workspace()
        self.space = spaces.Box(-1.0, 1.0, shape=(5,), dtype=np.float32)

    def noise_terms(self) -> list[NoiseTerm]:
        """Position noise on the step's displacement dx, dy, dz (``max_step`` an action unit),
        rotation noise on its yaw change (``max_yaw_step``); the gripper entry stays exact."""
        return [_repeat(range(3), "action_position_noise", self.max_step, "0-2: hand displacement dx, dy, dz"),
                _repeat([3], "action_rotation_noise", self.max_yaw_step, "3: yaw change")]

    def apply(self, action, robot):
        a = np.asarray(action, dtype=float)
        T_now = robot.hand_pose()
        yaw = np.arctan2(T_now[1, 0], T_now[0, 0]) + self.max_yaw_step * a[3]
        target = self.workspace.clip(T_now[:3, 3] + self.max_step * a[:3])
        t0 = time.perf_counter()
        info = {"ik_failed": False, "ik_reason": "", "ik_branch": -1}
        try:
            q, branch = robot.solve(top_down_pose(target, yaw))
            if np.abs(q - robot.q_cmd).max() > self.max_joint_step:
                raise UnreachablePose("joint_jump", "the nearest solution is on another branch")
            info["ik_branch"] = branch
        except UnreachablePose as err:
            q = robot.q_cmd
            info.update(ik_failed=True, ik_reason=err.reason)
        info["planning_time"] = time.perf_counter() - t0
        robot.set_gripper_closed(bool(a[4] > 0))
        info["sim_time"] = robot.servo(q)
        return info

"""JointDelta: joint angle steps per control period."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from arm6r_gym.envs.actions.base import ActionMode, NoiseTerm, _positive, _repeat

__all__ = ["JointDelta"]


class JointDelta(ActionMode):
    """Joint angle steps per control period (like panda-gym's "joints")."""

    name = "JointDelta"
    TABLE = """\
| index | meaning | maps [-1, 1] to |
|---|---|---|
| 0-5 | joint angle change this control period | ±0.05 rad each (target clipped to the joint limits) |
| 6 | gripper | > 0 close, ≤ 0 open |"""

    def __init__(self, max_step: float = 0.05):
        _positive(max_step=max_step)
        self.max_step = max_step
        self.space = spaces.Box(-1.0, 1.0, shape=(7,), dtype=np.float32)

    def noise_terms(self) -> list[NoiseTerm]:
        """Joint noise on each of the six joint angle changes (``max_step`` an action unit); the
        gripper entry stays exact."""
        return [_repeat(range(6), "action_joint_noise", self.max_step, "0-5: joint angle changes")]

    def apply(self, action, robot):
        a = np.asarray(action, dtype=float)
        q = robot.clip_to_limits(robot.q_cmd + self.max_step * a[:6])
        robot.set_gripper_closed(bool(a[6] > 0))
        return {"ik_failed": False, "ik_reason": "", "ik_branch": -1, "planning_time": 0.0,
                "sim_time": robot.servo(q)}

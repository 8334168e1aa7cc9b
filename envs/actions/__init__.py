"""Action modes: how an action in [-1, 1]^n becomes motion of the arm, one module per mode.

Every mode has a Box(-1, 1) space, a table of what each entry means (``TABLE``, quoted in
the env docstring and the docs) and ``apply(action, robot) -> info``. Actions arrive
already clipped to [-1, 1] by the environment.
"""

from __future__ import annotations

from arm6r_gym.envs.actions.base import NOISE_FACTORS, ActionMode, DurationRange, NoiseTerm, Workspace, noise_table
from arm6r_gym.envs.actions.eedelta import EEDelta
from arm6r_gym.envs.actions.jointdelta import JointDelta
from arm6r_gym.envs.actions.viapoint import UNREACHABLE, ViaPoint
from arm6r_gym.envs.actions.viasequence import ViaSequence
from arm6r_gym.envs.robot import last_reachable_on_the_way

__all__ = ["ACTION_MODES", "NOISE_FACTORS", "UNREACHABLE", "ActionMode", "DurationRange", "EEDelta", "JointDelta",
           "NoiseTerm", "ViaPoint", "ViaSequence", "Workspace", "last_reachable_on_the_way", "noise_table"]


#: Every action mode, by name.
ACTION_MODES = {m.name: m for m in (ViaPoint, ViaSequence, EEDelta, JointDelta)}

"""arm6r-gym: the 6R manipulator of SPEC.md as Gymnasium environments.

Importing the package registers every environment id in :data:`ENV_IDS`.
"""

from arm6r_gym.envs import ENV_IDS, register_envs
from arm6r_gym.kinematics import UnreachablePose
from arm6r_gym.robot import Arm6R

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "Arm6R", "UnreachablePose", "__version__"]

register_envs()

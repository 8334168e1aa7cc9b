"""The only user of PyBullet: the world of the arm (:mod:`.scene`), stepped under its motors
(:mod:`.control`), the torque meter (:mod:`.meter`), pictures and GUI items (:mod:`.camera`),
and the URDF generated from an :class:`~arm6r_gym.robot.Arm6R` (:mod:`.urdf`)."""

from arm6r_gym.sim.camera import Camera, DebugItems, project
from arm6r_gym.sim.control import SOLVER_ITERATIONS, Simulator
from arm6r_gym.sim.meter import ExecutionStats, TorqueMeter
from arm6r_gym.sim.scene import Scene
from arm6r_gym.sim.urdf import build_urdf

__all__ = ["SOLVER_ITERATIONS", "Camera", "DebugItems", "ExecutionStats", "Scene", "Simulator", "TorqueMeter",
           "build_urdf", "project"]

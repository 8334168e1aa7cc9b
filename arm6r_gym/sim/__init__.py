"""PyBullet facade: a URDF generated from an Arm6R, and the world of the arm and the ball."""

from arm6r_gym.sim.urdf import build_urdf
from arm6r_gym.sim.world import BALL_RADIUS, SOLVER_ITERATIONS, ExecutionStats, Simulator, TorqueMeter

__all__ = ["BALL_RADIUS", "SOLVER_ITERATIONS", "ExecutionStats", "Simulator", "TorqueMeter", "build_urdf"]

"""Benchmarks printed by ``arm6r bench``: every figure beside a reference measured in the same
run, as a ratio. These are goals to read, not timed tests; ``benchmarks/`` holds thin scripts
over these functions.

One module per table: :mod:`.kinematics` (IK, FK, planning), :mod:`.env` (the environments'
speed and overhead), :mod:`.ik_vs_pybullet` (the closed-form IK beside PyBullet's),
:mod:`.accuracy`, :mod:`.soak`, :mod:`.train` (the learner's decisions per second),
:mod:`.compare` (beside panda-gym and Gymnasium-Robotics); :mod:`.report` holds the rows, the table
format and the timer.
"""

from arm6r_gym.apps.bench.accuracy import accuracy_report
from arm6r_gym.apps.bench.compare import bench_compare
from arm6r_gym.apps.bench.env import (
           bench_env,
           bench_tasks,
           measure_env,
           measure_mode,
           overhead_floor,
           overhead_floor_parts,
)
from arm6r_gym.apps.bench.ik_vs_pybullet import bench_ik_vs_pybullet
from arm6r_gym.apps.bench.kinematics import bench_kinematics
from arm6r_gym.apps.bench.report import Row, format_table, machine_description, median_time
from arm6r_gym.apps.bench.soak import soak
from arm6r_gym.apps.bench.train import bench_train, bench_vector

__all__ = ["Row", "accuracy_report", "bench_compare", "bench_env", "bench_ik_vs_pybullet", "bench_kinematics",
           "bench_tasks", "bench_train", "bench_vector", "format_table", "machine_description", "measure_env",
           "measure_mode", "median_time", "overhead_floor", "overhead_floor_parts", "soak"]

"""Kinematics and planning benchmark table (same as ``arm6r bench --only kinematics``).

Run: python benchmarks/bench_kinematics.py
"""

from arm6r_gym.apps.bench import bench_kinematics, format_table

if __name__ == "__main__":
    print(format_table(bench_kinematics(), "Kinematics and planning"))

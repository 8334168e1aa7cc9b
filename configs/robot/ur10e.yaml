# Universal Robots UR10e, a member of the parallel-axes family (docs/howto/ur5e.md).
# DH table, link masses and centres of mass: Universal Robots' published "DH parameters for
# calculations of kinematics and dynamics"; working range and joint speeds: the UR10e datasheet;
# joint torques: the nominal values of Universal Robots' ROS description (joint_limits.yaml).
# Torques and speeds checked against Universal Robots' ROS 2 description, config/ur10e/joint_limits.yaml
# (github.com/UniversalRobots/Universal_Robots_ROS2_Description at 2221ec0f, Oct 2024; it cites the UR10e
# User Manual v5.8 and UR's article "Max. joint torques"): 330, 330, 150, 54, 54, 54 N·m (the CB3 UR10's
# 56 N·m wrists were here before) and 120, 120, 180, 180, 180, 180 deg/s. That file limits the elbow to
# ±180° (a planning convenience for MoveIt, not the arm's range); the datasheet's ±360° is kept here.
name: ur10e
dh:
  d: [0.1807, 0, 0, 0.17415, 0.11985, 0.11655]       # m
  a: [0, -0.6127, -0.57155, 0, 0, 0]                 # m
  alpha_deg: [90, 0, 0, 90, -90, 0]
tool_offset: 0.037           # m, flange to the gripper's closing point H
joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
joint_limits_deg:
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
max_velocity: [2.0944, 2.0944, 3.1416, 3.1416, 3.1416, 3.1416]   # rad/s (base, shoulder 120 deg/s; elbow, wrists 180 deg/s)
max_effort: [330.0, 330.0, 150.0, 54.0, 54.0, 54.0]               # N·m
link_masses: [7.369, 13.051, 3.989, 2.1, 1.98, 0.615]             # kg
link_coms:
  - [0.021, 0.0, 0.027]
  - [0.38, 0.0, 0.158]
  - [0.24, 0.0, 0.068]
  - [0.0, 0.007, 0.018]
  - [0.0, 0.007, 0.018]
  - [0, 0, -0.026]
link_radius: 0.06
gripper:
  finger_length: 0.045
  finger_width: 0.02
  finger_thickness: 0.01
  max_opening: 0.08
  force: 25.0
  speed: 0.25
  mass: 0.02

# Universal Robots UR3e, a member of the parallel-axes family (docs/howto/ur5e.md).
# DH table, link masses and centres of mass: Universal Robots' published "DH parameters for
# calculations of kinematics and dynamics"; working range and joint speeds: the UR3e datasheet
# (wrist 3 turns without end; ±360° here, as Universal Robots' ROS description limits it);
# joint torques: the nominal values of Universal Robots' ROS description (joint_limits.yaml).
# Torques and speeds checked against Universal Robots' ROS 2 description, config/ur3e/joint_limits.yaml
# (github.com/UniversalRobots/Universal_Robots_ROS2_Description at 2221ec0f, Oct 2024; it cites the UR3e
# User Manual v5.8 and UR's article "Max. joint torques"): 54, 54, 28, 9, 9, 9 N·m (the CB3 UR3's 56 and
# 12 N·m were here before) and 180, 180, 180, 360, 360, 360 deg/s. That file limits the elbow to ±180° (a
# planning convenience for MoveIt, not the arm's range); the datasheet's ±360° is kept here.
name: ur3e
dh:
  d: [0.15185, 0, 0, 0.13105, 0.08535, 0.0921]       # m
  a: [0, -0.24355, -0.2132, 0, 0, 0]                 # m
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
max_velocity: [3.1416, 3.1416, 3.1416, 6.2832, 6.2832, 6.2832]   # rad/s (base, shoulder, elbow 180 deg/s; wrists 360 deg/s)
max_effort: [54.0, 54.0, 28.0, 9.0, 9.0, 9.0]                     # N·m
link_masses: [1.98, 3.4445, 1.437, 0.871, 0.805, 0.261]           # kg
link_coms:
  - [0, -0.02, 0]
  - [0.13, 0, 0.1157]
  - [0.05, 0, 0.0238]
  - [0, 0, 0.01]
  - [0, 0, 0.01]
  - [0, 0, -0.02]
link_radius: 0.035
gripper:
  finger_length: 0.045
  finger_width: 0.02
  finger_thickness: 0.01
  max_opening: 0.08
  force: 25.0
  speed: 0.25
  mass: 0.02

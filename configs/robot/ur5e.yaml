# Universal Robots UR5e, a member of the parallel-axes family (docs/howto/ur5e.md). Copy this
# file for another arm of the family: Arm6R.from_yaml(path), gym.make(..., robot_config=path).
# DH table, link masses and centres of mass: Universal Robots' published "DH parameters for
# calculations of kinematics and dynamics"; working range and joint speeds: the UR5e datasheet;
# joint torques: the nominal values of Universal Robots' ROS description (joint_limits.yaml).
# Torques and speeds checked against Universal Robots' ROS 2 description, config/ur5e/joint_limits.yaml
# (github.com/UniversalRobots/Universal_Robots_ROS2_Description at 2221ec0f, Oct 2024; it cites the UR5e
# User Manual v5.8 and UR's article "Max. joint torques"): 150, 150, 150, 28, 28, 28 N·m and 180 deg/s
# every joint, as below. That file limits the elbow to ±180° (a planning convenience for MoveIt, not
# the arm's range); the datasheet's ±360° is kept here.
name: ur5e
dh:                          # standard DH, A_i = Rot_z(q_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)
  d: [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]          # m
  a: [0, -0.425, -0.3922, 0, 0, 0]                   # m
  alpha_deg: [90, 0, 0, 90, -90, 0]
tool_offset: 0.037           # m, flange to the gripper's closing point H (the project's gripper, palm on the flange)
joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
joint_limits_deg:            # working range, every joint
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
  - [-360, 360]
max_velocity: [3.1416, 3.1416, 3.1416, 3.1416, 3.1416, 3.1416]   # rad/s (180 deg/s every joint)
max_effort: [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]               # N·m
link_masses: [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]              # kg, links 1-6
link_coms:                   # m, centre of mass of link i in DH frame i
  - [0, -0.02561, 0.00193]
  - [0.2125, 0, 0.11336]
  - [0.15, 0, 0.0265]
  - [0, -0.0018, 0.01634]
  - [0, 0.0018, 0.01634]
  - [0, 0, -0.001159]
link_radius: 0.045           # m, radius of the drawn link cylinders
gripper:                     # the project's gripper (configs/robot/default.yaml)
  finger_length: 0.045
  finger_width: 0.02
  finger_thickness: 0.01
  max_opening: 0.08
  force: 25.0
  speed: 0.25
  mass: 0.02

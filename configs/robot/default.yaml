# The source's 6R arm (docs/mathematics.md#the-arm-and-its-dh-model). Link lengths are in the source's drawing units and
# become metres through `scale`; every other length in this file is in metres.
# Any arm of the same DH structure loads from a file like this one (Arm6R.from_yaml).
name: arm6r-source
scale: 0.05                 # metres per source unit: 0.41, 0.35, 0.25, 0.15, 0.10 m
lengths:                    # source units (the source's table)
  L1: 8.2                   # base to shoulder, along z0
  L2: 7.0                   # upper arm
  L3: 5.0                   # forearm
  L4: 3.0                   # wrist link
  L5: 2.0                   # wrist point to hand frame H, along the approach axis
joint_limits_deg:           # [lower, upper] per joint; q1 and q6 are unlimited in the source
  - [-180, 180]
  - [-90, 90]
  - [-90, 90]
  - [-90, 90]
  - [-90, 90]
  - [-180, 180]
max_velocity: [3.0, 3.0, 3.0, 4.0, 4.0, 4.0]      # rad/s, per joint (simulator motor limit)
max_effort: [60.0, 60.0, 40.0, 15.0, 10.0, 10.0]  # N·m, per joint (simulator motor limit)
link_radius: 0.03           # m, radius of the drawn link cylinders
link_density: 600.0         # kg/m^3, gives the link masses (hollow-arm density)
gripper:
  finger_length: 0.045      # m, along the approach axis; the tips reach 40% of it past H
  finger_width: 0.02        # m
  finger_thickness: 0.01    # m
  max_opening: 0.08         # m, gap between the pads when fully open
  force: 25.0               # N, closing force of each finger
  speed: 0.25               # m/s, finger speed
  mass: 0.02                # kg, each finger

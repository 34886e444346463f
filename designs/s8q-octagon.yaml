# Eight quadrotors on a regular octagon of 0.8 m circumradius, joint range 35 deg,
# joint axes tilted +/-10 deg tangentially (alternating), as s6q-hexagon. A
# fault-tolerant layout: `smqtool check-design s8q-octagon --faults 1` finds it
# fully actuated and hovering after any single failure with several newtons of
# margin (the hexagon keeps about 0.5 N). Masses and inertias are ESTIMATES.
name: s8q-octagon
description: Eight quadrotors on an octagon, joint axes tilted +/-10 deg tangentially (fault tolerant)
frame:
  mass: 1.3
  inertia: [0.20, 0.20, 0.38]      # [kg m^2] ESTIMATE
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]
  joint_range_deg: 35
  max_thrust: 11.8
quadrotors:
  # positions at angles 0, 45, ..., 315 deg; axis = cos(10) e3 +/- sin(10) t_i,
  # t_i = tangential unit vector [-sin a, cos a, 0]
  - {name: o0, position: [0.8, 0.0, 0.0], joint_axis: [0.0, 0.173648, 0.984808]}
  - {name: o45, position: [0.565685, 0.565685, 0.0], joint_axis: [0.122788, -0.122788, 0.984808]}
  - {name: o90, position: [0.0, 0.8, 0.0], joint_axis: [-0.173648, 0.0, 0.984808]}
  - {name: o135, position: [-0.565685, 0.565685, 0.0], joint_axis: [0.122788, 0.122788, 0.984808]}
  - {name: o180, position: [-0.8, 0.0, 0.0], joint_axis: [0.0, -0.173648, 0.984808]}
  - {name: o225, position: [-0.565685, -0.565685, 0.0], joint_axis: [-0.122788, 0.122788, 0.984808]}
  - {name: o270, position: [0.0, -0.8, 0.0], joint_axis: [0.173648, 0.0, 0.984808]}
  - {name: o315, position: [0.565685, -0.565685, 0.0], joint_axis: [-0.122788, -0.122788, 0.984808]}

# Six quadrotors on a regular hexagon of 0.8 m circumradius, joint range 35 deg.
# A heavy-lift layout with alternating +/-10 deg tangential joint-axis tilt,
# which gives yaw torque authority without tilting the quadrotors' cones as far.
name: s6q-hexagon
description: Six quadrotors on a hexagon, joint axes tilted +/-10 deg tangentially
frame:
  mass: 1.1
  inertia: [0.15, 0.15, 0.29]      # [kg m^2] ESTIMATE
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]
  joint_range_deg: 35
  max_thrust: 11.8
quadrotors:
  # positions at angles 0, 60, ..., 300 deg; axis = cos(10) e3 +/- sin(10) t_i,
  # t_i = tangential unit vector [-sin a, cos a, 0]
  - {name: h0, position: [0.8, 0.0, 0.0], joint_axis: [0.0, 0.173648, 0.984808]}
  - {name: h60, position: [0.4, 0.692820, 0.0], joint_axis: [0.150384, -0.086824, 0.984808]}
  - {name: h120, position: [-0.4, 0.692820, 0.0], joint_axis: [-0.150384, -0.086824, 0.984808]}
  - {name: h180, position: [-0.8, 0.0, 0.0], joint_axis: [0.0, 0.173648, 0.984808]}
  - {name: h240, position: [-0.4, -0.692820, 0.0], joint_axis: [0.150384, -0.086824, 0.984808]}
  - {name: h300, position: [0.4, -0.692820, 0.0], joint_axis: [-0.150384, -0.086824, 0.984808]}

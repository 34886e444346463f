name: bad
frame:
  mass: 0.51
  inertia: [0.045, 0.045, 0.085]
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]
  joint_axis: [0, 0, 1]
  joint_range_deg: 32
  max_thrust: 11.8
quadrotors:
  - {name: q1, position: [0.577, 0.0, 0.0]
  - {name: q2, position: [-0.289, 0.5, 0.0]}
  - {name: q3, position: [-0.289, -0.5, 0.0]}

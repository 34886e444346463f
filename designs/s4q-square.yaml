# Four quadrotors at the corners of a 1 m square (a "plus-size" SmQ).
# Fully actuated; one internal-force dimension more than needed (3n - 6 = 6).
name: s4q-square
description: Four quadrotors on a 1 m square, vertical joint axes
frame:
  mass: 0.70
  inertia: [0.07, 0.07, 0.13]      # [kg m^2] ESTIMATE: carbon square frame
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]
  joint_axis: [0, 0, 1]
  joint_range_deg: 32
  max_thrust: 11.8
quadrotors:
  - {name: ne, position: [0.5, 0.5, 0.0]}
  - {name: se, position: [-0.5, 0.5, 0.0]}
  - {name: sw, position: [-0.5, -0.5, 0.0]}
  - {name: nw, position: [0.5, -0.5, 0.0]}

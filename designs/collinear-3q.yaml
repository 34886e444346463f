# A singular design (Proposition 1): three quadrotors on one line along E^o.
# B(d) has rank 5; rotation about the line (E^o axis) cannot be actuated.
# Useful as a test case and as a warning: adding a third quadrotor does not
# by itself give full actuation.
name: collinear-3q
description: Three collinear quadrotors - singular, rank 5 (Proposition 1)
frame:
  mass: 0.45
  inertia: [0.060, 0.003, 0.062]   # [kg m^2] ESTIMATE: 1.6 m bar along E
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]
  joint_axis: [0, 0, 1]
  joint_range_deg: 32
  max_thrust: 11.8
quadrotors:
  - {name: west, position: [0.0, -0.7, 0.0]}
  - {name: mid, position: [0.0, 0.0, 0.0]}
  - {name: east, position: [0.0, 0.7, 0.0]}

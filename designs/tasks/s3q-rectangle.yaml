# S3Q rectangle tracking (paper Section VI-B, Fig. 8(a)): the CoM follows a
# horizontal rectangle at the level hover attitude (R_d = I). The paper does
# not give the rectangle's size or speed; we use 2 m x 1 m with 0.25 m
# rounded corners, one lap in 24 s with 3 s smooth speed ramps: cruise speed
# about 0.31 m/s, corner acceleration v^2 / r ~ 0.39 m/s^2 (~0.9 N of the ~14 N
# available sideways): well inside the feasible set, like the red orbit of
# Fig. 4(b). Use with design s3q-prototype.
name: s3q-rectangle
description: S3Q horizontal rectangle at level attitude (paper Section VI-B, Fig. 8(a))
point: com
attitude: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0}
trajectory:
  primitive: rectangle
  center: [0.0, 0.0, -1.5]       # F_W (NED) [m]
  size: [2.0, 1.0]               # along N, along E [m]
  corner_radius: 0.25            # [m]
  laps: 1
  direction: cw                  # seen from above
  duration_s: 24.0
  timing: ramp
  ramp_s: 3.0

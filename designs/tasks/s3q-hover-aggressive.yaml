# Aggressive variant of the S3Q hover task (not in the paper): hover, then a
# quick 1.5 m step east in 0.6 s (minimum-jerk), then hover again. The peak
# acceleration of a minimum-jerk step is 5.77 d / T^2 = 24 m/s^2, i.e. a
# lateral force of about 55 N, far beyond the ~14 N the s3q-prototype can push
# sideways while hovering (32 deg joints). Infeasible as given; the paper's
# point (Section III-B) is that it becomes feasible when slowed down.
name: s3q-hover-aggressive
description: S3Q hover with a fast 1.5 m step east (infeasible as given)
point: com
attitude: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0}
trajectory:
  primitive: waypoints
  points:
    - {position: [0.0, 0.0, -1.5]}
    - {position: [0.0, 0.0, -1.5], duration_s: 2.0}   # hold (zero-length segment)
    - {position: [0.0, 1.5, -1.5], duration_s: 0.6}   # the step
    - {position: [0.0, 1.5, -1.5], duration_s: 2.0}   # hold

# Aggressive version of s3q-rectangle (the blue orbit of Fig. 4(b), Section
# III-B): the same 2 m x 1 m rectangle in 2.5 s. Cruise speed ~3 m/s, so the
# 0.25 m corners need v^2 / r ~ 36 m/s^2 (about 80 N sideways, against 14-20 N
# available at level attitude, depending on the direction). Infeasible as given.
name: s3q-rectangle-aggressive
description: S3Q rectangle flown ten times too fast (infeasible as given)
point: com
attitude: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0}
trajectory:
  primitive: rectangle
  center: [0.0, 0.0, -1.5]
  size: [2.0, 1.0]
  corner_radius: 0.25
  laps: 1
  direction: cw
  duration_s: 2.5
  timing: ramp
  ramp_s: 0.3

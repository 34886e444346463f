# Aggressive version of s2q-circle (the blue orbit of Fig. 4(a), Section
# III-B): the same circle, 2 laps in 2.6 s (period ~1.2 s): centripetal
# acceleration ~13 m/s^2 (about 20 N sideways against ~9.4 N available), and
# the 0.15 s speed ramps need up to ~32 m/s^2 along the path. Infeasible as given.
name: s2q-circle-aggressive
description: S2Q tool-tip circle flown six times too fast (infeasible as given)
point: tool-tip
attitude:
  pointing: {yaw_deg: 45, pitch_deg: 0}
trajectory:
  primitive: circle
  center: [0.0, 0.0, -1.5]
  radius: 0.5
  laps: 2
  start_angle_deg: 0
  direction: cw
  duration_s: 2.6
  timing: ramp
  ramp_s: 0.15

# S2Q circle tracking (paper Section VI-C, Fig. 9(a)): the tool tip follows a
# horizontal circle while the tool keeps a fixed pointing direction, pitch 0
# and yaw 45 deg. The S2Q (rank 5) cannot control roll about its bar (Eq.
# (16)), so the attitude is given as the pointing direction of the bar
# r_d = R_d e1 (Eqs. (27)-(29)). Radius and speed are not in the paper: we use
# r = 0.5 m, 2 laps in 16 s (period ~7.5 s with 1 s ramps): centripetal
# acceleration ~0.35 m/s^2, and at most ~0.8 m/s^2 along the path in the ramps
# (~1.2 N of the ~9.4 N available sideways). Use with design s2q-prototype
# (tool tip on the bar's line, condition (17)).
name: s2q-circle
description: S2Q tool-tip horizontal circle, pitch 0, yaw 45 deg (paper Section VI-C, Fig. 9(a))
point: tool-tip
attitude:
  pointing: {yaw_deg: 45, pitch_deg: 0}
trajectory:
  primitive: circle
  center: [0.0, 0.0, -1.5]       # F_W (NED) [m]
  radius: 0.5                    # [m]
  laps: 2
  start_angle_deg: 0
  direction: cw
  duration_s: 16.0
  timing: ramp
  ramp_s: 1.0

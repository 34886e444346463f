# S2Q stabilisation for the tool-tip contact experiment (paper Section VI-C,
# Fig. 9(b)): the geometric centre of the two quadrotors (the system CoM of the
# symmetric s2q-prototype) holds [0, 0, -1.5] m (NED, 1.5 m up) with the bar
# pointing North, level. Use with design s2q-prototype and scenario s2q-contact.
name: s2q-hover
description: S2Q hover, bar pointing North (paper Section VI-C, Fig. 9(b))
point: com
attitude:
  pointing: {yaw_deg: 0, pitch_deg: 0}
trajectory:
  primitive: hover
  position: [0.0, 0.0, -1.5]     # F_W (NED) [m]
  duration_s: 40.0

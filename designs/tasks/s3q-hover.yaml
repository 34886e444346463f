# S3Q hovering experiment (paper Section VI-B, Fig. 6): hold the level hover
# posture (R_d = I) at a fixed position for 30 s. The required wrench is the
# gravity wrench G, the cross in Fig. 4(b). Use with design s3q-prototype.
# Position: the paper writes x_o -> [0; 0; 1.5] m for its interaction test;
# in NED, 1.5 m above the origin is D = -1.5 (position does not change U_d).
name: s3q-hover
description: S3Q hover at level attitude (paper Section VI-B, Fig. 6)
point: com
attitude: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0}
trajectory:
  primitive: hover
  position: [0.0, 0.0, -1.5]     # F_W (NED) [m]
  duration_s: 30.0

# S3Q prototype of the paper (Section VI, Fig. 1, Table I).
# Three AscTec Hummingbird quadrotors on passive spherical joints at the corners
# of an equilateral triangle with 1 m sides, joint axes along D (p_i = e3),
# joint range 32 deg, 0.6 kg and 11.8 N maximum thrust each.
# Frame mass = 2.31 kg (Table I system weight) - 3 x 0.6 kg = 0.51 kg.
# ESTIMATES (not in the paper): frame inertia, quadrotor inertia, frame CoM at
# the triangle's centroid in the joint plane.
name: s3q-prototype
description: S3Q prototype, paper Section VI (inertias are estimates)
gravity: 9.81
frame:
  mass: 0.51                       # [kg] 2.31 - 3 x 0.6
  inertia: [0.045, 0.045, 0.085]   # [kg m^2] ESTIMATE: carbon triangle, 0.51 kg
defaults:
  mass: 0.6                        # [kg] Hummingbird (Section VI)
  inertia: [0.0034, 0.0034, 0.0060]  # [kg m^2] ESTIMATE, Hummingbird class
  joint_axis: [0, 0, 1]            # p_i = e3 (D axis) to maximise payload
  joint_range_deg: 32              # phi_i (Section VI)
  max_thrust: 11.8                 # [N] lambda_bar_i (Section VI)
quadrotors:                        # positions x_i^o in F_O (NED) [m]; circumradius 1/sqrt(3)
  - {name: q1, position: [0.577350269, 0.0, 0.0]}
  - {name: q2, position: [-0.288675135, 0.5, 0.0]}
  - {name: q3, position: [-0.288675135, -0.5, 0.0]}
reference:
  - {figure: mass_kg, value: 2.31, label: "Table I, system weight"}
  - {figure: max_payload_kg, value: 1.2, label: "Table I, payload",
     note: "measurement method not given in the paper"}
  - {figure: max_horizontal_force_N, value: 20, label: "Table I, horizontal force",
     note: "the paper does not define it; see also max_lateral_force_N (hovering)"}

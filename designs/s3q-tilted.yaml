# S3Q prototype geometry with each joint axis tilted 15 deg OUTWARD (away from
# the centroid, in the radial plane): p_i = cos(15) e3 + sin(15) r_i.
# Measured with `smqtool check-design` against s3q-prototype: yaw torque at hover
# 8.59 vs 8.18 N m (+5 %), lateral force while hovering 15.24 vs 14.16 N (+8 %);
# roll/pitch torque unchanged (they are bound by the rotors' thrust, not the
# joints), payload unchanged, horizontal force with free vertical force lower
# (17.71 vs 18.76 N). Each joint sits 15 deg off vertical at hover.
name: s3q-tilted
description: S3Q prototype with joint axes tilted 15 deg outward
frame:
  mass: 0.51
  inertia: [0.045, 0.045, 0.085]   # [kg m^2] ESTIMATE (as s3q-prototype)
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]
  joint_range_deg: 32
  max_thrust: 11.8
quadrotors:
  # r_i = radial unit vectors at 0, 120, 240 deg; sin(15) = 0.258819, cos(15) = 0.965926
  - {name: q1, position: [0.577350269, 0.0, 0.0], joint_axis: [0.258819, 0.0, 0.965926]}
  - {name: q2, position: [-0.288675135, 0.5, 0.0], joint_axis: [-0.129410, 0.224144, 0.965926]}
  - {name: q3, position: [-0.288675135, -0.5, 0.0], joint_axis: [-0.129410, -0.224144, 0.965926]}

# A 1,000-candidate capability sweep of the S3Q prototype's triangle (used by
# tests/benchmarks/bench_sweep.py): size, joint-axis tilt, joint range and
# rotor thrust sampled by a scrambled Sobol sequence (seeded). Which designs
# carry 1.5 kg and still resist 6 N m of yaw torque, at the least mass and the
# largest hover margin?
name: capability-sobol
description: Sobol sweep of triangle size, tilt, joint range and thrust (1,000 candidates)
base: s3q-prototype
frame_model:
  hub_mass_kg: 0.15
  arm_mass_kg_per_m: 0.35
parameters:
  polygon.n: {values: [3]}
  polygon.circumradius_m: {bounds: [0.35, 1.0]}
  tilt.outward_deg: {bounds: [0, 25]}
  joint_range_deg: {bounds: [15, 45]}
  max_thrust_N: {bounds: [8, 16]}
sampling: {method: sobol, samples: 1000, seed: 0}
constraints:
  - max_payload_kg >= 1.5
  - max_torque_Nm.yaw >= 6
objectives:
  - minimize: mass_kg
  - maximize: hover_margin

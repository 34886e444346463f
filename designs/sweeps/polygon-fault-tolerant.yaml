# The lightest regular-polygon SmQ that stays fully actuated and can still hover carrying 1 kg after
# any single quadrotor failure (check-design --faults 1). Quadrotors as on the S3Q prototype (AscTec
# Hummingbird: 0.6 kg, 11.8 N, 32 deg joints); the frame is a hub plus carbon arms (frame_model).
name: polygon-fault-tolerant
description: Lightest regular polygon that hovers with 1 kg after any single failure
base: s3q-prototype
frame_model:
  hub_mass_kg: 0.15                # [kg] hub, electronics
  arm_mass_kg_per_m: 0.35          # [kg/m] carbon tube and joint mounts
parameters:
  polygon.n: {values: [4, 5, 6, 7, 8]}
  polygon.circumradius_m: {range: {start: 0.4, stop: 1.0, step: 0.2}}
constraints:
  - fault_tolerant
  - faults.max_payload_kg.min >= 1.0
metrics:
  - faults.hover_margin.min
objectives:
  - minimize: mass_kg
best: 1

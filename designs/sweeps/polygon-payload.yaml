# The lightest regular-polygon SmQ that carries 1.5 kg with a hover margin of
# at least 5 N and certifies the s3q-rectangle task. Quadrotors as on the S3Q
# prototype (AscTec Hummingbird: 0.6 kg, 11.8 N, 32 deg joints); the frame is
# a hub plus carbon arms (frame_model), so a bigger frame weighs more.
name: polygon-payload
description: Lightest regular polygon carrying 1.5 kg (hover margin >= 5 N, certifies s3q-rectangle)
base: s3q-prototype
frame_model:
  hub_mass_kg: 0.15                # [kg] hub, electronics
  arm_mass_kg_per_m: 0.35          # [kg/m] carbon tube and joint mounts
parameters:
  polygon.n: {values: [3, 4, 5, 6]}
  polygon.circumradius_m: {range: {start: 0.4, stop: 1.0, step: 0.15}}
  tilt.outward_deg: {values: [0, 10, 20]}
constraints:
  - max_payload_kg >= 1.5
  - hover_margin >= 5
  - tasks.s3q-rectangle.certified
objectives:
  - minimize: mass_kg
  - maximize: hover_margin
best: 3

# Continuous version of polygon-payload for `smqtool design optimize`: the
# lightest regular polygon (3 to 6 quadrotors, any size, joint axes tilted 0 to
# 20 deg outward) that carries 1.5 kg with a hover margin of at least 5 N.
# Frame: hub plus carbon arms (frame_model), so a bigger frame weighs more.
name: polygon-optimize
description: Lightest regular polygon carrying 1.5 kg with a 5 N hover margin (differential evolution)
base: s3q-prototype
frame_model:
  hub_mass_kg: 0.15
  arm_mass_kg_per_m: 0.35
parameters:
  polygon.n: {bounds: [3, 6]}
  polygon.circumradius_m: {bounds: [0.3, 1.2]}
  tilt.outward_deg: {bounds: [0, 20]}
constraints:
  - max_payload_kg >= 1.5
  - hover_margin >= 5
objectives:
  - minimize: mass_kg
optimizer: {seed: 0, maxiter: 20, popsize: 6}

# As s8q-quadrotor-loss, but the failure is never detected: the allocator
# keeps giving q2 its share of the wrench, which it does not deliver.
# Use with: s8q-octagon s3q-hover.
name: s8q-quadrotor-loss-undetected
description: s8q-octagon hover, q2 dead at 5 s, never detected
seed: 11
duration: 12
sensor: {position_noise: 0.002, attitude_noise_deg: 0.3, velocity_noise: 0.02, rate_noise_deg: 1.5, delay: 0.01}
faults:
  - {quadrotor: q2, at: 5.0, mode: dead}

# A quadrotor dies in flight and the controller learns it 0.1 s later
# (issue 20, "faults"). Hover of the fault-tolerant ring of eight: q2 (o45)
# gives no thrust from t = 5 s on, keeps its mass on its joint; from
# t = 5.1 s the allocator shares the wrench among the seven others
# (model/failures.with_failed). MOCAP-like noise as s3q-hover-lab, no gusts.
# Use with: s8q-octagon s3q-hover.
name: s8q-quadrotor-loss
description: s8q-octagon hover, q2 dead at 5 s, detected 0.1 s later
seed: 11
duration: 12
sensor: {position_noise: 0.002, attitude_noise_deg: 0.3, velocity_noise: 0.02, rate_noise_deg: 1.5, delay: 0.01}
faults:
  - {quadrotor: q2, at: 5.0, mode: dead, detected_after: 0.1}

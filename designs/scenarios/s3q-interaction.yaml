# S3Q compliant interaction (paper Section VI-B, Fig. 8(b)): hovering at
# [0, 0, -1.5] m (NED; 1.5 m up), pushes in N, E and D at different points of
# the frame at about t = 4, 7, 12, 15, 21 s, no force sensor. High attitude
# stiffness k_r gives priority to the attitude, as in the paper; the position
# gives way in proportion to the push (e_x = f / k_x). The paper's wrench
# magnitudes are not printed: 3-4 N pushes are ESTIMATES. Sensing as in
# s3q-hover-lab. Use with: s3q-prototype s3q-hover --duration 25.
name: s3q-interaction
description: S3Q under external pushes in N, E, D (Section VI-B, Fig. 8(b))
seed: 2
duration: 25
controller: {k_x: 20, k_r: 30, k_v: 8, eta: [1.0, 1.1, 1.2]}
sensor: {position_noise: 0.002, attitude_noise_deg: 0.3, velocity_noise: 0.02, rate_noise_deg: 1.5, delay: 0.025}
disturbance: {force_std: 0.3, torque_std: 0.2, correlation_time: 1.0}
low_level: {bandwidth: 20, damping: 0.8, thrust_lag: 0.05}
events:
  - {start: 3.0, end: 5.0, force: [3.0, 0, 0], frame: world, point: com}                # (1) push north
  - {start: 6.0, end: 8.0, force: [0, 3.0, 0], frame: world, point: [0.577, 0, 0]}      # (2) east, at q1's corner
  - {start: 11.0, end: 13.0, force: [0, 0, 3.0], frame: world, point: [-0.289, 0.5, 0]} # (3) down, at q2's corner
  - {start: 14.0, end: 16.0, force: [0, 0, 4.0], frame: world, point: [0.3, 0, 0]}     # (4) down, off-centre
  - {start: 20.0, end: 22.0, force: [0, 0, 4.0], frame: world, point: [-0.15, -0.26, 0]} # (5) down, other side

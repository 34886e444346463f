# S2Q tool-tip point contact (paper Section VI-C, Fig. 9(b)): stabilising the
# tool tip, point-contact forces at the tool tip along N, E and D at about
# t = 8, 20, 32 s. A force at the tool tip, which lies on the bar's line
# (condition (17)), makes no moment about the unactuated bar axis. High k_x
# gives priority to the position, as in the paper. Forces are ESTIMATES.
# Use with: s2q-prototype s2q-hover.
name: s2q-contact
description: S2Q with point-contact forces at the tool tip (Section VI-C, Fig. 9(b))
seed: 4
duration: 40
controller: {k_x: 30, k_r: 4, k_v: 5}
sensor: {position_noise: 0.002, attitude_noise_deg: 0.3, velocity_noise: 0.02, rate_noise_deg: 1.5, delay: 0.025}
disturbance: {force_std: 0.3, torque_std: 0.0, correlation_time: 1.0}   # as s2q-circle-lab
low_level: {bandwidth: 20, damping: 0.8, thrust_lag: 0.05}
roll_damping: 0.05
events:
  - {start: 6.0, end: 10.0, force: [-2.0, 0, 0], frame: world, point: tool-tip}   # (1) along N (pushing back on the tip)
  - {start: 18.0, end: 22.0, force: [0, 2.0, 0], frame: world, point: tool-tip}   # (2) along E
  - {start: 30.0, end: 34.0, force: [0, 0, 2.0], frame: world, point: tool-tip}   # (3) along D

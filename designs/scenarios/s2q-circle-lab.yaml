# S2Q circle in the lab (paper Section VI-C, Fig. 9(a): RMS 2.7 cm / 5.6 deg,
# roll RMS 1.4 deg). Sensing, delay, gusts and low-level loop as the S3Q lab
# scenarios (ESTIMATES); roll_damping is Lemma 1's unmodelled aerodynamic
# damping b_u about the bar (ESTIMATE). Use with: s2q-prototype s2q-circle.
name: s2q-circle-lab
description: S2Q circle with MOCAP noise, link delay, gusts and model error (Section VI-C)
seed: 3
duration: 16
controller: {k_x: 15, k_r: 6, k_v: 4}
initial_error: {position: [0.03, -0.03, 0.02], attitude_deg: [2, 1, 1]}
sensor: {position_noise: 0.002, attitude_noise_deg: 0.3, velocity_noise: 0.02, rate_noise_deg: 1.5, delay: 0.025}
disturbance: {force_std: 0.3, torque_std: 0.0, correlation_time: 1.0}   # no gust torque: nothing restores roll (k_u = 0 in (43)) with the CoM on the bar
mismatch: {mass_scale: 1.05, inertia_scale: 1.2}
low_level: {bandwidth: 20, damping: 0.8, thrust_lag: 0.05}
roll_damping: 0.05

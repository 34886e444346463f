# S3Q rectangle tracking in the lab (paper Section VI-B, Fig. 8(a): RMS 4.6 cm / 4.2 deg).
# Plausible stand-ins for what the paper does not give (all ESTIMATES):
# MOCAP-like pose noise, a low-pass-filtered velocity, 25 ms of delay (remote PC
# + XBee link), unmodelled aerodynamics as slowly varying gusts, 5 % mass and
# 20 % inertia error, and a 20 rad/s low-level attitude loop with 50 ms thrust
# lag for the `quadrotors` plant (as s3q-hover-lab). Use with: s3q-prototype s3q-rectangle.
name: s3q-rectangle-lab
description: S3Q rectangle with MOCAP noise, link delay, gusts and model error (Section VI-B)
seed: 1
duration: 24
control_rate_hz: 500
sim_rate_hz: 1000
controller: {k_x: 30, k_r: 12, k_v: 8, eta: [1.0, 1.1, 1.2]}
sensor: {position_noise: 0.002, attitude_noise_deg: 0.3, velocity_noise: 0.02, rate_noise_deg: 1.5, delay: 0.025}
disturbance: {force_std: 0.3, torque_std: 0.2, correlation_time: 1.0}   # e.g. joint offsets, thrust mismatch
mismatch: {mass_scale: 1.05, inertia_scale: 1.2}
low_level: {bandwidth: 20, damping: 0.8, thrust_lag: 0.05}

# S3Q joint-offset study (MuJoCo multibody plant, issue "multibody validation"):
# the gains, 25 ms measurement delay and 20 rad/s low-level attitude loop with
# 50 ms thrust lag of s3q-hover-lab, but deterministic (no noise, no gusts, no
# mismatch), so that only the multibody model decides whether a perturbation
# dies out. Starts 5 cm and (3, 2, 1) deg off the hover pose. Run it on copies
# of s3q-prototype with `joint_offset` set per quadrotor (or in `defaults`),
# e.g. -0.03 = joint 3 cm below the quadrotor's CoM (docs/mujoco.md, "Joint
# offset study"). Use with: s3q-prototype s3q-hover (plant mujoco).
name: s3q-joint-offset
description: S3Q hover perturbation for the joint-offset study (deterministic, lab gains, 25 ms delay)
seed: 5
duration: 20
control_rate_hz: 500
sim_rate_hz: 1000
controller: {k_x: 30, k_r: 12, k_v: 8, eta: [1.0, 1.1, 1.2]}
initial_error: {position: [0.05, 0, 0], attitude_deg: [3, 2, 1]}
sensor: {delay: 0.025}
low_level: {bandwidth: 20, damping: 0.8, thrust_lag: 0.05}

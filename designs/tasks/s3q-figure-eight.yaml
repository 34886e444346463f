# Example of a sampled (CSV) task, not from the paper: the S3Q flies a figure
# eight (1.2 m x 0.6 m, 20 s, smooth start and stop) while its yaw swings
# +-20 deg; the attitude comes from the CSV's angle columns, so this file has
# no attitude key. The CSV is rounded to 6 decimals, so we let the quintic
# smoothing spline absorb 1e-6 m / 1e-4 deg of noise (see the README, "Task
# files", for the smoothing differentiation). Use with design s3q-prototype.
name: s3q-figure-eight
description: S3Q figure eight from a sampled CSV trajectory (format example)
point: com
trajectory:
  primitive: sampled
  csv: s3q-figure-eight.csv        # relative to this file
  position_noise_m: 1.0e-6
  attitude_noise_deg: 1.0e-4

# The S3Q prototype loses a quadrotor while hovering (issue 20): after any
# single failure it is no longer fully actuated and cannot hover
# (`smqtool check-design s3q-prototype --faults 1`: not fault tolerant), so
# the run ends as lost, whether or not the failure is detected.
# Use with: s3q-prototype s3q-hover.
name: s3q-quadrotor-loss
description: S3Q hover, q2 dead at 5 s, detected 0.1 s later (the platform is lost)
seed: 13
duration: 10
faults:
  - {quadrotor: q2, at: 5.0, mode: dead, detected_after: 0.1}

# An unknown payload and tired batteries (issue 20): 0.3 kg rigidly attached
# 10 cm forward and 5 cm below the frame's CoM, and every rotor giving 95 % of
# its command. The controller keeps the design's model; without integral
# action it settles with a height and attitude offset.
# Use with: s3q-prototype s3q-hover.
name: s3q-payload
description: S3Q hover with an unknown 0.3 kg payload off the CoM and 95 % thrust
seed: 14
duration: 10
payload: {mass_kg: 0.3, com_m: [0.10, 0.0, 0.05]}
thrust_scale: 0.95

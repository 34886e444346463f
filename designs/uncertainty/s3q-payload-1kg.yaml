# The worked example of docs/robust.md: an unknown payload of 0-1 kg within 5 cm of the
# centre (and up to 10 cm below it), every rotor at 90 % of its rated thrust.
name: s3q-payload-1kg
description: unknown 0-1 kg payload within 5 cm of the centre, 90 % thrust
payload: {mass_kg: [0, 1.0], com_m: {min: [-0.05, -0.05, 0.0], max: [0.05, 0.05, 0.1]}}
thrust_scale: [0.9, 1.0]

name: payload-1kg-one-dead
description: 0-1 kg payload, one dead quadrotor between 4 and 20 s, detected after 0.1 s
payload: {mass_kg: [0, 1.0], com_m: {min: [-0.05, -0.05, 0.0], max: [0.05, 0.05, 0.1]}}
faults: {count: 1}
campaign:
  fault: {window_s: [4, 20], mode: dead, detected_after_s: 0.1}

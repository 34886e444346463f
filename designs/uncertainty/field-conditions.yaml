# Field conditions: a 0.5 kg payload known to a 4 cm box, the airframe's mass known to 5 %,
# batteries that sag to 85 % thrust, joints 2 degrees short of the catalogue, and gusts.
name: field-conditions
description: payload, mass, thrust sag, joint range and a disturbance box
payload: {mass_kg: [0, 0.5], com_m: {min: [-0.02, -0.02, 0.0], max: [0.02, 0.02, 0.04]}}
mass_scale: [0.95, 1.05]
inertia_scale: [0.9, 1.1]
thrust_scale: [0.85, 1.0]
joint_range_deg_delta: [-2, 0]
disturbance: {force_N: [1, 1, 0.5], torque_Nm: [0.1, 0.1, 0.1], frame: world}

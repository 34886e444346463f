name: x
attitude: {pointing: {yaw_deg: 0, pitch_deg: 0}, roll_deg: 3}
trajectory: {primitive: hover, position: [0, 0, 0], duration_s: 1}

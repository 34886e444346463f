name: x
attitude: {pitch_deg: 90}
trajectory: {primitive: hover, position: [0, 0, 0], duration_s: 1}

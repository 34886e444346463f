name: x
attitude: {roll_deg: 10}
trajectory: {primitive: hover, position: [0, 0, -1.5], duration_s: 2}

name: x
trajectory: {primitive: rectangle, center: [0, 0, 0], size: [2, 1], corner_radius: 0.6, duration_s: 4}

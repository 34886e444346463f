name: x
trajectory: {primitive: hover, position: [0, .nan, 0], duration_s: 1}

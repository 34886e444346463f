name: x
speed: 3
trajectory: {primitive: hover, position: [0, 0, 0], duration_s: 1}

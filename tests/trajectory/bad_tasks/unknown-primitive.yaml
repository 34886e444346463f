name: x
trajectory: {primitive: spiral, duration_s: 1}

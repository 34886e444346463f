name: x
trajectory: {primitive: circle, center: [0, 0, 0], radius: 1, duration_s: 4, timing: ramp, ramp_s: 3}

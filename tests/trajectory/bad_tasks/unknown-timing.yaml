name: x
trajectory: {primitive: line, start: [0, 0, 0], end: [1, 0, 0], duration_s: 2, timing: fast}

name: x
trajectory: {primitive: sampled, csv: duplicate-times.csv}

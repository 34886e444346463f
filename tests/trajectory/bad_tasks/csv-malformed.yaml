name: x
trajectory: {primitive: sampled, csv: malformed.csv}

name: x
trajectory: {primitive: sampled, csv: non-monotone.csv}

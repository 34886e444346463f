name: x
trajectory: {primitive: sampled, csv: nan.csv}

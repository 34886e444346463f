sensor: {delay: -0.1}

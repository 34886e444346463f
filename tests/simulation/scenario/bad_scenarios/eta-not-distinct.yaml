controller: {k_x: 10, eta: [1, 1, 2]}

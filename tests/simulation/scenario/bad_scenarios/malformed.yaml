controller: {k_x: 10

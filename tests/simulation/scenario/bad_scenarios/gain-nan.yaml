controller: {k_x: .nan}

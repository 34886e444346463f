name: x
sensor: {position_noise: 0.01, positon_noise: 0.02}

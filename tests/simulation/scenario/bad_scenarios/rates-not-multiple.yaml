control_rate_hz: 300
sim_rate_hz: 1000

"""The plants the closed loop drives: the interface, rigid and quadrotors, MuJoCo with its MJCF model."""

name: x
trajectory:
  primitive: waypoints
  points:
    - {position: [0, 0, 0]}
    - {position: [1, 0, 0]}

# A 2 m x 1 m horizontal rectangle through the corners of s3q-rectangle (centre [0, 0, -1.5], NED),
# level attitude, starting and ending at rest at its north-west corner; the three other corners are
# passed within 0.1 m. Compare with the same points as a waypoints task (it stops at every corner).
name: rectangle-route
description: 2 m x 1 m rectangle, corners within 0.1 m, level
point: com
attitude: level
points:
  - position: [1.0, -0.5, -1.5]
  - {position: [1.0, 0.5, -1.5], tolerance_m: 0.1}
  - {position: [-1.0, 0.5, -1.5], tolerance_m: 0.1}
  - {position: [-1.0, -0.5, -1.5], tolerance_m: 0.1}
  - position: [1.0, -0.5, -1.5]
limits:
  safety: 0.1

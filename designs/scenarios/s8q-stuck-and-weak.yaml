# Two partial failures of the ring of eight while it holds a hover 3 cm off
# its start: q3 (o90) stuck at its last command from t = 3 s (detected 0.2 s
# later: dropped, its frozen thrust taken off each command), then q2 (o45)
# down to 60 % of its thrust from t = 6 s (detected 0.1 s later: allocated
# with 60 % of its bound). Use with: s8q-octagon s3q-hover.
name: s8q-stuck-and-weak
description: s8q-octagon hover, q3 stuck at 3 s, q2 at 60 % thrust from 6 s, both detected
seed: 12
duration: 10
initial_error: {position: [0.03, 0, 0], attitude_deg: [2, 1, 1]}
faults:
  - {quadrotor: q3, at: 3.0, mode: stuck, detected_after: 0.2}
  - {quadrotor: q2, at: 6.0, mode: weak, thrust_scale: 0.6, detected_after: 0.1}

# S2Q prototype of the paper (Section V, Fig. 3, Section VI, Table I).
# Two AscTec Hummingbird quadrotors 1 m apart along the N axis of F_O, joint
# axes along D, joint range 32 deg, 11.8 N each. The bar is along N^o so the
# unactuated rotation (Eq. (16)) is roll about N^o.
# Frame mass = 1.54 kg (Table I) - 2 x 0.6 kg = 0.34 kg.
# ESTIMATES (not in the paper): frame inertia, quadrotor inertia, tool tip
# 0.5 m beyond q2 on the bar's line (condition (17) holds).
name: s2q-prototype
description: S2Q prototype, paper Sections V and VI (inertias and tool tip are estimates)
gravity: 9.81
frame:
  mass: 0.34                       # [kg] 1.54 - 2 x 0.6
  inertia: [0.002, 0.030, 0.031]   # [kg m^2] ESTIMATE: carbon bar, 1.5 m with tool
defaults:
  mass: 0.6
  inertia: [0.0034, 0.0034, 0.0060]  # [kg m^2] ESTIMATE
  joint_axis: [0, 0, 1]
  joint_range_deg: 32
  max_thrust: 11.8
quadrotors:
  - {name: q1, position: [-0.5, 0.0, 0.0]}
  - {name: q2, position: [0.5, 0.0, 0.0]}
tool_tip: [1.0, 0.0, 0.0]          # [m] ESTIMATE: on the line of the bar, Eq. (17)
reference:
  - {figure: mass_kg, value: 1.54, label: "Table I, system weight"}
  - {figure: max_payload_kg, value: 0.7, label: "Table I, payload",
     note: "measurement method not given in the paper"}
  - {figure: max_horizontal_force_N, value: 14, label: "Table I, horizontal force",
     note: "the paper does not define it; see also max_lateral_force_N (hovering)"}

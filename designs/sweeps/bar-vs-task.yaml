# Collinear bars (rank 5, Proposition 1) of 2 to 4 quadrotors built from the
# S2Q prototype (bar along N, tool tip kept on the bar's line): which is the
# lightest that certifies the s2q-circle tool-tip task, and how much faster
# could it fly it (alpha < 1)? With `require: [full-actuation]` every bar
# would be an "underactuated" row instead.
name: bar-vs-task
description: Collinear bars of 2 to 4 quadrotors against the s2q-circle task
base: s2q-prototype
parameters:
  bar.n: {values: [2, 3, 4]}
  bar.spacing_m: {values: [0.6, 1.0]}
metrics:
  - tasks.s2q-circle.alpha
constraints:
  - tasks.s2q-circle.certified
objectives:
  - minimize: mass_kg

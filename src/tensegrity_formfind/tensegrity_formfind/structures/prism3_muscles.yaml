# A 3-strut tensegrity prism with three pneumatic muscles (a user's own structure, for
# issue #25): z up, the base triangle b0 b1 b2 (radius 0.3 m) fixed, the top triangle
# t0 t1 t2 0.5 m above it, twisted 150 deg (the prism's equilibrium twist, 90 + 180/3).
# Struts b_i t_i (12.8 mm aluminium tube, 4.1e6 N/m), top cables (3 mm wire, 1.6e6 N/m,
# 0.3 mm short), and the three short diagonals b_i t_(i+2), 524 mm between node centres,
# as muscles (Festo DMSP-20-290 with the rig's fittings; 20 mm short at about 1e4 N/m:
# 200 N at the neutral shape). No gravity, top or control key: all three are derived
# (gravity -z towards the base, the top plate t0 t1 t2, the coordinates the muscles move
# best at a constant mean force: the tilts rx, ry). SI units.
name: 3-strut prism, 3 muscles
description: z up, base fixed
nodes:
- label: b0
  position:
  - 0.3
  - 0.0
  - 0.0
  size: 0.054
  mass: 0.126
- label: b1
  position:
  - -0.15
  - 0.259808
  - 0.0
  size: 0.054
  mass: 0.126
- label: b2
  position:
  - -0.15
  - -0.259808
  - 0.0
  size: 0.054
  mass: 0.126
- label: t0
  position:
  - -0.259808
  - 0.15
  - 0.5
  size: 0.054
  mass: 0.126
- label: t1
  position:
  - -0.0
  - -0.3
  - 0.5
  size: 0.054
  mass: 0.126
- label: t2
  position:
  - 0.259808
  - 0.15
  - 0.5
  size: 0.054
  mass: 0.126
members:
- label: t0t1
  nodes:
  - t0
  - t1
  kind: cable
  rest_length: 0.519315
  stiffness: 1600000.0
- label: t1t2
  nodes:
  - t1
  - t2
  kind: cable
  rest_length: 0.519315
  stiffness: 1600000.0
- label: t2t0
  nodes:
  - t2
  - t0
  kind: cable
  rest_length: 0.519316
  stiffness: 1600000.0
- label: b0t0
  nodes:
  - b0
  - t0
  kind: strut
  rest_length: 0.765431
  stiffness: 4100000.0
- label: b1t1
  nodes:
  - b1
  - t1
  kind: strut
  rest_length: 0.765431
  stiffness: 4100000.0
- label: b2t2
  nodes:
  - b2
  - t2
  kind: strut
  rest_length: 0.765431
  stiffness: 4100000.0
- label: b0t2
  nodes:
  - b0
  - t2
  kind: actuated
  rest_length: 0.50356
  stiffness: 10000.0
- label: b1t0
  nodes:
  - b1
  - t0
  kind: actuated
  rest_length: 0.50356
  stiffness: 10000.0
- label: b2t1
  nodes:
  - b2
  - t1
  kind: actuated
  rest_length: 0.50356
  stiffness: 10000.0
supports:
- node: b0
  dofs: all
- node: b1
  dofs: all
- node: b2
  dofs: all

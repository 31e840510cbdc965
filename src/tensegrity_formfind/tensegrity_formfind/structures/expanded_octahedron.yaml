# Expanded octahedron: 6 struts in three parallel pairs, 24 equal cables; at equilibrium
# strut : cable = sqrt(8/3). The start has the pairs 2 % too far apart.
name: expanded octahedron
description: ''
nodes:
- label: xp1
  position: [-0.15, 0.0, 0.0765]
- label: xp2
  position: [0.15, 0.0, 0.0765]
- label: xm1
  position: [-0.15, 0.0, -0.0765]
- label: xm2
  position: [0.15, 0.0, -0.0765]
- label: yp1
  position: [0.0765, -0.15, 0.0]
- label: yp2
  position: [0.0765, 0.15, 0.0]
- label: ym1
  position: [-0.0765, -0.15, 0.0]
- label: ym2
  position: [-0.0765, 0.15, 0.0]
- label: zp1
  position: [0.0, 0.0765, -0.15]
- label: zp2
  position: [0.0, 0.0765, 0.15]
- label: zm1
  position: [0.0, -0.0765, -0.15]
- label: zm2
  position: [0.0, -0.0765, 0.15]
members:
- label: xp1xp2
  nodes: [xp1, xp2]
  kind: strut
  rest_length: 0.3
  stiffness: 1000000.0
- label: xm1xm2
  nodes: [xm1, xm2]
  kind: strut
  rest_length: 0.3
  stiffness: 1000000.0
- label: yp1yp2
  nodes: [yp1, yp2]
  kind: strut
  rest_length: 0.3
  stiffness: 1000000.0
- label: ym1ym2
  nodes: [ym1, ym2]
  kind: strut
  rest_length: 0.3
  stiffness: 1000000.0
- label: zp1zp2
  nodes: [zp1, zp2]
  kind: strut
  rest_length: 0.3
  stiffness: 1000000.0
- label: zm1zm2
  nodes: [zm1, zm2]
  kind: strut
  rest_length: 0.3
  stiffness: 1000000.0
- label: xp1ym1
  nodes: [xp1, ym1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp1ym2
  nodes: [xp1, ym2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp1zp2
  nodes: [xp1, zp2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp1zm2
  nodes: [xp1, zm2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp2yp1
  nodes: [xp2, yp1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp2yp2
  nodes: [xp2, yp2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp2zp2
  nodes: [xp2, zp2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xp2zm2
  nodes: [xp2, zm2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm1ym1
  nodes: [xm1, ym1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm1ym2
  nodes: [xm1, ym2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm1zp1
  nodes: [xm1, zp1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm1zm1
  nodes: [xm1, zm1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm2yp1
  nodes: [xm2, yp1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm2yp2
  nodes: [xm2, yp2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm2zp1
  nodes: [xm2, zp1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: xm2zm1
  nodes: [xm2, zm1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: yp1zm1
  nodes: [yp1, zm1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: yp1zm2
  nodes: [yp1, zm2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: yp2zp1
  nodes: [yp2, zp1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: yp2zp2
  nodes: [yp2, zp2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: ym1zm1
  nodes: [ym1, zm1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: ym1zm2
  nodes: [ym1, zm2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: ym2zp1
  nodes: [ym2, zp1]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0
- label: ym2zp2
  nodes: [ym2, zp2]
  kind: cable
  rest_length: 0.18004949819424657
  stiffness: 10000.0

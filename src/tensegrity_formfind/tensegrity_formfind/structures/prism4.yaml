# Regular 4-strut tensegrity prism (a classic oracle): at equilibrium the angle about the
# axis between the two ends of a strut is 90 + 180/4 deg. The start is 0.25 rad short of it.
name: 4-strut prism
description: ''
nodes:
- label: b0
  position: [0.1, 0.0, 0.0]
- label: b1
  position: [6.123233995736766e-18, 0.1, 0.0]
- label: b2
  position: [-0.1, 1.2246467991473533e-17, 0.0]
- label: b3
  position: [-1.8369701987210297e-17, -0.1, 0.0]
- label: t0
  position: [0.08600655610487502, 0.05101835264862033, 0.2]
- label: t1
  position: [-0.05101835264862033, 0.08600655610487504, 0.2]
- label: t2
  position: [-0.08600655610487504, -0.05101835264862031, 0.2]
- label: t3
  position: [0.05101835264862031, -0.08600655610487504, 0.2]
members:
- label: b0b1
  nodes: [b0, b1]
  kind: cable
  rest_length: 0.13859292911256335
  stiffness: 10000.0
- label: t0t1
  nodes: [t0, t1]
  kind: cable
  rest_length: 0.13859292911256332
  stiffness: 10000.0
- label: b0t0
  nodes: [b0, t0]
  kind: cable
  rest_length: 0.2027408708262239
  stiffness: 10000.0
- label: b0t1
  nodes: [b0, t1]
  kind: strut
  rest_length: 0.2649597526601429
  stiffness: 1000000.0
- label: b1b2
  nodes: [b1, b2]
  kind: cable
  rest_length: 0.13859292911256332
  stiffness: 10000.0
- label: t1t2
  nodes: [t1, t2]
  kind: cable
  rest_length: 0.13859292911256332
  stiffness: 10000.0
- label: b1t1
  nodes: [b1, t1]
  kind: cable
  rest_length: 0.2027408708262239
  stiffness: 10000.0
- label: b1t2
  nodes: [b1, t2]
  kind: strut
  rest_length: 0.2649597526601428
  stiffness: 1000000.0
- label: b2b3
  nodes: [b2, b3]
  kind: cable
  rest_length: 0.13859292911256335
  stiffness: 10000.0
- label: t2t3
  nodes: [t2, t3]
  kind: cable
  rest_length: 0.13859292911256332
  stiffness: 10000.0
- label: b2t2
  nodes: [b2, t2]
  kind: cable
  rest_length: 0.2027408708262239
  stiffness: 10000.0
- label: b2t3
  nodes: [b2, t3]
  kind: strut
  rest_length: 0.2649597526601428
  stiffness: 1000000.0
- label: b3b0
  nodes: [b3, b0]
  kind: cable
  rest_length: 0.13859292911256335
  stiffness: 10000.0
- label: t3t0
  nodes: [t3, t0]
  kind: cable
  rest_length: 0.13859292911256335
  stiffness: 10000.0
- label: b3t3
  nodes: [b3, t3]
  kind: cable
  rest_length: 0.2027408708262239
  stiffness: 10000.0
- label: b3t0
  nodes: [b3, t0]
  kind: strut
  rest_length: 0.2649597526601429
  stiffness: 1000000.0

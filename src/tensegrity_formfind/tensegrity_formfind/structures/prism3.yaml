# Regular 3-strut tensegrity prism (a classic oracle): at equilibrium the angle about the
# axis between the two ends of a strut is 90 + 180/3 deg. The start is 0.25 rad short of it.
name: 3-strut prism
description: ''
nodes:
- label: b0
  position: [0.1, 0.0, 0.0]
- label: b1
  position: [-0.04999999999999998, 0.08660254037844388, 0.0]
- label: b2
  position: [-0.050000000000000044, -0.08660254037844384, 0.0]
- label: t0
  position: [0.0962804750870981, 0.02701980971440552, 0.2]
- label: t1
  position: [-0.07154007916164577, 0.06987143245665897, 0.2]
- label: t2
  position: [-0.02474039592545231, -0.09689124217106448, 0.2]
members:
- label: b0b1
  nodes: [b0, b1]
  kind: cable
  rest_length: 0.16974097914174996
  stiffness: 10000.0
- label: t0t1
  nodes: [t0, t1]
  kind: cable
  rest_length: 0.16974097914174996
  stiffness: 10000.0
- label: b0t0
  nodes: [b0, t0]
  kind: cable
  rest_length: 0.19781417124480793
  stiffness: 10000.0
- label: b0t1
  nodes: [b0, t1]
  kind: strut
  rest_length: 0.2725949666305839
  stiffness: 1000000.0
- label: b1b2
  nodes: [b1, b2]
  kind: cable
  rest_length: 0.16974097914174996
  stiffness: 10000.0
- label: t1t2
  nodes: [t1, t2]
  kind: cable
  rest_length: 0.16974097914175
  stiffness: 10000.0
- label: b1t1
  nodes: [b1, t1]
  kind: cable
  rest_length: 0.19781417124480793
  stiffness: 10000.0
- label: b1t2
  nodes: [b1, t2]
  kind: strut
  rest_length: 0.2725949666305839
  stiffness: 1000000.0
- label: b2b0
  nodes: [b2, b0]
  kind: cable
  rest_length: 0.16974097914175
  stiffness: 10000.0
- label: t2t0
  nodes: [t2, t0]
  kind: cable
  rest_length: 0.16974097914174996
  stiffness: 10000.0
- label: b2t2
  nodes: [b2, t2]
  kind: cable
  rest_length: 0.19781417124480796
  stiffness: 10000.0
- label: b2t0
  nodes: [b2, t0]
  kind: strut
  rest_length: 0.2725949666305839
  stiffness: 1000000.0

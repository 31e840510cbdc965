# Regular 5-strut tensegrity prism (a classic oracle): at equilibrium the angle about the
# axis between the two ends of a strut is 90 + 180/5 deg. The start is 0.25 rad short of it.
name: 5-strut prism
description: ''
nodes:
- label: b0
  position: [0.1, 0.0, 0.0]
- label: b1
  position: [0.030901699437494747, 0.09510565162951536, 0.0]
- label: b2
  position: [-0.08090169943749474, 0.05877852522924733, 0.0]
- label: b3
  position: [-0.08090169943749476, -0.05877852522924731, 0.0]
- label: b4
  position: [0.030901699437494726, -0.09510565162951537, 0.0]
- label: t0
  position: [0.07696664397570586, 0.06384462166163209, 0.2]
- label: t1
  position: [-0.03693584247319463, 0.0929287013833474, 0.2]
- label: t2
  position: [-0.09979425002725212, -0.006411525676334018, 0.2]
- label: t3
  position: [-0.02474039592545231, -0.09689124217106448, 0.2]
- label: t4
  position: [0.08450384445019318, -0.053470555197580996, 0.2]
members:
- label: b0b1
  nodes: [b0, b1]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: t0t1
  nodes: [t0, t1]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: b0t0
  nodes: [b0, t0]
  kind: cable
  rest_length: 0.20697885646883457
  stiffness: 10000.0
- label: b0t1
  nodes: [b0, t1]
  kind: strut
  rest_length: 0.25959038598268414
  stiffness: 1000000.0
- label: b1b2
  nodes: [b1, b2]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: t1t2
  nodes: [t1, t2]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: b1t1
  nodes: [b1, t1]
  kind: cable
  rest_length: 0.20697885646883457
  stiffness: 10000.0
- label: b1t2
  nodes: [b1, t2]
  kind: strut
  rest_length: 0.25959038598268414
  stiffness: 1000000.0
- label: b2b3
  nodes: [b2, b3]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: t2t3
  nodes: [t2, t3]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: b2t2
  nodes: [b2, t2]
  kind: cable
  rest_length: 0.20697885646883457
  stiffness: 10000.0
- label: b2t3
  nodes: [b2, t3]
  kind: strut
  rest_length: 0.25959038598268414
  stiffness: 1000000.0
- label: b3b4
  nodes: [b3, b4]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: t3t4
  nodes: [t3, t4]
  kind: cable
  rest_length: 0.11520590944932474
  stiffness: 10000.0
- label: b3t3
  nodes: [b3, t3]
  kind: cable
  rest_length: 0.20697885646883457
  stiffness: 10000.0
- label: b3t4
  nodes: [b3, t4]
  kind: strut
  rest_length: 0.25959038598268414
  stiffness: 1000000.0
- label: b4b0
  nodes: [b4, b0]
  kind: cable
  rest_length: 0.11520590944932475
  stiffness: 10000.0
- label: t4t0
  nodes: [t4, t0]
  kind: cable
  rest_length: 0.11520590944932475
  stiffness: 10000.0
- label: b4t4
  nodes: [b4, t4]
  kind: cable
  rest_length: 0.20697885646883457
  stiffness: 10000.0
- label: b4t0
  nodes: [b4, t0]
  kind: strut
  rest_length: 0.25959038598268414
  stiffness: 1000000.0

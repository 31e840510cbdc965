# Snelson's X: two struts crossing (slightly out of plane), four cables.
name: Snelson X
description: ''
nodes:
- label: a
  position: [0.0, 0.0, 0.005000000000000001]
- label: b
  position: [0.2, 0.2, 0.005000000000000001]
- label: c
  position: [0.2, 0.0, -0.005000000000000001]
- label: d
  position: [0.0, 0.2, -0.005000000000000001]
members:
- label: ab
  nodes: [a, b]
  kind: strut
  rest_length: 0.28284271247461906
  stiffness: 1000000.0
- label: cd
  nodes: [c, d]
  kind: strut
  rest_length: 0.28284271247461906
  stiffness: 1000000.0
- label: ac
  nodes: [a, c]
  kind: cable
  rest_length: 0.19624484706610773
  stiffness: 10000.0
- label: cb
  nodes: [c, b]
  kind: cable
  rest_length: 0.19624484706610773
  stiffness: 10000.0
- label: bd
  nodes: [b, d]
  kind: cable
  rest_length: 0.19624484706610773
  stiffness: 10000.0
- label: da
  nodes: [d, a]
  kind: cable
  rest_length: 0.19624484706610773
  stiffness: 10000.0

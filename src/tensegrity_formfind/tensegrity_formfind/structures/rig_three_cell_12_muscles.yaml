# The three-cell rig (rig_three_cell.yaml) with muscles in every cell: the four diagonals
# of each cell (A0C1, B0C1, C0A1, C0B1; A1C2, B1C2, C1A2, C1B2; A2C3, B2C3, C2A3, C2B3) are
# Festo DMSP-20-290 muscles, 20 mm short at 1e4 N/m as the rig's (200 N at the neutral
# shape): 12 muscles (issue #25). No control key: a controller's coordinates are derived
# (the top plate's pose coordinates the muscles move best, the mean force and the rest
# of P's null space as the force coordinates). SI units.
name: rig, three cells, twelve muscles
description: The three-cell rig with the four muscle diagonals of every cell (12 muscles)
nodes:
- label: A0
  position:
  - 0.0
  - 0.0
  - 0.0
  size: 0.054
  mass: 0.125971
- label: B0
  position:
  - 0.0
  - 0.0
  - 0.6544
  size: 0.054
  mass: 0.125971
- label: C0
  position:
  - 0.4627306776084767
  - 2.3299761983094526e-17
  - 0.3272
  size: 0.054
  mass: 0.125971
- label: A1
  position:
  - 0.46273067760847664
  - 0.4627306776084767
  - 0.0
  size: 0.054
  mass: 0.125971
- label: B1
  position:
  - 0.46273067760847664
  - 0.4627306776084767
  - 0.6544
  size: 0.054
  mass: 0.125971
- label: C1
  position:
  - -4.078231099826951e-17
  - 0.4627306776084767
  - 0.3272
  size: 0.054
  mass: 0.125971
- label: A2
  position:
  - -8.156462199653902e-17
  - 0.9254613552169534
  - 0.0
  size: 0.054
  mass: 0.125971
- label: B2
  position:
  - -8.156462199653902e-17
  - 0.9254613552169534
  - 0.6544
  size: 0.054
  mass: 0.125971
- label: C2
  position:
  - 0.46273067760847664
  - 0.9254613552169535
  - 0.3272
  size: 0.054
  mass: 0.125971
- label: A3
  position:
  - 0.4627306776084766
  - 1.38819203282543
  - 0.0
  size: 0.054
  mass: 0.125971
- label: B3
  position:
  - 0.4627306776084766
  - 1.38819203282543
  - 0.6544
  size: 0.054
  mass: 0.125971
- label: C3
  position:
  - -1.0608809323064508e-16
  - 1.38819203282543
  - 0.3272
  size: 0.054
  mass: 0.125971
members:
- label: A0B0
  nodes:
  - A0
  - B0
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A0C0
  nodes:
  - A0
  - C0
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: B0C0
  nodes:
  - B0
  - C0
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: A1B1
  nodes:
  - A1
  - B1
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A1C1
  nodes:
  - A1
  - C1
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: B1C1
  nodes:
  - B1
  - C1
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: A2B2
  nodes:
  - A2
  - B2
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A2C2
  nodes:
  - A2
  - C2
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: B2C2
  nodes:
  - B2
  - C2
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: A3B3
  nodes:
  - A3
  - B3
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A3C3
  nodes:
  - A3
  - C3
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: B3C3
  nodes:
  - B3
  - C3
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: A0A1
  nodes:
  - A0
  - A1
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: B0B1
  nodes:
  - B0
  - B1
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: C0C1
  nodes:
  - C0
  - C1
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A0C1
  nodes:
  - A0
  - C1
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: B0C1
  nodes:
  - B0
  - C1
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: C0A1
  nodes:
  - C0
  - A1
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: C0B1
  nodes:
  - C0
  - B1
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: A1A2
  nodes:
  - A1
  - A2
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: B1B2
  nodes:
  - B1
  - B2
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: C1C2
  nodes:
  - C1
  - C2
  kind: strut
  rest_length: 0.6544000000000001
  stiffness: 4100000.0
- label: A1C2
  nodes:
  - A1
  - C2
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: B1C2
  nodes:
  - B1
  - C2
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: C1A2
  nodes:
  - C1
  - A2
  kind: actuated
  rest_length: 0.5467270242365366
  stiffness: 10000.0
- label: C1B2
  nodes:
  - C1
  - B2
  kind: actuated
  rest_length: 0.5467270242365366
  stiffness: 10000.0
- label: A2A3
  nodes:
  - A2
  - A3
  kind: strut
  rest_length: 0.6543999999999999
  stiffness: 4100000.0
- label: B2B3
  nodes:
  - B2
  - B3
  kind: strut
  rest_length: 0.6543999999999999
  stiffness: 4100000.0
- label: C2C3
  nodes:
  - C2
  - C3
  kind: strut
  rest_length: 0.6543999999999999
  stiffness: 4100000.0
- label: A2C3
  nodes:
  - A2
  - C3
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: B2C3
  nodes:
  - B2
  - C3
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: C2A3
  nodes:
  - C2
  - A3
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
- label: C2B3
  nodes:
  - C2
  - B3
  kind: actuated
  rest_length: 0.5467270242365367
  stiffness: 10000.0
supports:
- node: A0
  dofs: all
- node: B0
  dofs: all
- node: C0
  dofs: all
gravity:
- 0.0
- -9.81
- 0.0
top:
- A3
- B3
- C3

# The rig (thesis chapter 5, Fig. 5.8, Table 5.4): two unit cells, 9 nodes (54 mm ABS
# cubes), 9 struts (aluminium tube, 12.8 mm), 10 steel cables (3 mm) and 4 pneumatic
# muscles (Festo DMSP-20-290) in the bottom cell. SI units.
#
# Geometry: the same body-centred-cubic reconstruction as the example, h = 0.3272 m:
# node-centre distances 654.4 mm (struts, 2h) and 566.7 mm (cables, sqrt(3) h), as section
# 5.3 states (566.8 mm).
# JOINTS AT THE NODE CENTRES, as the thesis's own rig model (section 6.5: "all the
# compressive and tensile members meeting at the node centre"). With the Table 5.4 joint
# offsets instead (rig_finite_nodes.yaml: struts 20 mm, cables 21 mm from the centre) the
# ideal ball-joint model is unstable: the struts dominate the nodes' angular geometric
# stiffness and 8 node-twisting modes have negative stiffness, the effect of thesis 3.7.
# Rest lengths: cables 0.25 mm short of the node-centre distance; muscles 20 mm short
# (200 N at the neutral position, the thesis's force demand).
# Stiffness (our estimates; the thesis gives none for the rig): struts E A / L of a 12.8 mm
# aluminium tube with 1 mm wall (69 GPa): 4.1e6 N/m; cables 3 mm wire rope (E about 120
# GPa): 1.6e6 N/m; muscles at mid-stroke about 1e4 N/m (the slope of the force table).
# The muscles are members A0C1, B0C1, C0A1, C0B1 (kind actuated), in the DAQ's order
# muscle 0..3 (control matrix P of thesis eq. 4.16 pairs 0-1 against 2-3).
# Supports: the base layer A0, B0, C0 is fixed (the rig stands on it).
# VARIANT: the one-cell rig of thesis 7.2 (top cell removed).
name: rig (1 cell)
description: The one-cell rig (thesis 7.2)
nodes:
- label: A0
  position: [0.0, 0.0, 0.0]
  size: 0.054
  mass: 0.125971
- label: B0
  position: [0.0, 0.0, 0.6544]
  size: 0.054
  mass: 0.125971
- label: C0
  position: [0.4627306776084767, 2.3299761983094526e-17, 0.3272]
  size: 0.054
  mass: 0.125971
- label: A1
  position: [0.46273067760847664, 0.4627306776084767, 0.0]
  size: 0.054
  mass: 0.125971
- label: B1
  position: [0.46273067760847664, 0.4627306776084767, 0.6544]
  size: 0.054
  mass: 0.125971
- label: C1
  position: [-4.078231099826951e-17, 0.4627306776084767, 0.3272]
  size: 0.054
  mass: 0.125971
members:
- label: A0B0
  nodes: [A0, B0]
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A0C0
  nodes: [A0, C0]
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: B0C0
  nodes: [B0, C0]
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: A1B1
  nodes: [A1, B1]
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A1C1
  nodes: [A1, C1]
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: B1C1
  nodes: [B1, C1]
  kind: cable
  rest_length: 0.5664770242365367
  stiffness: 1600000.0
- label: A0A1
  nodes: [A0, A1]
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: B0B1
  nodes: [B0, B1]
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: C0C1
  nodes: [C0, C1]
  kind: strut
  rest_length: 0.6544
  stiffness: 4100000.0
- label: A0C1
  nodes: [A0, C1]
  kind: actuated
  rest_length: 0.5467270242365366
  stiffness: 10000.0
- label: B0C1
  nodes: [B0, C1]
  kind: actuated
  rest_length: 0.5467270242365366
  stiffness: 10000.0
- label: C0A1
  nodes: [C0, A1]
  kind: actuated
  rest_length: 0.5467270242365366
  stiffness: 10000.0
- label: C0B1
  nodes: [C0, B1]
  kind: actuated
  rest_length: 0.5467270242365366
  stiffness: 10000.0
supports:
- {node: A0, dofs: all}
- {node: B0, dofs: all}
- {node: C0, dofs: all}
# Driving it (tensegrity_formfind.actuation): gravity along -y (the rig stands on its base),
# the top plate, and the thesis's transforms (eqs. 4.15-4.17: pair-mean differences of the
# muscles' displacements for bend, shear and twist; the mean force); C = P^T, D = 4 Q^T.
gravity: [0.0, -9.81, 0.0]
top: [A1, B1, C1]
control:
  names: [bend, shear, twist]
  P: [[0.5, 0.5, -0.5, -0.5], [0.5, -0.5, -0.5, 0.5], [0.5, -0.5, 0.5, -0.5]]
  Q: [[0.25, 0.25, 0.25, 0.25]]

# The thesis example structure (chapter 3, Table 3.1, Fig. 3.5): three unit cells,
# 12 finite nodes, 13 struts, 20 cables. SI units (m, N/m).
#
# Geometry: the body-centred-cubic reconstruction of ../shared/reference/geometry (the
# thesis gave coordinates only in figures), h = 0.1192 m (= (0.2284 + 2 x 0.005) / 2, the
# Table 3.1 strut rest length plus its two 5 mm joint offsets). Struts run along cube axes
# into the node faces (joint 5 mm from the centre), cables along body diagonals into the
# corners: Table 3.1's cable offset "0.008 m in Jx0, Jy0 and Jz0" is 8 mm along each
# axis, 13.86 mm along the diagonal. Checked with tensegrity_formfind (tests/unit/
# test_formfind_structures.py): the passive structure (actuated members removed) has
# exactly 3 mechanisms and 2 self-stress states, the actuated members make it 0 and 3
# (one controllable self-stress); form-finding converges to a stable equilibrium with
# every strut in compression and every cable in tension; the three actuation patterns of
# section 3.5.2 bend in xy, shear in yz and twist about y with the member forces rising.
# Thesis members 15, 18, 21, 24 are A1C2, B1C2, C1A2, C1B2 (the middle cell's crossing
# cables; the thesis's own numbering was not recoverable).
# Stiffness: struts 2.3262e7 N/m (6 mm carbon rod), cables 8.7947e5 N/m (1 mm steel wire).
# No supports: the structure is free (rigid-body modes are removed by the solver).
name: thesis example (3 cells)
description: Thesis chapter 3 example structure; actuated members = thesis 15, 18, 21, 24
nodes:
- label: A0
  position: [0.0, 0.0, 0.0]
- label: B0
  position: [0.0, 0.0, 0.2384]
- label: C0
  position: [0.16857425663487294, 1.1108271590091027e-17, 0.1192]
- label: A1
  position: [0.1685742566348729, 0.16857425663487294, 0.0]
- label: B1
  position: [0.1685742566348729, 0.16857425663487294, 0.2384]
- label: C1
  position: [-1.6003374671255296e-17, 0.16857425663487294, 0.1192]
- label: A2
  position: [-3.200674934251059e-17, 0.3371485132697459, 0.0]
- label: B2
  position: [-3.200674934251059e-17, 0.3371485132697459, 0.2384]
- label: C2
  position: [0.16857425663487294, 0.3371485132697459, 0.1192]
- label: A3
  position: [0.16857425663487288, 0.5057227699046188, 0.0]
- label: B3
  position: [0.16857425663487288, 0.5057227699046188, 0.2384]
- label: C3
  position: [-1.2125128516055251e-17, 0.5057227699046188, 0.1192]
members:
- label: A0B0
  nodes: [A0, B0]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.0, 0.0, 0.005]
  - [-0.0, -0.0, -0.005]
- label: A0C0
  nodes: [A0, C0]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [0.01131370849898476, 7.455215832275856e-19, 0.007999999999999998]
  - [-0.01131370849898476, -7.455215832275856e-19, -0.007999999999999998]
- label: B0C0
  nodes: [B0, C0]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [0.01131370849898476, 7.455215832275856e-19, -0.007999999999999998]
  - [-0.01131370849898476, -7.455215832275856e-19, 0.007999999999999998]
- label: A1B1
  nodes: [A1, B1]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.0, 0.0, 0.005]
  - [-0.0, -0.0, -0.005]
- label: A1C1
  nodes: [A1, C1]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-0.01131370849898476, 0.0, 0.007999999999999998]
  - [0.01131370849898476, -0.0, -0.007999999999999998]
- label: B1C1
  nodes: [B1, C1]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-0.01131370849898476, 0.0, -0.007999999999999998]
  - [0.01131370849898476, -0.0, 0.007999999999999998]
- label: A2B2
  nodes: [A2, B2]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.0, 0.0, 0.005]
  - [-0.0, -0.0, -0.005]
- label: A2C2
  nodes: [A2, C2]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [0.01131370849898476, 0.0, 0.007999999999999997]
  - [-0.01131370849898476, -0.0, -0.007999999999999997]
- label: B2C2
  nodes: [B2, C2]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [0.01131370849898476, 0.0, -0.007999999999999997]
  - [-0.01131370849898476, -0.0, 0.007999999999999997]
- label: A3B3
  nodes: [A3, B3]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.0, 0.0, 0.005]
  - [-0.0, -0.0, -0.005]
- label: A3C3
  nodes: [A3, C3]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-0.011313708498984758, 0.0, 0.008]
  - [0.011313708498984758, -0.0, -0.008]
- label: B3C3
  nodes: [B3, C3]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-0.011313708498984758, 0.0, -0.008]
  - [0.011313708498984758, -0.0, 0.008]
- label: A0A1
  nodes: [A0, A1]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.003535533905932738, 0.0035355339059327385, 0.0]
  - [-0.003535533905932738, -0.0035355339059327385, -0.0]
- label: B0B1
  nodes: [B0, B1]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.003535533905932738, 0.0035355339059327385, 0.0]
  - [-0.003535533905932738, -0.0035355339059327385, -0.0]
- label: C0C1
  nodes: [C0, C1]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [-0.003535533905932738, 0.0035355339059327372, 0.0]
  - [0.003535533905932738, -0.0035355339059327372, -0.0]
- label: A0C1
  nodes: [A0, C1]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-1.0740519913594157e-18, 0.01131370849898476, 0.007999999999999998]
  - [1.0740519913594157e-18, -0.01131370849898476, -0.007999999999999998]
- label: B0C1
  nodes: [B0, C1]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-1.0740519913594157e-18, 0.01131370849898476, -0.007999999999999998]
  - [1.0740519913594157e-18, -0.01131370849898476, 0.007999999999999998]
- label: C0A1
  nodes: [C0, A1]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-1.8627903097737522e-18, 0.01131370849898476, -0.007999999999999998]
  - [1.8627903097737522e-18, -0.01131370849898476, 0.007999999999999998]
- label: C0B1
  nodes: [C0, B1]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-1.8627903097737522e-18, 0.01131370849898476, 0.007999999999999998]
  - [1.8627903097737522e-18, -0.01131370849898476, -0.007999999999999998]
- label: A1A2
  nodes: [A1, A2]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [-0.003535533905932738, 0.003535533905932738, 0.0]
  - [0.003535533905932738, -0.003535533905932738, -0.0]
- label: B1B2
  nodes: [B1, B2]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [-0.003535533905932738, 0.003535533905932738, 0.0]
  - [0.003535533905932738, -0.003535533905932738, -0.0]
- label: C1C2
  nodes: [C1, C2]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.003535533905932738, 0.0035355339059327372, 0.0]
  - [-0.003535533905932738, -0.0035355339059327372, -0.0]
- label: A1C2
  nodes: [A1, C2]
  kind: actuated
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [1.8627903097737522e-18, 0.01131370849898476, 0.007999999999999998]
  - [-1.8627903097737522e-18, -0.01131370849898476, -0.007999999999999998]
- label: B1C2
  nodes: [B1, C2]
  kind: actuated
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [1.8627903097737522e-18, 0.01131370849898476, -0.007999999999999998]
  - [-1.8627903097737522e-18, -0.01131370849898476, 0.007999999999999998]
- label: C1A2
  nodes: [C1, A2]
  kind: actuated
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-1.0740519913594157e-18, 0.01131370849898476, -0.007999999999999998]
  - [1.0740519913594157e-18, -0.01131370849898476, 0.007999999999999998]
- label: C1B2
  nodes: [C1, B2]
  kind: actuated
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-1.0740519913594157e-18, 0.01131370849898476, 0.007999999999999998]
  - [1.0740519913594157e-18, -0.01131370849898476, -0.007999999999999998]
- label: A2A3
  nodes: [A2, A3]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.0035355339059327372, 0.0035355339059327385, 0.0]
  - [-0.0035355339059327372, -0.0035355339059327385, -0.0]
- label: B2B3
  nodes: [B2, B3]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [0.0035355339059327372, 0.0035355339059327385, 0.0]
  - [-0.0035355339059327372, -0.0035355339059327385, -0.0]
- label: C2C3
  nodes: [C2, C3]
  kind: strut
  rest_length: 0.2284
  stiffness: 23262000.0
  offsets:
  - [-0.0035355339059327372, 0.003535533905932738, 0.0]
  - [0.0035355339059327372, -0.003535533905932738, -0.0]
- label: A2C3
  nodes: [A2, C3]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [1.334336968218479e-18, 0.01131370849898476, 0.007999999999999997]
  - [-1.334336968218479e-18, -0.01131370849898476, -0.007999999999999997]
- label: B2C3
  nodes: [B2, C3]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [1.334336968218479e-18, 0.01131370849898476, -0.007999999999999997]
  - [-1.334336968218479e-18, -0.01131370849898476, 0.007999999999999997]
- label: C2A3
  nodes: [C2, A3]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-3.725580619547504e-18, 0.01131370849898476, -0.007999999999999997]
  - [3.725580619547504e-18, -0.01131370849898476, 0.007999999999999997]
- label: C2B3
  nodes: [C2, B3]
  kind: cable
  rest_length: 0.1786
  stiffness: 879470.0
  offsets:
  - [-3.725580619547504e-18, 0.01131370849898476, 0.007999999999999997]
  - [3.725580619547504e-18, -0.01131370849898476, -0.007999999999999997]

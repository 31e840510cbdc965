# An active winglet (thesis 8.2): a cell stack standing out of a wing tip along y (the
# span), its A-B struts along z (the chord, the flight direction), its zig-zag across x
# (the thickness). The tip plate must cant (bend about the chord, rz) and twist (about the
# span, ry) by 3 degrees either way while it carries the winglet's aerodynamic load (a
# side force, "lift", along x and a drag along z, spread over the tip nodes), and stay
# stiff across (x) under it. SI units: m, N, rad, N/m, Pa. See tensegrity_control.design.
name: active winglet
description: Cant and twist a winglet by 3 degrees each way under its aerodynamic load
family:
  cells: [1, 3]                 # cells along the span
  cell_length: [0.35, 0.60]     # [m] span per cell (the rig's 0.4627)
  chord: [0.50, 0.90]           # [m] the A-B strut (the rig's 0.6544)
  thickness: [0.25, 0.60]       # [m] width across (the rig's 0.4627)
  prestress: [100.0, 300.0]     # [N] each muscle's pull at the neutral shape
  placements: [none, pair_ab, pair_c, all]
  strut_material: aluminium
  cable_material: steel_wire_rope
task:
  span: [0.9, 1.4]              # [m] root to tip
  reach:
    rz: [-0.0524, 0.0524]       # [rad] cant, +-3 deg
    ry: [-0.0524, 0.0524]       # [rad] twist, +-3 deg
  loads:
    lift: [40.0, 0.0, 0.0]      # [N] side force across the winglet
    drag: [0.0, 0.0, 10.0]      # [N]
  stiffness:
    x: 1500.0                   # [N/m] the tip across, under the load (27 mm at 40 N)
pick:
  min_margin: 0.2               # the pick reaches every target with 20 % to spare
search:
  population: 50
  generations: 30
  seed: 1
  workspace_samples: 12

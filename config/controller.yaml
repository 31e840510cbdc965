# Multi-axis dead-band controller (tensegrity_control/controller). SI units.
# Rig defaults: thesis 4.5.2 (a = 4 muscles, d = 3: bend, shear, twist) and 6.6.2.
/**:
  ros__parameters:
    position_tolerance: 0.0004    # B [m], actuator space (0.2 mm oscillates, 0.4 mm does not)
    force_tolerance: 3.0          # Bf [N], actuator space
    num_actuators: 4
    num_dofs: 3
    # P (d x a, row-major): bend, shear, twist as pair-mean differences (eq. 4.16)
    P: [0.5, 0.5, -0.5, -0.5,
        0.5, -0.5, -0.5, 0.5,
        0.5, -0.5, 0.5, -0.5]
    Q: [0.25, 0.25, 0.25, 0.25]   # mean force (eq. 4.17); C = P^T and D = 4 Q^T by default
    max_displacement: 0.03625     # [m] 12.5 % of 290 mm each way from mid-stroke (5.3)
    force_limit: 450.0            # [N] supply never opens above (node delaminated at 780 N)
    pressure_limit: 600000.0      # [Pa] gauge, 6 bar
    default_force_demand: 200.0   # [N] when a Demand carries no force entries
    sample_period: 0.01           # [s]
    stale_samples: 3              # hold when feedback is older than 3 samples

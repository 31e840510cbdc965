# Demands for the multi-axis dead-band controller (thesis section 4.5).

# stamp: when the demand was issued (may be zero: the controller does not use it).
std_msgs/Header header

# Workspace position demands delta_r [m], d entries. On the rig (d = 3): bend, shear,
# twist, each a difference of muscle-pair mean contractions (thesis eq. 4.15);
# positive in the sense of the contraction of muscles with +1/2 in P.
float64[] position

# Virtual force demands f_r [N], a - d entries. On the rig (a - d = 1): the mean muscle
# tension.
float64[] force

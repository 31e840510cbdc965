# Demands for the multi-axis dead-band controller (thesis section 4.5).

# stamp: the sample time from which the demand applies. Zero, or a time at or before the
# controller's newest sample: at the next sample. Ahead of it (by at most 1 s): from the
# first sample stamped at or after it (demand_generator's lead; deterministic runs).
std_msgs/Header header

# Workspace position demands delta_r [m], d entries. On the rig (d = 3): bend, shear,
# twist, each a difference of muscle-pair mean contractions (thesis eq. 4.15);
# positive in the sense of the contraction of muscles with +1/2 in P.
float64[] position

# Virtual force demands f_r [N], a - d entries. On the rig (a - d = 1): the mean muscle
# tension.
float64[] force

# Internal signals of the multi-axis dead-band controller (thesis Fig. 4.18), one
# message per control step. a = number of muscles, d = number of position DOFs.

# stamp: copied from the MuscleSensors sample of this step.
std_msgs/Header header

float64[] position_demand    # delta_r [m], d
float64[] force_demand       # f_r [N], a - d
float64[] position_feedback  # delta_c = P delta_a [m], d
float64[] force_feedback     # f_d = Q f_a [N], a - d
float64[] position_error     # delta_r - delta_c [m], workspace, d
float64[] force_error        # f_r - f_d [N], a - d
float64[] actuator_position_error  # C (delta_r - delta_c) [m], a
float64[] actuator_force_error     # D (f_r - f_d) [N], a
int8[] uc                    # dead band G of the actuator position errors, a (-1, 0, +1)
int8[] ud                    # dead band Gf of the actuator force errors, a (-1, 0, +1)
int8[] u                     # sign(uc + ud) after the safety limits: the valve command, a
float64[] position_tolerance # the dead band B of each position relay in force [m], a
float64[] force_tolerance    # the dead band Bf of each force relay in force [N], a
                             # (fixed: the parameters; adaptive_dead_band: as adapted)
bool holding                 # true when every valve is held for safety (see hold_reason)
string hold_reason           # empty when not holding

# The whole structure's shape at one sensor sample: every node and member, and the muscles
# (SI: m, N, Pa). Published by the shape node (solved from measured pressures: the rig, the
# plant, a replayed bag). A view only: nothing subscribes to it to command a valve.

# stamp: COPIED from the MuscleSensors sample it was solved from; frame: the structure's
# own coordinates (frame_id "world", as plant/top_pose).
std_msgs/Header header

# Node centres, 3 per node, x y z in order [m]; labels as in the structure file.
float64[] node_positions
string[] node_labels

# Members: end node indices (into the node list), kind, force [N] (tension positive).
uint32[] member_start
uint32[] member_end
uint8[] member_kind
uint8 KIND_STRUT = 0
uint8 KIND_CABLE = 1
uint8 KIND_MUSCLE = 2
float64[] member_force

# Per muscle (in the structure's order of actuated members): gauge pressure as solved [Pa]
# (readings below 0 at 0), force [N], displacement from mid-stroke as solved [m],
# contraction positive, and solved less measured displacement [m] (NaN: not measured).
float64[] muscle_pressure
float64[] muscle_force
float64[] muscle_displacement
float64[] muscle_displacement_error

# The top plate: its nodes' centroid [m] and its rotation from the neutral shape, as the
# plant's plant/top_pose (tensegrity_pneumatics.kinematics.top_plate_pose).
geometry_msgs/Pose top_pose

# Positive definite tangent stiffness at this shape (a stable equilibrium, thesis 3.3).
bool stable

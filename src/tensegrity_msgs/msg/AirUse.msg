# The air through the simulated rig's valves since it started (SI: kg). Published by the
# plant with each sensor sample (stamp: COPIED from that sample): the air a move costs is
# the difference of two messages' supplied totals.
std_msgs/Header header

# Per muscle, in the structure's order of actuated members [kg]: drawn from the supply,
# and let out (through the discharge valve, and any leak).
float64[] supplied
float64[] discharged

# Over every muscle [kg].
float64 supplied_total
float64 discharged_total

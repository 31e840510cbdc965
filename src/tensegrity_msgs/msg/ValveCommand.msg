# Valve command for every muscle, published by the controller once per sensor sample.

# stamp: COPIED from the MuscleSensors sample this command answers (end-to-end latency =
# receive time - stamp).
std_msgs/Header header

# Per muscle: -1 discharge valve open, 0 both valves closed (air trapped), +1 supply
# valve open. Any other value is invalid and makes the receiver hold all valves.
int8[] command
int8 DISCHARGE = -1
int8 HOLD = 0
int8 SUPPLY = 1

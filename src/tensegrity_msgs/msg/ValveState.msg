# The valve outputs actually written for one sample, after every interlock: published by
# the DAQ node (the real board) and by the simulated plant, once per sample, on
# valve/state. Bags and tests see from it what the valves did and which interlock acted.

# stamp: the sensor sample (MuscleSensors) at which these outputs were written.
std_msgs/Header header

# Per muscle, as written: -1 discharge valve open, 0 both closed, +1 supply valve open.
int8[] applied

# Per muscle: the command in force before the interlocks (0 when there was none).
int8[] requested

# Stamp of the ValveCommand in force (zero when none): the sample that command answered.
builtin_interfaces/Time command_stamp

# The interlocks that overrode the command at this sample, empty when none:
# watchdog, conflict, shutdown, manual, invalid command, sensor fault, over-pressure,
# implausible sensor, fault.
string[] overrides

# Commands dropped so far because their stamp answered none of the last samples
# (replayed, backlogged or duplicated commands).
uint32 dropped_commands

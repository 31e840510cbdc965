# The valve outputs actually written, after every interlock: published by the DAQ node
# (the real board) and by the simulated plant on valve/state at every write: once at each
# sample (the command in force, re-checked against the new sensors), and again when a
# command that answers the newest sample arrives and is written at once. Bags and tests see
# from it what the valves did, when, and which interlock acted.

# stamp: the sensor sample (MuscleSensors) these outputs answer (the newest sample read).
std_msgs/Header header

# When the outputs were written, on the sampling host's clock (the stamps' clock); the
# plant: the simulated time the command reaches the valves.
builtin_interfaces/Time write_time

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

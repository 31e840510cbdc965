# Muscle forces from the force lookup table, one message per MuscleSensors sample.

# stamp: COPIED from the MuscleSensors sample the forces were computed from.
std_msgs/Header header

# Tension in each muscle [N], >= 0 (a muscle only pulls). NaN when the input was invalid.
float64[] force

# Per-muscle flag (bit mask).
uint8[] flag
uint8 FLAG_OK = 0
# The (pressure, displacement) point lay outside the table and was clamped to its edge.
uint8 FLAG_CLAMPED = 1
# The sensor input was invalid (NaN, out of the sensor's range, bad channel status):
# force is NaN and must not be used.
uint8 FLAG_INVALID_INPUT = 2
# Not looked up: a newer sample was queued behind this one (the force lookup fell behind);
# force is NaN, and the controller answers the sample with a hold.
uint8 FLAG_SUPERSEDED = 4

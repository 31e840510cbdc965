# One sensor sample of every muscle, published by the DAQ node (real rig) or the
# simulated plant at the sample rate (default 100 Hz). Arrays have one entry per muscle
# (index i = muscle i, 0-based), except the voltage/status arrays (one per channel).

# stamp: the time the sample was taken. frame_id: unused.
std_msgs/Header header

# Gauge pressure in each muscle [Pa] (0 = atmospheric).
float64[] pressure

# Displacement of each muscle from its zero (mid-stroke) length [m].
# Sign: POSITIVE = CONTRACTION (muscle shorter than its zero length), so that opening the
# supply valve makes it grow. Range on the rig: about -0.03625 .. +0.03625 m (+-12.5 %).
float64[] displacement

# Raw channel voltages [V], 2a entries: pressure channels of muscles 0..a-1, then the
# displacement channels of muscles 0..a-1.
float64[] voltage

# Status of each channel, same order as voltage.
uint8[] channel_status
uint8 STATUS_OK = 0
# Voltage below the sensor's range (broken wire, dead sensor).
uint8 STATUS_UNDER_RANGE = 1
# Voltage above the sensor's range.
uint8 STATUS_OVER_RANGE = 2
# Not a number, or the channel could not be read.
uint8 STATUS_INVALID = 3

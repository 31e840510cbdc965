# The live twin's one-step prediction against the sample it predicted (tensegrity_pneumatics
# twin node): a fault detector for leaks and drifting sensors.

# stamp: the predicted (measured) sample's.
std_msgs/Header header

# Per muscle: measured - predicted gauge pressure [Pa].
float64[] pressure_error

# Per muscle: the leak detector's CUSUM score [Pa] (flagged above its threshold).
float64[] leak_score

# Per muscle: a leak suspected (the pressure falls faster than the model says).
bool[] flagged

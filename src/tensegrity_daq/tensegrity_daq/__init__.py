"""DAQ node for the real rig (NI-DAQmx backend), calibration and fail-safe valves (thesis
ch. 5).
"""

# Nominal calibration of the rig (thesis Table 5.5): 1 V/bar (1e5 Pa/V), 0.04 V/mm
# (-0.025 m/V: positive displacement = contraction), zero at 5 V on every wire sensor.
# Replace it with a recorded one: tensegrity-daq-calibrate --out config/daq_calibration.yaml
num_muscles: 4
valid_voltage: [-0.1, 10.1]
pressure_gain: [100000.0, 100000.0, 100000.0, 100000.0]
pressure_offset: [0.0, 0.0, 0.0, 0.0]
displacement_gain: [-0.025, -0.025, -0.025, -0.025]
displacement_offset: [0.125, 0.125, 0.125, 0.125]

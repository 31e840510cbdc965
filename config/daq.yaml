# DAQ node (tensegrity_daq/daq). SI units.
/**:
  ros__parameters:
    backend: nidaqmx                  # nidaqmx (the rig) | fake (dry run)
    board_file: config/daq_board.yaml
    calibration_file: config/daq_calibration.yaml
    sample_rate: 100.0                # [Hz], hardware-timed
    watchdog_timeout: 0.05            # [s] no command -> all valves closed
    pressure_limit: 600000.0          # [Pa] gauge: supply closes above (6 bar)
    manual_mode: false                # true: valves only through the set_valves service

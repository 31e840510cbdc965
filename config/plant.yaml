# Simulated rig (tensegrity_pneumatics/plant). SI units.
/**:
  ros__parameters:
    structure_file: rig.yaml    # a path, or a packaged structure (tensegrity_formfind/structures)
    pneumatics_file: ''          # '' = Table 6.2 defaults (tensegrity_pneumatics/data/pneumatics.yaml)
    table_file: ''               # '' = the packaged DMSP-20-290 force table
    sample_rate: 100.0           # [Hz]
    mode: realtime               # realtime | lockstep (then give the other nodes use_sim_time:=true)
    # The DAQ's interlocks, the same rules and defaults (tensegrity_tools.rig.interlocks):
    watchdog_timeout: 0.05       # [s] no command -> all valves hold
    pressure_limit: 600000.0     # [Pa] gauge: supply closes above (6 bar)
    min_valve_dwell: 0.0         # [s] a valve re-opens only after this long closed (0: off)
    noise_voltage: 0.0           # sensor noise std [V]
    seed: 0
    dt: 0.0002                   # integration step [s] (at most 0.9 of the structure's leapfrog limit)

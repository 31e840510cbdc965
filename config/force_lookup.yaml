# Force lookup node (tensegrity_pneumatics/force_lookup). SI units.
/**:
  ros__parameters:
    table_file: ''                # '' = packaged DMSP-20-290 table (from a measured DMSP-20-300 map)
    num_muscles: 4
    zero_lengths: []              # [m] per muscle; [] = mid-stroke, 0.25375 (12.5 % contraction)
    nominal_length: 0.290         # [m]
    pressure_range: [-10000.0, 1010000.0]     # valid gauge pressure [Pa]
    displacement_range: [-0.0625, 0.0625]     # valid displacement [m]

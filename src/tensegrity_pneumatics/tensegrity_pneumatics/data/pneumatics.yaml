# Parameters of the pneumatic actuation model (thesis Table 6.2 and section 6.2).
# SI units throughout; each entry: value, then the unit in the comment.
supply_pressure: 7.0e+5         # Ps [Pa] absolute (6 bar gauge from the regulator)
atmospheric_pressure: 1.01325e+5 # Patm [Pa]
temperature: 293.15             # T [K]
gas_constant: 287.0             # Rs [J/(kg K)]
heat_capacity_ratio: 1.4        # k [-]
viscosity: 18.36e-6             # mu [Pa s] at 20 C (section 6.3)
valve:
  discharge_coefficient: 0.82   # Cd [-]
  mass_flow_parameter: 0.0405   # Cm [s sqrt(K)/m] (eq. 6.12)
  mass_flow_ratio: 3.864        # Ck [-] (eq. 6.13)
  critical_pressure_ratio: 0.528 # Pcr [-]
  supply_area: 0.37e-6         # Ao of the supply valve [m^2] (0.37 mm^2)
  discharge_area: 0.435e-6      # Ao of the discharge valve [m^2] (0.435 mm^2, 5 x sonic conductance)
  response_time: 0.01           # [s] first-order time constant of the valve opening
supply_line:
  enabled: true
  model: compressible           # compressible (eq. 6.19, used by the thesis) or incompressible (6.18)
  diameter: 0.004               # D [m]
  length: 3.0                   # l [m]
  friction: fixed               # fixed (the value below, Table 6.2) or blasius (eqs. 6.20-6.21)
  friction_factor: 0.0083       # f [-] Fanning
  loss_scale: 50.0              # scaling factor for the other pressure losses (Table 6.2)
muscle:
  nominal_length: 0.290         # [m] unpressurised (DMSP-20-290)
  nominal_diameter: 0.020       # [m]
  volume_slope: -0.00568        # b1 [-] in re^2 = b1 L^2 + b0 (eq. 6.15, L and re in cm)
  volume_intercept: 6.735       # b0 [cm^2] (5.666 measured, 6.735 fitted for simulation)
  # No-load length L [cm] = h4 P^4 + h3 P^3 + h2 P^2 + h1 P + h0, P in bar absolute (Table 6.1)
  no_load_length: [-0.0219, 0.3793, -2.0976, 2.7791, 28.0692]

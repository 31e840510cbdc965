"""The rig's rules, once, for the real rig and the simulated one alike (no ROS).

- :mod:`~tensegrity_tools.rig.limits`: the limits and constants (stroke, pressure and
  force limits, sample period, watchdog, channel status codes), with their sources;
- :mod:`~tensegrity_tools.rig.valve_command`: the one check of a valve command;
- :mod:`~tensegrity_tools.rig.command_window`: commands answer samples;
- :mod:`~tensegrity_tools.rig.sensor_calibration`: Table 5.5's sensor scaling;
- :mod:`~tensegrity_tools.rig.plausibility`: sensors that read what cannot be;
- :mod:`~tensegrity_tools.rig.valve_safety`: what a valve may do, per sample;
- :mod:`~tensegrity_tools.rig.interlocks`: all of them in the order the rig applies them,
  used by the DAQ node and by the simulated plant node.
"""

"""The control law and its supervision: what runs every sample (no ROS).

- :mod:`~tensegrity_control.law.dead_band`: the relay with a dead band (thesis 4.2);
- :mod:`~tensegrity_control.law.transforms`: the co-ordinate transformations P, C, Q, D (4.3);
- :mod:`~tensegrity_control.law.multi_axis`: one control step of the multi-axis controller;
- :mod:`~tensegrity_control.law.supervisor`: every reason to hold, around that step;
- :mod:`~tensegrity_control.law.sample_pairing`: which samples the step may use (how old
  they are: :mod:`tensegrity_tools.feedback_age`).

The lowest layer of the package: it imports nothing else of it.
"""

"""Designing a structure for an application (thesis 8.2): a family of cell stacks
(:mod:`.cell_stack`), a spec of the task (:mod:`.design_spec`), each design judged by the
toolkit's own pieces (:mod:`.evaluation`), a multi-objective search against random
sampling (:mod:`.search`), the study and its files (:mod:`.study`, :mod:`.design_output`).
No ROS here; the command is ``tensegrity-design`` (:mod:`tensegrity_control.cli.design_cli`).
"""

"""A user's own structure through the real nodes (issue #25, Part 1): the plant and the
controller both take it from ``structure_file``, the controller deriving a, d and its
transforms from it; a square wave in lockstep tracked within the dead band."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_msgs.msg import ControllerState

#: Each structure with its dead band [m] and the time its muscles take to the 200 N
#: prestress [s]: the rig's 0.4 mm (config/controller.yaml) for the prism; 1 mm for the
#: twelve muscles, whose plate moves about three times as fast a valve (0.4 mm cycles,
#: tests/unit/test_own_structure_offline.py).
CASES = [('prism3_muscles.yaml', 4e-4, 3.0), ('rig_three_cell_12_muscles.yaml', 1e-3, 7.0)]


@pytest.mark.parametrize('structure, B, settle', CASES)
def test_a_structure_of_its_own_closes_the_loop_in_the_lockstep_graph(
    ros, graph, repo, structure, B, settle
):
    from tensegrity_control.analysis.kinematic_transforms import structure_transforms
    from tensegrity_pneumatics.kinematics import ActuatedStatics

    transforms, names = structure_transforms(ActuatedStatics.from_files(structure))
    d = transforms.num_dofs
    ns = '/own_structure'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    controller = graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', f'structure_file:={structure}', '-p', 'force_lookup:=true']
        + ['-p', f'position_tolerance:={B}', '-p', 'use_sim_time:=true'],
        name='controller',
    )
    states: list[ControllerState] = []
    sub = ros.node.create_subscription(
        ControllerState, f'{ns}/controller/state', states.append, 1000
    )
    try:
        ros.wait_for_subscriber(f'{ns}/demand', 30)
        demand = np.zeros(d)
        demand[0] = 0.005  # 5 mm on the first coordinate, the rest held at 0
        # The demand CLI on the structure's own coordinates (it waits for the
        # controller to acknowledge the message: DDS matches each end on its own).
        cli = graph.launch(
            ['tensegrity-demand', 'constant', '--structure', structure, '--set']
            + [f'{names[0]}=5', '--force', '200', '--once', '--topic', f'{ns}/demand'],
            name='demand_cli',
        )
        assert cli.popen.wait(timeout=60) == 0, cli.log()
        graph.launch(
            ['plant', *common, '-p', 'mode:=lockstep', '-p', 'start_subscribers:=1']
            + ['-p', f'structure_file:={structure}', '-p', f'stop_at:={settle + 5.0}'],
            name='plant',
        )
        end = settle + 4.0
        ros.wait(lambda: states and _t(states[-1]) >= end, 120, f'the run to {end:g} s')
    finally:
        ros.node.destroy_subscription(sub)
    log = controller.log()
    a = transforms.num_actuators
    assert f'transforms of {structure}: {a} muscles, coordinates {", ".join(names)}' in log
    last = [s for s in states if not s.holding][-1]
    assert len(last.position_demand) == d and len(last.u) == transforms.num_actuators
    # Within the dead band, which acts on the actuator errors C e (and one ADC step).
    assert np.abs(last.actuator_position_error).max() <= B + 7.6e-6
    # Then e = P (C e) (P C = I): each coordinate within the sum of its row of P times B
    # (the rig's: 2 B; a structure whose plate moves far for a muscle's mm, more).
    error = np.asarray(last.position_feedback) - demand
    assert np.all(np.abs(error) <= np.abs(transforms.P).sum(axis=1) * (B + 7.6e-6))
    assert abs(last.force_feedback[0] - 200.0) < 5.0


def _t(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec

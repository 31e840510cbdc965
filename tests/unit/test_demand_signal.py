import pytest

from tensegrity_control.cli.demand_cli import build_signal
from tensegrity_control.demand.demand_signal import DemandSignal, DofWave


def test_square_per_dof_with_delay():
    s = DemandSignal((DofWave('square', 0.01, 3.0, delay=3.0), DofWave(), DofWave()), (200.0,))
    assert s.at(1.0) == ([0.0, 0.0, 0.0], [200.0])
    assert s.at(3.5)[0][0] == 0.01 and s.at(5.0)[0][0] == -0.01


def test_cli_units_are_mm_and_si_on_the_wire():
    import argparse

    args = argparse.Namespace(
        kind='mixed',
        wave='sine',
        amplitude=[14.0, 12.0, 10.0],
        period=3.0,
        offset=0.0,
        delay=0.0,
        force=[150.0],
        dof='bend',
        bend=0,
        shear=0,
        twist=0,
    )
    s = build_signal(args)
    assert s.waves[0].amplitude == pytest.approx(0.014) and s.force == (150.0,)
    args = argparse.Namespace(kind='constant', bend=10.0, shear=-2.0, twist=0.0, force=[200.0])
    assert build_signal(args).at(0.0)[0] == pytest.approx([0.010, -0.002, 0.0])


def test_bad_waves():
    with pytest.raises(ValueError, match='unknown waveform'):
        DofWave('triangle')
    with pytest.raises(ValueError, match='period'):
        DofWave('sine', 0.01, 0.0)


def test_a_structures_own_coordinates_name_the_demand(capsys):
    from tensegrity_control.cli.demand_cli import main

    prism = ['--structure', 'prism3_muscles.yaml', '--dry-run']
    assert main(['constant', '--set', 'ry=-2.5', *prism]) == 0
    assert capsys.readouterr().out.strip() == 'demand: position [0.0, -2.5] mm, force [200.0] N'
    assert main(['step', '--dof', 'ry', '--amplitude', '4', *prism]) == 0
    assert 'position [0.0, 4.0] mm' in capsys.readouterr().out
    assert main(['mixed', '--amplitude', '3', *prism]) == 0  # one amplitude for each
    assert 'position [3.0, 3.0] mm' in capsys.readouterr().out
    assert main(['constant', '--bend', '10', *prism]) == 2
    assert 'no coordinate bend: the controller has rx, ry' in capsys.readouterr().err
    assert main(['square', '--dof', 'twist', *prism]) == 2
    assert '--dof twist: the controller has rx, ry' in capsys.readouterr().err
    assert main(['constant', '--set', 'rx5', *prism]) == 2
    assert 'expected NAME=MM' in capsys.readouterr().err


def test_waves_for_the_first_dofs_and_the_rest_held_at_zero():
    from tensegrity_control.demand.demand_signal import DofWave, dof_waves

    waves = dof_waves(4, ['square', 'sine'], [0.01, 0.002], [3.0, 2.0], [0.0, 0.0], [1.0, 0.0])
    assert [w.kind for w in waves] == ['square', 'sine', 'constant', 'constant']
    assert waves[2:] == (DofWave(), DofWave()) and waves[1].amplitude == 0.002
    assert [w.at(10.0) for w in waves[2:]] == [0.0, 0.0]
    rig = (['square', 'constant', 'constant'], [0.01, 0.0, 0.0], [3.0] * 3, [0.0] * 3, [3.0] * 3)
    assert [w.kind for w in dof_waves(2, *rig)] == ['square', 'constant']  # a 0 dropped
    with pytest.raises(ValueError, match='3 waves for a controller of 2'):
        dof_waves(2, ['square'] * 3, [0.0] * 3, [1.0] * 3, [0.0] * 3, [0.0] * 3)
    offset = (['square', 'constant'], [0.01, 0.0], [3.0] * 2, [0.0, 0.002], [3.0] * 2)
    with pytest.raises(ValueError, match='not a constant 0'):
        dof_waves(1, *offset)  # a 2 mm hold on a coordinate the controller lacks
    with pytest.raises(ValueError, match='amplitudes 1'):
        dof_waves(3, ['square', 'sine'], [0.01], [3.0, 2.0], [0.0, 0.0], [1.0, 0.0])

import json

import pytest

from tensegrity_control.analysis import stability_plots
from tensegrity_control.cli import stability_cli


def test_stability_cli_json(capsys):
    assert (
        stability_cli.main(
            [
                '--mass',
                '12',
                '--stiffness',
                '1e3',
                '--damping',
                '50',
                '--speed',
                '0.014',
                '--tolerance',
                '1e-3',
                '--json',
            ]
        )
        == 0
    )
    report = json.loads(capsys.readouterr().out)
    assert round(report['criterion'], 2) == 1.69 and report['stable'] is False


def test_stability_cli_rejects_bad_input(capsys):
    assert (
        stability_cli.main(
            ['--mass', '-1', '--stiffness', '1e3', '--damping', '50', '--speed', '0.014']
        )
        == 2
    )
    assert 'mass' in capsys.readouterr().err


def test_plots_written(tmp_path):
    paths = stability_plots.write_all(tmp_path)
    assert len(paths) == 8
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_stability_cli_identifies_the_rigs_bend_axis(capsys):
    """--structure: the axis identified on the simulated rig, the loop's dead time by default
    (README: w_n 59 rad/s, zeta 0.41, v 32 mm/s at 200 N; B_min 0.62 mm with 17 ms)."""
    argv = ['--structure', 'rig.yaml', '--dof', 'bend', '--force', '200', '--tolerance', '4e-4']
    assert stability_cli.main([*argv, '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['axis']['natural_frequency'] == pytest.approx(59.0, rel=0.02)
    assert report['delay'] == pytest.approx(0.017)
    assert report['minimum_tolerance'] == pytest.approx(0.62e-3, rel=0.03)
    assert report['criterion'] == pytest.approx(report['minimum_tolerance'] / 4e-4)
    # the adaptive dead band starts at the recommended B (0.89 mm here), within its bounds
    adaptive = report['adaptive_start']
    assert adaptive['low'] < report['recommended_tolerance'] < adaptive['high']
    assert adaptive['start'] == report['recommended_tolerance']
    assert stability_cli.main([*argv, '--delay', '0']) == 0  # the thesis's form
    out = capsys.readouterr().out
    assert 'bend at 200 N' in out and 'adaptive dead band starts' in out


def test_stability_cli_wants_one_system_not_both(capsys):
    assert stability_cli.main(['--structure', 'rig.yaml', '--mass', '12']) == 2
    assert 'do not give them too' in capsys.readouterr().err
    assert stability_cli.main(['--mass', '12']) == 2
    assert 'or --structure' in capsys.readouterr().err


def test_stability_cli_identifies_a_structures_own_coordinate(capsys):
    """The prism's rx (its derived coordinates rx, ry): the axis identified with the
    transforms its controller runs; it is symmetric, so rx and ry agree (within 1 %)."""
    reports = {}
    for dof in ('rx', 'ry'):
        argv = ['--structure', 'prism3_muscles.yaml', '--dof', dof, '--json']
        assert stability_cli.main(argv) == 0
        reports[dof] = json.loads(capsys.readouterr().out)
    assert reports['rx']['axis']['dof'] == 'rx'
    for key in ('natural_frequency', 'speed'):
        assert reports['rx']['axis'][key] == pytest.approx(reports['ry']['axis'][key], rel=0.01)
    assert stability_cli.main(['--structure', 'prism3_muscles.yaml', '--dof', 'bend']) == 2
    assert "no coordinate 'bend'; its coordinates: rx, ry" in capsys.readouterr().err

"""A user's own structure through the offline loop (issue #25, Part 1): a 3-strut prism
with 3 muscles, the three-cell rig with muscles in every cell (12), and a 4-strut prism
written here from scratch, each with the controller its structure gives (derived
coordinates), a square wave held within the dead band."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml

from tensegrity_control.cli.scenario_cli import main as scenario_main
from tensegrity_control.offline.scenario import SCENARIOS, run_scenario

ADC_STEP = 7.6e-6  # one displacement LSB [m] (16 bits over +-10 V, Table 5.5)


def prism(n: int, radius: float = 0.3, height: float = 0.5) -> dict:
    """An n-strut prism in the file format: base fixed, the n short diagonals muscles."""
    twist = np.pi / 2 + np.pi / n  # the prism's equilibrium twist, 90 + 180/n deg
    nodes = []
    for level, (z, offset) in enumerate(((0.0, 0.0), (height, twist))):
        for i in range(n):
            th = 2 * np.pi * i / n + offset
            xyz = [float(radius * np.cos(th)), float(radius * np.sin(th)), float(z)]
            nodes.append({'label': f'{"bt"[level]}{i}', 'position': xyz, 'mass': 0.126})
    X = {node['label']: np.array(node['position']) for node in nodes}

    def member(a, b, kind, short, k):
        length = float(np.linalg.norm(X[a] - X[b]))
        return {'label': a + b, 'nodes': [a, b], 'kind': kind, 'rest_length': length - short,
                'stiffness': k}  # fmt: skip

    members = [member(f't{i}', f't{(i + 1) % n}', 'cable', 3e-4, 1.6e6) for i in range(n)]
    members += [member(f'b{i}', f't{i}', 'strut', 0.0, 4.1e6) for i in range(n)]
    near = min(range(n), key=lambda j: np.linalg.norm(X['b0'] - X[f't{j}']))
    members += [member(f'b{i}', f't{(i + near) % n}', 'actuated', 0.02, 1e4) for i in range(n)]
    supports = [{'node': f'b{i}', 'dofs': 'all'} for i in range(n)]
    return {'name': f'{n}-strut prism', 'nodes': nodes, 'members': members, 'supports': supports}


def _held_within_the_band(r, B: float) -> None:
    """At the end of every held segment each relay's input C e is within B (+ one ADC
    step), and the run has no limit cycle."""
    assert r.metrics['limit_cycle'] is False
    changes = np.flatnonzero(np.any(np.diff(r.demand, axis=0), axis=1)) + 1
    ends = np.r_[changes, len(r.t)] - 1
    for end in ends:
        e = r.demand[end] - r.feedback[end]
        assert np.abs(r.transforms.C @ e).max() <= B + ADC_STEP, (r.t[end], e)


CASES = [
    ('prism3_muscles.yaml', 4e-4, 3.0, ('rx', 'ry')),
    ('rig_three_cell_12_muscles.yaml', 1e-3, 7.0, ('x', 'y', 'z', 'rx', 'ry', 'rz')),
]


@pytest.mark.parametrize('structure, B, settle, names', CASES)
def test_a_packaged_structure_of_its_own_holds_a_square_wave(structure, B, settle, names):
    sc = replace(SCENARIOS['square10-b04'], structure=structure, tolerance=B, delay=settle,
                 duration=settle + 6.0)  # fmt: skip
    r = run_scenario(sc)
    assert r.dof_names == names
    assert r.u.shape[1] == r.transforms.num_actuators
    _held_within_the_band(r, B)
    assert r.metrics['force_error_N'] < 3.0  # the force loop's own band, Bf = 3 N


def test_twelve_muscles_at_the_rigs_dead_band_cycle():
    """Why the 12-muscle structure runs at 1 mm: its plate moves about three times as
    far for a valve's opening, and at the rig's 0.4 mm the loop cycles."""
    sc = replace(SCENARIOS['square10-b04'], structure='rig_three_cell_12_muscles.yaml',
                 delay=7.0, duration=13.0)  # fmt: skip
    assert run_scenario(sc).metrics['limit_cycle'] is True


def test_a_structure_written_from_scratch_through_the_cli(tmp_path, capsys):
    path = tmp_path / 'prism4.yaml'
    path.write_text(yaml.safe_dump(prism(4)))
    assert scenario_main(['square10-b04', '--structure', str(path), '--json']) == 0
    metrics = yaml.safe_load(capsys.readouterr().out)
    assert sorted(metrics['steady_state_error_mm']) == ['rx', 'ry']
    assert metrics['limit_cycle'] is False
    sc = replace(SCENARIOS['square10-b04'], structure=str(path))
    _held_within_the_band(run_scenario(sc), 4e-4)


def test_a_scenario_the_structure_cannot_follow_is_refused_in_one_line(capsys):
    code = scenario_main(['square10-twist-b04', '--structure', 'prism3_muscles.yaml'])
    err = capsys.readouterr().err.strip()
    assert code == 2 and '\n' not in err
    assert 'moves DOF 2' in err and 'holds 2 coordinates (rx, ry)' in err

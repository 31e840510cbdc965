"""Scenario sweeps: the grid, the pool, the table and the figure."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from tensegrity_control.cli.scenario_cli import main as scenario_main
from tensegrity_control.offline.sweep import parse_sweep, run_sweep, write_sweep


def test_ranges_and_lists_parse_and_bad_ones_are_refused():
    grid = parse_sweep(['B_mm=0.2:0.6:0.2', 'force_N=100,200'])
    assert grid == {'B_mm': [0.2, 0.4, 0.6], 'force_N': [100.0, 200.0]}
    for bad, match in (
        (['mass_kg=1:2:1'], 'cannot sweep'),
        (['B_mm=0.1:0.5'], 'START:STOP:STEP'),
        (['B_mm=0.5:0.1:-0.1'], 'START:STOP:STEP'),
    ):
        with pytest.raises(ValueError, match=match):
            parse_sweep(bad)


def test_a_small_sweep_runs_in_a_pool_and_is_written(tmp_path):
    grid = parse_sweep(['B_mm=0.2,0.4', 'friction_N=0,20'])
    rows = run_sweep('square10-b04', grid, duration=4.5, workers=2, progress=False)
    assert [(r['B_mm'], r['friction_N']) for r in rows] == [
        (0.2, 0.0),
        (0.2, 20.0),
        (0.4, 0.0),
        (0.4, 20.0),
    ]
    assert all('bend_error_mm' in r and 'limit_cycle' in r for r in rows)
    assert [r['df_error'] for r in rows if r['friction_N']] == [
        'Coulomb friction: the axis of 4.4.1 is linear'
    ] * 2
    for r in (r for r in rows if not r['friction_N']):  # the describing function: B_min / B
        assert r['df_criterion'] == pytest.approx(r['df_min_B_mm'] / r['B_mm'])
        assert r['df_criterion_delayed'] == pytest.approx(r['df_min_B_delayed_mm'] / r['B_mm'])
        assert r['df_min_B_delayed_mm'] > 2 * r['df_min_B_mm'] > 0
    paths = write_sweep(rows, tmp_path, grid)
    assert all(p.stat().st_size > 0 for p in paths)
    table = list(csv.DictReader(open(tmp_path / 'sweep.csv')))
    assert len(table) == 4 and json.loads((tmp_path / 'sweep.json').read_text()) == rows


def test_the_cli_refuses_a_bad_sweep_with_the_reason(capsys):
    with pytest.raises(SystemExit):
        scenario_main(['square10-b04', '--sweep', 'colour=1:2:1'])
    assert 'cannot sweep' in capsys.readouterr().err


def test_every_option_applies_to_every_case_of_a_sweep_or_is_refused(tmp_path, capsys):
    """--params, --friction, --noise and --seed reach every case (they were dropped: each
    case ran the nominal plant); an option that cannot apply is refused, exit 2."""
    from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
    from tensegrity_pneumatics.plant_config import plant_config_from_file

    params = tmp_path / 'plant.yaml'
    params.write_text('plant:\n  muscle_damping: 3.0e2\n')
    options = ['--params', str(params), '--friction', '5', '--noise', '0.001', '--seed', '3']
    out = tmp_path / 'sweep'
    argv = ['square10-b04', '--duration', '4.5', *options, '--workers', '1', '--out', str(out)]
    assert scenario_main([*argv, '--sweep', 'B_mm=0.4']) == 0
    row = json.loads((out / 'sweep.json').read_text())[0]
    config = plant_config_from_file(params)
    direct = run_scenario(
        SCENARIOS['square10-b04'],
        4.5,
        plant_config=replace(config, friction_coulomb=5.0),
        noise_voltage=0.001,
        seed=3,
    ).metrics
    assert row['bend_error_mm'] == direct['steady_state_error_mm']['bend']
    nominal = run_scenario(SCENARIOS['square10-b04'], 4.5).metrics
    assert row['bend_error_mm'] != nominal['steady_state_error_mm']['bend']
    for bad, match in (
        (['--params', str(tmp_path / 'none.yaml'), '--sweep', 'B_mm=0.4'], 'cannot read'),
        (['--noise', '0.001', '--sweep', 'noise_mV=0,1'], 'contradict'),
        (['--friction', '5', '--sweep', 'friction_N=0,1'], 'contradict'),
        (['--plots', str(tmp_path), '--sweep', 'B_mm=0.4'], 'does not apply'),
        (['--workers', '2'], 'applies to --sweep and --adaptive-study only'),
        (['--scheduler', 'local'], 'applies to --sweep and --adaptive-study only'),
    ):
        with pytest.raises(SystemExit) as exc:
            scenario_main(['square10-b04', *bad])
        assert exc.value.code == 2 and match in capsys.readouterr().err, bad


def test_the_sweep_figure_reads_in_words_and_no_mark_hides_another():
    """Labels in words and units; each series its own marker, offset sideways so that
    equal values stay apart; the cycle marks over the points; legends off the data."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from tensegrity_control.offline.sweep import sweep_figure

    grid = {'B_mm': [0.2, 0.4], 'force_N': [150.0, 200.0, 250.0]}
    rows = [
        {'B_mm': b, 'force_N': f, 'bend_error_mm': 0.3, 'limit_cycle': b < 0.3,
         'df_criterion_delayed': 1.2 if b < 0.3 else 0.5, 'df_min_B_mm': 0.13,
         'df_min_B_delayed_mm': 0.6}
        for b in grid['B_mm'] for f in grid['force_N']
    ]  # fmt: skip
    fig = sweep_figure(rows, grid)
    try:
        ax = fig.axes[0]
        assert ax.get_xlabel() == 'position dead band B [mm]'
        assert ax.get_ylabel() == 'steady-state bend error [mm]'
        series = [line for line in ax.get_lines() if line.get_linestyle() == '-']
        assert [line.get_label() for line in series] == [
            'force demand = 150 N',
            'force demand = 200 N',
            'force demand = 250 N',
        ]
        assert len({line.get_marker() for line in series}) == 3
        # The same error at the same B: the series' points apart by 8 % of the B step.
        firsts = sorted(line.get_xdata()[0] for line in series)
        assert np.diff(firsts) == pytest.approx([0.016, 0.016])
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        legends = [a for a in ax.get_children() if isinstance(a, matplotlib.legend.Legend)]
        assert len(legends) == 2  # the series', and what the marks mean
        for legend in legends:
            assert not legend.get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))
        cycles = [line for line in ax.get_lines() if line.get_marker() == 'x']
        assert len(cycles) == 3 and all(line.get_zorder() > 2 for line in cycles)
    finally:
        plt.close(fig)

"""The digital twin: a nominal run reproduced to the ADC step, perturbed parameters found."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
from tensegrity_control.offline.twin import (
    Recording,
    fit,
    prediction_errors,
    replay,
    write_parameters,
)
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.plant_config import PlantConfig, plant_config_from_file

RIG = Structure.load(resolve_structure('rig.yaml'))


def _recording(r) -> Recording:
    switch = np.full(len(r.t), r.command_latency)  # each command's write, as valve/state says
    return Recording(r.t, r.pressure, r.displacement, r.u, r.muscle_force, switch)


def perturbed() -> PlantConfig:
    """Supply area x 0.8, damping x 1.5, muscle 0 two millimetres long."""
    prm = load_parameters()
    valve = replace(prm.valve, supply_area=0.8 * prm.valve.supply_area)
    return PlantConfig(
        pneumatics=replace(prm, valve=valve),
        muscle_damping=1.5 * 150.0,
        muscle_length_offsets=(0.002, 0.0, 0.0, 0.0),
    )


def test_a_twin_of_a_nominal_run_reproduces_its_sensors():
    rec = _recording(run_scenario(SCENARIOS['square10-b04'], duration=6.0))
    errors = prediction_errors(rec, replay(rec, RIG))
    assert errors['displacement_mm']['max'] == [0.0] * 4  # (noise off: to the ADC step)
    assert errors['pressure_bar']['max'] == [0.0] * 4
    # The force as the force lookup computes it from the twin's sensors: the recording's
    # (the plant's own tension, with its damping, was 1.2 N RMS, 10 N max from it).
    assert errors['force_N']['max'] == [0.0] * 4


def test_the_fit_recovers_perturbed_parameters(tmp_path):
    rec = _recording(
        run_scenario(SCENARIOS['square10-b04'], duration=9.0, plant_config=perturbed())
    )
    result = fit(rec, RIG, ['supply_area', 'muscle_damping', 'zero_offsets'])
    nominal_area = load_parameters().valve.supply_area
    assert result.values['supply_area'] == pytest.approx(0.8 * nominal_area, rel=0.05)
    assert result.values['muscle_damping'] == pytest.approx(225.0, rel=0.05)
    np.testing.assert_allclose(result.values['zero_offsets'], [0.002, 0, 0, 0], atol=0.2e-3)
    assert result.rms_after['displacement_mm'] < result.rms_before['displacement_mm'] / 5
    assert all(s >= 0 for s in result.std['zero_offsets'])
    # The fitted model, written and read back, is the one found.
    write_parameters(result, tmp_path / 'fitted.yaml')
    again = plant_config_from_file(tmp_path / 'fitted.yaml')
    assert again.pneumatics.valve.supply_area == pytest.approx(result.values['supply_area'])
    assert again.muscle_length_offsets == pytest.approx(result.values['zero_offsets'])


def test_unknown_fit_parameters_short_recordings_and_bad_files_are_refused(tmp_path):
    rec = _recording(run_scenario(SCENARIOS['square10-b04'], duration=0.5))
    with pytest.raises(ValueError, match='cannot fit'):
        fit(rec, RIG, ['valve_colour'])
    with pytest.raises(ValueError, match='>= 2 samples'):
        Recording(rec.t[:1], rec.pressure[:1], rec.displacement[:1], rec.applied[:1])
    bad = tmp_path / 'plant.yaml'
    bad.write_text('plant: {mass: 1.0}')
    with pytest.raises(ValueError, match='unknown plant key'):
        plant_config_from_file(bad)


def _bag(folder, muscles: int = 4, samples: int = 20):
    """A bag of sensors and applied valve states at rest (as the plant would record)."""
    from rclpy.serialization import serialize_message

    from tensegrity_msgs.msg import MuscleSensors, ValveState
    from tensegrity_tools.bag import BagWriter

    writer = BagWriter(folder)
    writer.add_topic('/tensegrity/muscle/sensors', 'tensegrity_msgs/msg/MuscleSensors')
    writer.add_topic('/tensegrity/valve/state', 'tensegrity_msgs/msg/ValveState')
    for k in range(samples):
        stamp = 10_000_000 * k
        s = MuscleSensors(pressure=[2e5] * muscles, displacement=[0.0] * muscles)
        s.header.stamp.sec, s.header.stamp.nanosec = divmod(stamp, 10**9)
        v = ValveState(applied=[0] * muscles)
        v.header.stamp = s.header.stamp
        writer.write('/tensegrity/muscle/sensors', serialize_message(s), stamp)
        writer.write('/tensegrity/valve/state', serialize_message(v), stamp)
    writer.close()
    return folder


def test_the_twin_cli_answers_bad_input_in_one_line(tmp_path, capsys):
    """A file that is not MCAP (InvalidMagic before), a bag of another muscle count than
    the structure's (a ValueError traceback before): one line, exit 2."""
    from tensegrity_control.cli.twin_cli import main

    (tmp_path / 'not.mcap').write_text('not mcap')
    assert main([str(tmp_path / 'not.mcap')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'not a readable MCAP file' in err[0]
    bag = _bag(tmp_path / 'three', muscles=3)
    assert main([str(bag), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'the recording has 3 muscles, the plant 4' in err[0], err
    assert main([str(_bag(tmp_path / 'four')), '--out', str(tmp_path / 'out')]) == 0


def test_the_dofs_errors_are_in_the_structures_own_coordinates():
    """The DOFs' errors through the P given (the structure's controller's), for any muscle
    count: none without one, and a P of another muscle count refused."""
    rec = _recording(run_scenario(SCENARIOS['square10-b04'], duration=3.0))
    pred = replay(rec, RIG)
    assert 'dof_mm' not in prediction_errors(rec, pred)
    P = np.array([[1.0, -1.0, 0.0, 0.0]])  # one coordinate: muscles 0 against 1
    errors = prediction_errors(rec, pred, P)
    expected = np.abs((pred.displacement - rec.displacement)[1:] @ P.T).max(axis=0) * 1e3
    assert errors['dof_mm']['max'] == pytest.approx(expected.round(5).tolist(), abs=1e-9)
    with pytest.raises(ValueError, match='does not fit 4 muscles'):
        prediction_errors(rec, pred, np.ones((2, 3)))

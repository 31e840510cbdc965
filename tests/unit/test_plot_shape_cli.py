"""``tensegrity-plot BAG --shape T ... --animate FPS`` on a bag of the simulated rig's
sensors alone (no controller): the shape figures, and clear errors for bad requests."""

from __future__ import annotations

import pytest
from rclpy.serialization import serialize_message

from tensegrity_control.cli.plot_cli import main
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_msgs.msg import MuscleSensors
from tensegrity_pneumatics.plant import Plant
from tensegrity_tools.bag import BagWriter

TOPIC = '/tensegrity/muscle/sensors'


@pytest.fixture(scope='module')
def sensor_bag(tmp_path_factory):
    """2 s of the plant at 100 Hz: a bend pulse for 0.15 s from 0.2 s, then valves held."""
    plant = Plant(Structure.load(resolve_structure('rig.yaml')))
    folder = tmp_path_factory.mktemp('bag') / 'run'
    writer = BagWriter(folder)
    writer.add_topic(TOPIC, 'tensegrity_msgs/msg/MuscleSensors')
    for k in range(200):
        t = 0.01 * k
        plant.advance([1, 0, 0, 1] if 0.2 <= t < 0.35 else [0, 0, 0, 0], 0.01)
        m = MuscleSensors(
            pressure=plant.gauge_pressure().tolist(),
            displacement=plant.displacement().tolist(),
            voltage=[0.0] * 8,
            channel_status=[0] * 8,
        )
        stamp = 5_000_000_000 + 10_000_000 * k
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        writer.write(TOPIC, serialize_message(m), stamp)
    writer.close()
    return folder


def test_shape_frames_and_an_animation_of_a_sensor_bag(sensor_bag, tmp_path, capsys):
    out = tmp_path / 'plots'
    argv = [str(sensor_bag), '--out', str(out), '--shape', '1.5', '1.9', '--animate', '5']
    assert main(argv) == 0
    assert (out / 'shape.png').stat().st_size > 10_000
    from PIL import Image

    with Image.open(out / 'shape.gif') as im:
        assert im.n_frames == 10  # 2 s at 5 frames a second
    err = capsys.readouterr().err
    mismatch = [float(line.split()[-2]) for line in err.splitlines() if 'mismatch' in line]
    # At rest, 1.15 s and more after the pulse, the statics are the plant's: the solved
    # muscle lengths are the simulated sensors' to well within a micrometre (printed to
    # the micrometre).
    assert len(mismatch) == 2 and max(mismatch) < 1e-3  # [mm]
    assert 'shape figures only' in err


@pytest.mark.parametrize(
    'extra, message',
    [
        (['--shape', '3.0'], 'outside the run'),
        (['--animate', '-1'], 'must be positive'),
        (['--shape', '1.0', '--force-scale', '0'], 'force scale must be positive'),
        (['--shape', '1.0', '--structure', 'no_such_structure.yaml'], 'no_such_structure'),
    ],
)
def test_bad_shape_requests_are_refused_with_a_clear_error(
    sensor_bag, tmp_path, capsys, extra, message
):
    assert main([str(sensor_bag), '--out', str(tmp_path / 'p'), *extra]) == 2
    assert message in capsys.readouterr().err


def test_a_bag_without_sensors_cannot_give_a_shape(tmp_path, capsys):
    folder = tmp_path / 'empty'
    writer = BagWriter(folder)
    writer.add_topic(TOPIC, 'tensegrity_msgs/msg/MuscleSensors')
    writer.close()
    assert main([str(folder), '--shape', '0.0']) == 2
    assert f'no {TOPIC} messages' in capsys.readouterr().err

"""Bags written by tensegrity_tools.bag, read back by an independent rosbag2 reader.

``rosbags`` parses rosbag2's metadata.yaml (version 9: QoS profiles as text, type hashes)
and the MCAP file, and builds its message types from the ``ros2msg`` schema texts stored
in the file (nested types included), as ``ros2 bag`` on a full install would.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from tensegrity_msgs.msg import ControllerState, MuscleSensors
from tensegrity_tools.bag import BagWriter, qos_profile_yaml


def _write(folder: Path) -> list[MuscleSensors]:
    writer = BagWriter(folder)
    writer.add_topic('/t/sensors', 'tensegrity_msgs/msg/MuscleSensors')
    writer.add_topic(
        '/t/state',
        'tensegrity_msgs/msg/ControllerState',
        qos_profile_yaml(reliability='best_effort', durability='transient_local', depth=5),
    )
    sent = []
    for i in range(30):
        m = MuscleSensors(
            pressure=[1e5 + i, 2e5, 3e5, 4e5],
            displacement=[0.001 * i, 0.0, -0.002, 0.003],
            voltage=[1.0] * 8,
            channel_status=[0, 0, 0, 0, 0, 1, 0, 0],
        )
        m.header.stamp.sec, m.header.stamp.nanosec = 7, 10_000_000 * i
        writer.write('/t/sensors', serialize_message(m), 1_000_000_000 + 10_000_000 * i)
        sent.append(m)
    state = ControllerState(u=[1, 0, -1, 0], holding=True, hold_reason='no demand yet')
    writer.write('/t/state', serialize_message(state), 1_400_000_000)
    writer.close()
    return sent


def test_rosbag2_metadata_and_counts(tmp_path):
    _write(tmp_path / 'bag')
    with Reader(tmp_path / 'bag') as reader:
        assert reader.message_count == 31
        assert reader.duration == 400_000_000 + 1  # rosbag2 counts the end inclusive
        topics = {c.topic: c for c in reader.connections}
        assert topics['/t/sensors'].msgtype == 'tensegrity_msgs/msg/MuscleSensors'
        assert topics['/t/sensors'].msgcount == 30
        qos = topics['/t/state'].ext.offered_qos_profiles[0]
        assert (qos.reliability.name, qos.durability.name, qos.depth) == (
            'BEST_EFFORT',
            'TRANSIENT_LOCAL',
            5,
        )


def test_messages_decode_from_the_schemas_in_the_file(tmp_path):
    sent = _write(tmp_path / 'bag')
    with AnyReader(
        [tmp_path / 'bag'], default_typestore=get_typestore(Stores.ROS2_JAZZY)
    ) as reader:
        raw_by_topic: dict[str, list] = {}
        for connection, log_time, raw in reader.messages():
            raw_by_topic.setdefault(connection.topic, []).append((log_time, raw))
        got = [
            (t, reader.deserialize(raw, 'tensegrity_msgs/msg/MuscleSensors'))
            for t, raw in raw_by_topic['/t/sensors']
        ]
        # ControllerState: the type rosbags built from the file's schema has every field of
        # the .msg with its type, and the stored bytes are rclpy's, byte for byte. (rosbags
        # refuses to decode it: Fast CDR 2 pads a message to 8 bytes at the end and rosbags
        # wants the exact size, whatever wrote the bag; MuscleSensors ends aligned.)
        _, fields = reader.typestore.fielddefs['tensegrity_msgs/msg/ControllerState']
    assert [t for t, _ in got] == [1_000_000_000 + 10_000_000 * i for i in range(30)]
    for (_, m), s in zip(got, sent):
        np.testing.assert_array_equal(m.pressure, s.pressure)
        np.testing.assert_array_equal(m.displacement, s.displacement)
        assert list(m.channel_status) == list(s.channel_status)
        assert (m.header.stamp.sec, m.header.stamp.nanosec) == (
            s.header.stamp.sec,
            s.header.stamp.nanosec,
        )
    expected = ControllerState.get_fields_and_field_types()
    assert [name for name, _ in fields] == list(expected)
    by_name = dict(fields)
    assert by_name['u'][1][0][1][0] == 'int8' and by_name['hold_reason'][1][0] == 'string'
    assert by_name['position_tolerance'][1][0][1][0] == 'float64'
    ((_, raw),) = raw_by_topic['/t/state']
    state = deserialize_message(raw, ControllerState)
    assert (
        state.holding and state.hold_reason == 'no demand yet' and list(state.u) == [1, 0, -1, 0]
    )


def test_unknown_type_is_refused_when_added(tmp_path):
    writer = BagWriter(tmp_path / 'bag')
    with pytest.raises(Exception, match='no .msg file'):
        writer.add_topic('/x', 'no_such_pkg/msg/Nothing')
    writer.close()


def test_a_bag_from_time_zero_has_the_duration_its_metadata_and_rosbags_give(tmp_path):
    """A lockstep bag's first log time is 0 (the simulated clock's start): it was taken as
    unset, and info said 9.090 s where the metadata and rosbags said 9.100 s."""
    import yaml

    from tensegrity_tools.bag import bag_info

    writer = BagWriter(tmp_path / 'bag')
    writer.add_topic('/t/sensors', 'tensegrity_msgs/msg/MuscleSensors')
    for k in range(911):
        writer.write('/t/sensors', serialize_message(MuscleSensors()), 10_000_000 * k)
    writer.close()
    info = bag_info(tmp_path / 'bag')
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    duration_ns = meta['rosbag2_bagfile_information']['duration']['nanoseconds']
    assert duration_ns == 9_100_000_000
    with Reader(tmp_path / 'bag') as reader:  # rosbags counts both end nanoseconds
        assert reader.duration == duration_ns + 1
    assert info.start_ns == 0 and info.duration == pytest.approx(9.1, abs=1e-9)

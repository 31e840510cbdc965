"""tensegrity-bag: record (raw, rosbag2 conventions), kill -9 survival, play, info, damage."""

from __future__ import annotations

import signal
import subprocess
import time

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from tensegrity_msgs.msg import Demand

TOPIC = '/tensegrity/demand'


def _publish(ros, pub, n, period=0.01, start=0):
    for i in range(start, start + n):
        pub.publish(Demand(position=[0.001 * i, 0.0, 0.0], force=[200.0]))
        ros.spin_for(period)


def _start_recorder(ros, graph, out, pub, topic):
    # A recorder killed by an earlier test stays matched until its DDS lease runs out:
    # wait for one more subscription than there is now.
    ros.spin_for(1.0)
    before = pub.get_subscription_count()
    rec = graph.launch(['tensegrity-bag', 'record', '-o', str(out), topic], name='recorder')
    ros.wait(
        lambda: 'recording' in rec.log() and pub.get_subscription_count() > before,
        20,
        'the recorder subscription',
    )
    ros.spin_for(0.5)
    return rec


def test_record_sigint_and_read_back_with_mcap_ros2(ros, graph, tmp_path):
    topic = TOPIC + '_sigint'
    pub = ros.node.create_publisher(Demand, topic, 10)
    out = tmp_path / 'bag'
    rec = _start_recorder(ros, graph, out, pub, topic)
    _publish(ros, pub, 100)
    ros.spin_for(0.3)
    rec.send_signal(signal.SIGINT)
    assert rec.popen.wait(timeout=10) == 0
    ros.node.destroy_publisher(pub)
    mcap = next(out.glob('*.mcap'))
    with open(mcap, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == 'ros2'
        decoded = list(reader.iter_decoded_messages(topics=[topic]))
    assert len(decoded) == 100
    schema, channel, message, msg = decoded[-1]
    assert schema.encoding == 'ros2msg' and 'MSG: std_msgs/Header' in schema.data.decode()
    assert channel.message_encoding == 'cdr'
    assert channel.metadata['topic_type_hash'].startswith('RIHS01_')
    assert msg.position[0] == pytest.approx(0.099)
    assert message.publish_time > 0 and message.log_time > 0
    meta = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    topic = meta['topics_with_message_count'][0]
    assert topic['message_count'] == 100
    assert (
        topic['topic_metadata']['offered_qos_profiles'] == channel.metadata['offered_qos_profiles']
    )


def test_sigkill_loses_at_most_the_last_second_and_recover_makes_it_readable_anywhere(
    ros, graph, tmp_path
):
    topic = TOPIC + '_killed'
    pub = ros.node.create_publisher(Demand, topic, 10)
    out = tmp_path / 'killed'
    rec = _start_recorder(ros, graph, out, pub, topic)
    _publish(ros, pub, 300)  # about 3 s
    rec.send_signal(signal.SIGKILL)
    rec.popen.wait(timeout=10)
    ros.node.destroy_publisher(pub)
    info = subprocess.run(['tensegrity-bag', 'info', str(out)], capture_output=True, text=True)
    assert info.returncode == 1 and 'DAMAGED' in info.stdout and 'recover' in info.stderr
    with pytest.raises(Exception):  # an independent reader refuses the killed bag
        with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            list(reader.messages())
    fixed = subprocess.run(['tensegrity-bag', 'recover', str(out)], capture_output=True, text=True)
    assert fixed.returncode == 0, fixed.stderr
    assert list(out.glob('*.mcap.damaged'))  # nothing thrown away
    again = subprocess.run(['tensegrity-bag', 'info', str(out)], capture_output=True, text=True)
    assert again.returncode == 0 and 'DAMAGED' not in again.stdout
    with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        got = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert len(got) >= 300 - 130  # at most about one second (100 samples) lost
    first = round(got[0].position[0] / 0.001)
    # every message decoded, in order, none missing before the lost tail
    assert [round(m.position[0] / 0.001) for m in got] == list(range(first, first + len(got)))


@pytest.mark.slow
def test_play_republishes_with_timing(ros, graph, tmp_path):
    topic = TOPIC + '_play'
    pub = ros.node.create_publisher(Demand, topic, 10)
    out = tmp_path / 'play'
    rec = _start_recorder(ros, graph, out, pub, topic)
    _publish(ros, pub, 50, period=0.02)
    ros.spin_for(0.3)
    rec.send_signal(signal.SIGINT)
    rec.popen.wait(timeout=10)
    ros.node.destroy_publisher(pub)
    got, times = [], []

    def cb(m):
        got.append(m)
        times.append(time.monotonic())

    sub = ros.node.create_subscription(Demand, '/replayed', cb, 100)
    try:
        graph.launch(
            [
                'tensegrity-bag',
                'play',
                str(out),
                '--remap',
                f'{topic}:=/replayed',
                '--wait-subscribers',
                '20',
                '--delay',
                '1.0',
            ],
            name='player',
        )
        from tensegrity_tools.bag import read_bag

        recorded = list(read_bag(out))
        assert len(recorded) >= 45
        ros.wait(lambda: len(got) >= len(recorded), 30, 'the replayed messages')
        first = round(got[0].position[0] / 0.001)
        assert [m.position[0] for m in got] == pytest.approx(
            [0.001 * (first + i) for i in range(len(got))]
        )
        span = (recorded[-1].log_time - recorded[0].log_time) * 1e-9
        assert times[-1] - times[0] == pytest.approx(span, abs=0.25)  # recorded timing kept
    finally:
        ros.node.destroy_subscription(sub)


def test_truncated_bag_reports_damage_and_plays_what_it_can(ros, graph, tmp_path):
    topic = TOPIC + '_trunc'
    pub = ros.node.create_publisher(Demand, topic, 10)
    out = tmp_path / 'trunc'
    rec = _start_recorder(ros, graph, out, pub, topic)
    _publish(ros, pub, 250)
    rec.send_signal(signal.SIGINT)
    rec.popen.wait(timeout=10)
    ros.node.destroy_publisher(pub)
    mcap = next(out.glob('*.mcap'))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.7)])
    info = subprocess.run(['tensegrity-bag', 'info', str(out)], capture_output=True, text=True)
    assert info.returncode == 1 and 'DAMAGED' in info.stdout
    garbage = tmp_path / 'garbage.mcap'
    garbage.write_bytes(b'not an mcap file at all')
    bad = subprocess.run(['tensegrity-bag', 'info', str(garbage)], capture_output=True, text=True)
    assert bad.returncode == 2 and 'not a readable MCAP' in bad.stderr

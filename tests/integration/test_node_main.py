"""run_node on both executors, as real processes: exit codes and cleanup."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

NODE = '''
import sys
from rclpy.node import Node
from tensegrity_tools.node_main import run_node
class Probe(Node):
    def __init__(self):
        super().__init__('probe')
        if sys.argv[1] == 'raise':
            self.create_timer(0.2, self.boom)
        print('up', flush=True)
    def boom(self):
        raise RuntimeError('boom')
    def destroy_node(self):
        print('destroy_node ran', flush=True)
        super().destroy_node()
sys.exit(run_node(Probe))
'''


@pytest.mark.parametrize('executor', ['events', 'single'])
def test_a_raising_callback_exits_1_and_a_signal_exits_0_both_after_cleanup(
    ros_domain, tmp_path, executor
):
    script = tmp_path / 'probe.py'
    script.write_text(NODE)
    env = {**os.environ, 'TENSEGRITY_EXECUTOR': executor}
    out = subprocess.run(
        [sys.executable, str(script), 'raise'], env=env, capture_output=True, text=True, timeout=30
    )
    assert out.returncode == 1 and 'destroy_node ran' in out.stdout, out.stderr[-2000:]
    assert 'a callback raised' in out.stderr
    proc = subprocess.Popen(
        [sys.executable, str(script), 'idle'], env=env, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == 'up'
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    rest, _ = proc.communicate(timeout=10)
    assert proc.returncode == 0 and 'destroy_node ran' in rest


def test_node_help_bad_ros_arguments_and_a_missing_file_are_one_line_each(ros_domain, tmp_path):
    """`plant --ros-args --help` (rcl's UnknownROSArgsError traceback before): the usage
    with every parameter, exit 0; an unknown ROS argument, exit 2 in one line; a
    structure_file that does not exist (FileNotFoundError traceback before), exit 2."""
    from tensegrity_pneumatics.nodes.plant_node import PARAMETERS

    def run(*argv):
        return subprocess.run(list(argv), capture_output=True, text=True, timeout=60)

    out = run('plant', '--ros-args', '--help')
    assert out.returncode == 0 and out.stdout.startswith('usage: plant')
    assert all(f'  {name} (default' in out.stdout for name in PARAMETERS)
    bad = run('plant', '--ros-args', '--bogus')
    assert bad.returncode == 2 and 'unknown ROS arguments' in bad.stderr
    assert 'Traceback' not in bad.stderr + bad.stdout
    missing = run('plant', '--ros-args', '-p', f'structure_file:={tmp_path}/none.yaml')
    text = missing.stdout + missing.stderr
    assert missing.returncode == 2 and 'refusing to start' in text and 'none.yaml' in text
    assert 'Traceback' not in text and 'FATAL' not in text

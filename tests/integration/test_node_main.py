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


def test_a_structure_the_valve_path_cannot_use_is_refused_in_one_line(ros_domain, tmp_path, repo):
    """The controller and the force lookup given a structure they cannot run: neither
    starts (exit 2, one line, no traceback), so no command is ever sent and the DAQ or
    plant holds every valve on its command watchdog
    (test_daq_node.py, test_plant_node.py: a dead controller)."""
    import yaml

    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure

    data = Structure.load(resolve_structure('prism3_muscles.yaml')).to_dict()
    data['control'] = {'coordinates': ['rz']}  # equal contraction twists it: no prestress
    twist = tmp_path / 'twist_only.yaml'
    twist.write_text(yaml.safe_dump(data))

    def refused(*argv, why):
        out = subprocess.run(list(argv), capture_output=True, text=True, timeout=60)
        text = out.stdout + out.stderr
        assert out.returncode == 2 and 'refusing to start' in text and why in text, text
        assert 'Traceback' not in text and 'FATAL' not in text

    refused('controller', '--ros-args', '-p', f'structure_file:={tmp_path}/none.yaml',
            why='none.yaml')  # fmt: skip
    refused('controller', '--ros-args', '-p', f'structure_file:={twist}',
            why='no force is left to hold the prestress')  # fmt: skip
    refused('force_lookup', '--ros-args', '--params-file', f'{repo}/config/force_lookup.yaml',
            '-p', 'structure_file:=prism3_muscles.yaml',
            '-p', 'zero_lengths:=[0.25, 0.25, 0.25, 0.25]',
            why='zero_lengths has 4 entries for 3 muscles')  # fmt: skip


STUCK = '''
import sys
import threading
from rclpy.node import Node
from tensegrity_tools.node_main import run_node
STUCK = threading.Lock()
STUCK.acquire()
class Stuck(Node):
    """Its main thread blocks for good: while built, or in a callback once running."""
    def __init__(self):
        super().__init__('stuck')
        print('up', flush=True)
        if sys.argv[1] == 'building':
            STUCK.acquire()
        self.create_timer(0.05, STUCK.acquire)
sys.exit(run_node(Stuck))
'''


@pytest.mark.parametrize(('phase', 'code', 'within'), [('building', 0, 0.5), ('running', 1, 2.0)])
def test_a_node_blocked_in_its_main_thread_still_stops_within_the_bound(
    ros_domain, tmp_path, phase, code, within
):
    """The stop guard (node_signals): a main thread that never returns to the spin loop
    cannot run the signal handler; the guard thread, woken by the signal itself, ends a
    node being built at once (exit 0: nothing of it ran) and a running one after
    STOP_DEADLINE_S (exit 1, with an error line: its cleanup could not run)."""
    from tensegrity_tools.node_signals import STOP_DEADLINE_S

    script = tmp_path / 'stuck.py'
    script.write_text(STUCK)
    proc = subprocess.Popen(
        [sys.executable, str(script), phase],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == 'up'
        time.sleep(0.3)  # running: the timer's callback has blocked by now
        start = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=10)
        took = time.monotonic() - start
    finally:
        proc.kill()
        _, err = proc.communicate(timeout=10)
    assert proc.returncode == code, err[-2000:]
    assert took < within
    if phase == 'running':
        assert took >= STOP_DEADLINE_S  # the node's own stop was given its time
        assert f'still running {STOP_DEADLINE_S} s after the stop signal' in err
    assert 'Traceback' not in err

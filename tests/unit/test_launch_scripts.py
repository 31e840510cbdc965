"""The launch scripts' graphs, as --list prints them (nothing is started)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _list(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ['bash', str(REPO / 'scripts' / 'launch_rig.sh'), *args, '--list'],
        capture_output=True,
        text=True,
        timeout=30,
    )


def _nodes(out: str) -> list[str]:
    return [line.split()[0] for line in out.splitlines() if not line.startswith('#')]


def test_the_rig_graph_on_one_pc_stays_on_this_host():
    out = _list()
    assert out.returncode == 0, out.stderr
    assert _nodes(out.stdout) == ['daq', 'force_lookup', 'controller', 'formfind_service']
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in out.stdout


@pytest.mark.parametrize(
    'host, nodes',
    [('daq', ['daq']), ('control', ['force_lookup', 'controller', 'formfind_service'])],
)
def test_the_rig_graph_split_across_two_pcs(host, nodes):
    out = _list('--host', host, '--peer', '192.168.1.20')
    assert out.returncode == 0, out.stderr
    assert _nodes(out.stdout) == nodes
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET ROS_STATIC_PEERS=192.168.1.20' in out.stdout
    assert all('--params-file' in line for line in out.stdout.splitlines()[:-1])


def test_an_unknown_host_role_is_refused():
    out = _list('--host', 'laptop')
    assert out.returncode == 2 and 'daq or control' in out.stderr


def test_the_1khz_graph_is_the_one_hop_mode():
    out = subprocess.run(
        ['bash', str(REPO / 'scripts' / 'launch_graph.sh'), 'config/graphs/sim_1khz.graph']
        + ['--list'],
        capture_output=True,
        text=True,
        timeout=30,
        cwd=REPO,
    )
    assert out.returncode == 0, out.stderr
    assert _nodes(out.stdout) == ['plant', 'controller', 'formfind_service']
    lines = dict(line.split(' ', 1) for line in out.stdout.splitlines() if line[0] != '#')
    assert lines['plant'].endswith('-p sample_rate:=1000.0')
    for arg in ('force_lookup:=true', 'state_every:=10', 'sample_period:=0.001'):
        assert f'-p {arg}' in lines['controller']


def test_the_sim_graph_serves_the_kinematics_the_readme_shows():
    out = subprocess.run(
        ['bash', str(REPO / 'scripts' / 'launch_sim.sh'), '--list'],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 0, out.stderr
    assert 'kinematics' in _nodes(out.stdout)


@pytest.mark.parametrize(
    'script',
    ['demo.sh', 'launch_sim.sh', 'launch_rig.sh', 'launch_graph.sh', 'setup.sh', 'test.sh'],
)
def test_every_script_answers_help_with_its_usage(script):
    out = subprocess.run(
        ['bash', str(REPO / 'scripts' / script), '--help'],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 0 and out.stdout.strip(), out.stderr
    assert 'unknown option' not in out.stdout + out.stderr


def test_a_structure_goes_to_every_node_that_takes_one():
    out = subprocess.run(
        ['bash', str(REPO / 'scripts' / 'launch_sim.sh'), '--structure', 'prism3_muscles.yaml']
        + ['--list'],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 0, out.stderr
    lines = dict(line.split(' ', 1) for line in out.stdout.splitlines() if line[0] != '#')
    for node in ('plant', 'force_lookup', 'controller', 'kinematics'):
        assert lines[node].endswith('-p structure_file:=prism3_muscles.yaml'), lines[node]
    assert 'structure_file' not in lines['formfind_service']  # it takes its structure per request

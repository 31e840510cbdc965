"""One SIGINT or SIGTERM stops every node within 2 s, exit code 0, no FATAL line and no
traceback in its log: 30 signals per node (300 in all) at random moments, as real processes.

The moments cover a node's start-up (its modules still loading, or it still building: the
plant form-finds its rig), steady running, a lockstep ``/clock`` flood (a background
lockstep graph on the same domain; half the nodes run on its clock) and the shutdown of
its peers (every batch's nodes are signalled at random moments within the same seconds,
and the background graph itself is stopped and restarted halfway). Each trial's phase is
'running' if the node was in the ROS graph (or had logged a line) when signalled, else
'start-up'.
"""

from __future__ import annotations

import random
import signal
import subprocess
import time

import pytest

#: A node must be gone this long after its signal [s].
STOP_WITHIN_S = 2.0
TRIALS_PER_NODE = 30
#: The trials are signalled within this long of the start [s] (start-up: loading or
#: building, or running if the node is up by then) or of the node's being up (running).
SIGNAL_WINDOW_S = 1.5
#: Early in the start-up [s]: sooner than any node executable is up (importing a node
#: module and rclpy.init take 0.18 s here with every file cached).
EARLY_S = 0.15

NS = '/stress'


def _nodes(repo, tmp_path) -> dict[str, list[str]]:
    common = ['--ros-args', '-r', f'__ns:={NS}']
    sim = ['-p', 'use_sim_time:=true']
    return {
        'plant': ['plant', *common, '-p', 'structure_file:=rig.yaml'],
        'force_lookup': ['force_lookup', *common, *sim],
        'controller': [
            'controller',
            *common,
            '--params-file',
            f'{repo}/config/controller.yaml',
            *sim,
        ],
        'demand_generator': ['demand_generator', *common, *sim],
        'formfind_service': ['formfind_service', *common],
        'kinematics': ['kinematics', *common, *sim],
        'twin': ['twin', *common, *sim],
        'shape': ['shape', *common, *sim],
        'view': ['view', *common, '-p', 'foxglove_port:=0', *sim],
        'daq': [
            'daq',
            *common,
            '-p',
            'backend:=fake',
            '-p',
            f'calibration_file:={repo}/config/daq_calibration.yaml',
        ],
    }


def test_every_node_executable_is_in_the_clean_stop_trials(repo, tmp_path):
    """A new node cannot escape the trials: every console script that runs a node (the
    ``<pkg>.nodes:<name>_main`` entry points) is among them."""
    from importlib.metadata import entry_points

    executables = {
        ep.name
        for ep in entry_points(group='console_scripts')
        if ep.value.startswith('tensegrity_') and '.nodes:' in ep.value
    }
    assert executables == set(_nodes(repo, tmp_path))


def _background(graph, repo):
    """A lockstep graph in its own namespace: its plant floods /clock as fast as the
    controller answers."""
    common = ['--ros-args', '-r', '__ns:=/flood']
    sim = ['-p', 'use_sim_time:=true']
    return [
        graph.launch(['force_lookup', *common, *sim], name='bg_force_lookup'),
        graph.launch(
            ['controller', *common, '--params-file', f'{repo}/config/controller.yaml', *sim],
            name='bg_controller',
        ),
        graph.launch(
            ['plant', *common, '-p', 'mode:=lockstep', '-p', 'start_subscribers:=2'],
            name='bg_plant',
        ),
    ]


#: A batch that has not ended after this long is a hang [s].
BATCH_TIMEOUT_S = 90.0


def _in_graph(ros) -> set[str]:
    """The names of this test's nodes that the ROS graph shows."""
    ros.spin(0.0)
    return {name for name, ns in ros.node.get_node_names_and_namespaces() if ns == NS}


def _moment(rng) -> tuple[bool, float, int]:
    """When to signal a node: (once it runs, seconds after the start or after it is up,
    the signal). A third of the trials early in the start-up (within EARLY_S, before any
    node can be up: Python and rclpy alone take longer), a third anywhere in the first
    SIGNAL_WINDOW_S (start-up or running, as it comes), a third while running; so every
    node meets both phases whatever its start-up time."""
    sig = rng.choice([signal.SIGINT, signal.SIGTERM])
    kind = rng.randrange(3)
    if kind == 0:
        return False, rng.uniform(0.0, EARLY_S), sig
    return kind == 2, rng.uniform(0.0, SIGNAL_WINDOW_S), sig


def _trial_batch(ros, graph, nodes, rng, batch) -> list[dict]:
    """Start one of each node, signal each once at a random moment, time its exit."""
    procs = {name: graph.launch(argv, name=f'{name}_{batch}') for name, argv in nodes.items()}
    start = time.monotonic()
    plan = {name: _moment(rng) for name in procs}
    up: dict[str, float] = {}
    results, sent = {}, {}
    steady = float('inf')  # when every node of the batch is up (or already signalled)
    while len(results) < len(procs):
        assert time.monotonic() - start < BATCH_TIMEOUT_S, f'batch {batch} hung: {sent}, {up}'
        visible = _in_graph(ros)
        for name, proc in procs.items():
            if name not in up and (name in visible or proc.log().strip()):
                up[name] = time.monotonic()
        if steady == float('inf') and all(n in up or n in sent for n in procs):
            steady = time.monotonic()
        for name, proc in procs.items():
            if name in results:
                continue
            running, delay, sig = plan[name]
            # running: once the batch runs steadily (its start-up storm over), not while
            # its peers still load
            due = (max(steady, up.get(name, float('inf'))) if running else start) + delay
            if name not in sent and time.monotonic() >= due:
                phase = 'running' if name in up else 'start-up'
                sent[name] = (time.monotonic(), phase)
                proc.send_signal(sig)
            if proc.popen.poll() is not None:
                signalled, phase = sent.get(name, (None, 'before its signal'))
                took = None if signalled is None else time.monotonic() - signalled
                results[name] = _verdict(name, proc, sig, phase, took)
            elif name in sent and time.monotonic() - sent[name][0] > STOP_WITHIN_S:
                results[name] = _verdict(name, proc, sig, sent[name][1], None, hung=True)
                proc.stop(signal.SIGKILL, 1.0)
        time.sleep(0.005)
    return list(results.values())


def _verdict(name, proc, sig, phase, took, hung=False) -> dict:
    log = proc.log()
    return {
        'node': name,
        'signal': signal.Signals(sig).name,
        'phase': phase,
        'seconds': took,
        'code': None if hung else proc.popen.returncode,
        'ok': (
            not hung
            and took is not None
            and took <= STOP_WITHIN_S
            and proc.popen.returncode == 0
            and 'FATAL' not in log
            and 'Traceback' not in log
        ),
        'log': log[-600:],
    }


@pytest.mark.slow
def test_every_node_stops_cleanly_on_one_signal_at_any_moment(ros, graph, repo, tmp_path):
    nodes = _nodes(repo, tmp_path)
    rng = random.Random(20261217)
    background = _background(graph, repo)
    results = []
    # Half the nodes a batch, in turn: a batch of every node (10, beside the background
    # graph's 3) on 2 cores made a cleanup pass its deadline under load alone, once in 400 trials.
    names = sorted(nodes)
    halves = [{n: nodes[n] for n in names[0::2]}, {n: nodes[n] for n in names[1::2]}]
    for batch in range(2 * TRIALS_PER_NODE):
        if batch == TRIALS_PER_NODE:  # the peers' shutdown, mid-run: and back
            for p in background:
                p.stop(signal.SIGINT)
            background = _background(graph, repo)
        results += _trial_batch(ros, graph, halves[batch % 2], rng, batch)
    for p in background:
        assert p.stop(signal.SIGINT) == 0, p.log()[-2000:]
    bad = [r for r in results if not r['ok']]
    phases = {}
    for r in results:
        phases[r['phase']] = phases.get(r['phase'], 0) + 1
    slowest = max((r['seconds'] or 0.0) for r in results)
    summary = (
        f'{len(results)} trials, {len(bad)} bad, phases {phases}, slowest stop {slowest:.2f} s'
    )
    print(summary)
    assert not bad, (
        summary
        + '\n'
        + '\n\n'.join(
            f'{r["node"]} {r["signal"]} at {r["phase"]}: code {r["code"]}, {r["seconds"]} s\n'
            f'{r["log"]}'
            for r in bad[:5]
        )
    )
    assert len(results) == TRIALS_PER_NODE * len(nodes)
    # Both phases met, for every node (a test that only ever signalled idle nodes, or
    # only loading ones, would check half the claim).
    for name in nodes:
        mine = {r['phase'] for r in results if r['node'] == name}
        assert {'start-up', 'running'} <= mine, (name, mine)


def test_a_launched_graph_stops_within_its_bound_and_leaves_nothing(repo, tmp_path, ros_domain):
    """scripts/launch_sim.sh, SIGTERMed once it is up: every node gone, no warning of a
    SIGKILL, no FATAL line in any node's log."""
    run = tmp_path / 'run'
    launch = subprocess.Popen(
        ['bash', str(repo / 'scripts' / 'launch_sim.sh'), '--run-dir', str(run)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not (run / '.run-dir').exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(6.0)  # every node up and running
        launch.send_signal(signal.SIGTERM)
        out, _ = launch.communicate(timeout=20)
    finally:
        if launch.poll() is None:
            launch.kill()
    assert launch.returncode == 0, out
    assert 'SIGKILL' not in out, out
    from tensegrity_tools.processes import group_members

    assert not group_members(launch.pid)
    logs = list(run.glob('*.log'))
    assert len(logs) == 5
    for log in logs:
        text = log.read_text()
        assert 'FATAL' not in text and 'Traceback' not in text, (log.name, text[-1500:])

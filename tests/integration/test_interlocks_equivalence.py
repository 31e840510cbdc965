"""The simulated rig applies the real rig's interlocks: the same command sequence through the
DAQ node (fake board) and the plant node gives the same valve outputs, rule by rule.

Both nodes run as their own processes, side by side in two namespaces, with the same
interlock parameters: a pressure limit below every muscle's pressure (so a supply command
is refused as over-pressure on both), the valves' 50 ms dwell, then the watchdog (the
commands stop) and two commanders. A scripted commander in the test answers every sample
of each node with the script's next command; each node's ``valve/state`` says what it
applied for which command (its ``command_stamp``), and the two are compared by script step.
"""

from __future__ import annotations

import json

from tensegrity_msgs.msg import MuscleSensors, ValveCommand, ValveState

INTERLOCKS = [
    '-p', 'pressure_limit:=10000.0',  # 0.1 bar: below every muscle on both
    '-p', 'min_valve_dwell:=0.05',
    '-p', 'watchdog_timeout:=0.05',
]  # fmt: skip
OVER_PRESSURE = [1, -1, 0, 1]  # two supplies (refused), one discharge (applied)
DISCHARGE_1 = [0, -1, 0, 0]
HOLD = [0, 0, 0, 0]
#: The script, one command per answered sample: 10 samples over the limit, closed 2, the
#: discharge again 20-30 ms after it closed (held back by the 50 ms dwell), closed 4, and
#: the discharge once more, 80 ms after the close (let through).
SCRIPT = [OVER_PRESSURE] * 10 + [HOLD] * 2 + [DISCHARGE_1] * 2 + [HOLD] * 4 + [DISCHARGE_1] * 6
#: Steps compared (each with at least 20 ms of margin to the dwell's 50 ms edges).
EXPECTED = {
    **{k: ((0, -1, 0, 0), {'over-pressure'}) for k in range(10)},
    10: ((0, 0, 0, 0), set()),
    12: ((0, 0, 0, 0), {'dwell'}),
    13: ((0, 0, 0, 0), {'dwell'}),
    **{k: ((0, -1, 0, 0), set()) for k in range(19, 24)},
}


class ScriptedCommander:
    """Answers each sample of one node with the script's next command; records what the
    node applied, per script step."""

    def __init__(self, ros, ns: str):
        self.ros, self.ns = ros, ns
        self.script: list[list[int]] = []
        self.step_of: dict[int, int] = {}  # command stamp [ns] -> script step
        self.applied: dict[int, tuple[tuple[int, ...], set[str]]] = {}
        self.states: list[ValveState] = []
        self.samples = 0
        node = ros.node
        self.pub = node.create_publisher(ValveCommand, f'{ns}/valve/command', 100)
        self.subs = [
            node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', self.on_sample, 100),
            node.create_subscription(ValveState, f'{ns}/valve/state', self.on_state, 100),
        ]

    def on_sample(self, msg: MuscleSensors) -> None:
        self.samples += 1
        if not self.script:
            return
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        self.step_of[stamp] = len(self.step_of)
        command = ValveCommand(command=self.script.pop(0))
        command.header.stamp = msg.header.stamp
        self.pub.publish(command)

    def on_state(self, msg: ValveState) -> None:
        self.states.append(msg)
        stamp = msg.command_stamp.sec * 10**9 + msg.command_stamp.nanosec
        step = self.step_of.get(stamp)
        if step is not None and step not in self.applied:  # the first application of it
            self.applied[step] = (tuple(int(u) for u in msg.applied), set(msg.overrides))

    def last(self) -> tuple[tuple[int, ...], set[str]]:
        msg = self.states[-1]
        return tuple(int(u) for u in msg.applied), set(msg.overrides)


def test_the_plant_applies_the_daqs_interlocks_rule_by_rule(ros, graph, tmp_path, repo):
    state = tmp_path / 'state.json'
    state.write_text(json.dumps({'voltages': [2.0] * 4 + [5.0] * 4}))  # 2 bar, mid-stroke
    graph.launch(
        ['daq', '--ros-args', '-r', '__ns:=/eq_daq', '-p', 'backend:=fake',
         '-p', f'calibration_file:={repo}/config/daq_calibration.yaml',
         '-p', f'fake_state_file:={state}', *INTERLOCKS],
        name='daq',
    )  # fmt: skip
    graph.launch(
        ['plant', '--ros-args', '-r', '__ns:=/eq_plant', '-p', 'structure_file:=rig.yaml',
         *INTERLOCKS],
        name='plant',
    )  # fmt: skip
    nodes = {name: ScriptedCommander(ros, f'/eq_{name}') for name in ('daq', 'plant')}
    for c in nodes.values():
        ros.wait(lambda c=c: c.samples > 20, 60, f'samples from {c.ns}')
        ros.wait(lambda c=c: c.pub.get_subscription_count() > 0, 10, f'{c.ns} subscribing')
    ros.spin_for(1.0)  # each end of DDS matches on its own: let the commands' path settle
    for c in nodes.values():
        c.script = [list(u) for u in SCRIPT]
    ros.wait(
        lambda: all(len(c.applied) >= len(SCRIPT) for c in nodes.values()),
        10,
        'both nodes to apply the script',
    )

    for step, (applied, reasons) in EXPECTED.items():
        got = {name: c.applied.get(step) for name, c in nodes.items()}
        assert got['daq'] == got['plant'] == (applied, reasons), f'step {step}: {got}'

    # The commands stop: both watchdogs hold every valve.
    ros.spin_for(0.3)
    for name, c in nodes.items():
        assert c.last() == ((0, 0, 0, 0), {'watchdog'}), name

    # A second commander: both hold every valve, for a conflict.
    second = {name: ros.node.create_publisher(ValveCommand, f'{c.ns}/valve/command', 10)
              for name, c in nodes.items()}  # fmt: skip
    for c in nodes.values():
        c.script = [list(DISCHARGE_1)] * 1000

    def conflict(c):
        return c.states and c.last() == ((0, 0, 0, 0), {'conflict'})

    ros.wait(lambda: all(conflict(c) for c in nodes.values()), 10, 'both to see two commanders')
    since = {name: len(c.states) for name, c in nodes.items()}
    ros.spin_for(0.3)  # the commands go on: every sample holds, for the conflict
    for name, c in nodes.items():
        later = c.states[since[name] :]
        assert len(later) >= 10, name
        assert all(not any(m.applied) and list(m.overrides) == ['conflict'] for m in later), name
    for name, pub in second.items():
        ros.node.destroy_publisher(pub)

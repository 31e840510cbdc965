"""The demand generator node on the simulated clock."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock

from tensegrity_msgs.msg import Demand


def _stamp_ns(msg: Demand) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def test_a_repeated_clock_sends_that_times_demands_again(ros, graph):
    """A lockstep plant republishes /clock while it waits for an answer: the demands from
    that time on go out again, for a controller that matched after they were first sent
    (the demo once waited forever on "no demand yet")."""
    ns = '/demand_repeat'
    graph.launch(
        ['demand_generator', '--ros-args', '-r', f'__ns:={ns}']
        + ['-p', 'use_sim_time:=true', '-p', 'lead:=0.1', '-p', 'rate:=50.0'],
        name='demand_repeat',
    )
    clock = ros.node.create_publisher(Clock, '/clock', 10)
    probe: list[Demand] = []
    early = ros.node.create_subscription(Demand, f'{ns}/demand', probe.append, 100)
    ros.wait(lambda: early.get_publisher_count() > 0, 30, 'the demand generator')
    ros.node.destroy_subscription(early)  # gone: what is sent now is lost to this process
    ros.wait(lambda: clock.get_subscription_count() > 0, 30, 'its /clock subscription')
    ros.spin_for(0.5)
    clock.publish(Clock())  # time 0: the demands for 0 ... 0.1 s go to nobody
    ros.spin_for(0.5)
    demands: list[Demand] = []
    late = ros.node.create_subscription(Demand, f'{ns}/demand', demands.append, 100)
    ros.wait(lambda: late.get_publisher_count() > 0, 30, 'the late subscriber matched')
    ros.spin_for(0.5)
    assert demands == []  # volatile: nothing of what was sent before
    clock.publish(Clock())  # time 0 again
    ros.wait(lambda: len(demands) >= 6, 10, "time 0's demands again")
    assert [_stamp_ns(d) for d in demands[:6]] == [k * 20_000_000 for k in range(6)]
    n = len(demands)
    clock.publish(Clock(clock=Time(sec=0, nanosec=20_000_000)))
    ros.wait(lambda: len(demands) > n, 10, 'the next tick')
    ros.spin_for(0.3)
    assert [_stamp_ns(d) for d in demands[n:]] == [120_000_000]  # a new time: only what is new


def test_the_demand_has_as_many_coordinates_as_the_structures_controller(ros, graph):
    """With structure_file, the default square on the first DOF and the rest held at 0,
    for a prism whose controller holds its own coordinates (not the rig's three): the
    defaults' constant-0 waves past them are dropped."""
    from tensegrity_control.analysis.kinematic_transforms import controller_names

    ns = '/demand_prism'
    d = len(controller_names('prism3_muscles.yaml'))
    assert d != 3
    graph.launch(
        ['demand_generator', '--ros-args', '-r', f'__ns:={ns}']
        + ['-p', 'structure_file:=prism3_muscles.yaml', '-p', 'delays:=[0.0, 3.0, 3.0]'],
        name='demand_prism',
    )
    demands: list[Demand] = []
    ros.node.create_subscription(Demand, f'{ns}/demand', demands.append, 100)
    ros.wait(lambda: len(demands) >= 5, 30, 'demands')
    assert all(len(m.position) == d for m in demands)
    assert {m.position[0] for m in demands} <= {0.01, -0.01}  # a square from t = 0
    assert all(list(m.position[1:]) == [0.0] * (d - 1) for m in demands)
    assert list(demands[-1].force) == [200.0]


def test_more_waves_than_the_controller_has_coordinates_is_one_line(ros_domain):
    import subprocess

    out = subprocess.run(
        ['demand_generator', '--ros-args', '-p', 'structure_file:=prism3_muscles.yaml',
         '-p', 'kinds:=[square, constant, sine]', '-p', 'amplitudes:=[0.01, 0.0, 0.002]',
         '-p', 'periods:=[3.0, 3.0, 3.0]', '-p', 'offsets:=[0.0, 0.0, 0.0]',
         '-p', 'delays:=[3.0, 3.0, 3.0]'],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    text = out.stdout + out.stderr
    assert out.returncode == 2 and 'refusing to start' in text, text
    assert '3 waves for a controller of 2 position coordinates' in text
    assert 'Traceback' not in text and 'FATAL' not in text

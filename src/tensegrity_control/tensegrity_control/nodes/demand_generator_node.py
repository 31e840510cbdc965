"""``demand_generator``: publishes ``demand`` (Demand) from per-DOF waveforms.

Parameters (SI): ``kinds`` (constant | step | square | sine | ramp), ``amplitudes`` [m],
``periods`` [s], ``offsets`` [m], ``delays`` [s] (one entry each for the first DOFs; the
DOFs after them hold 0), ``force`` [N] (virtual force demands; one entry: the mean force),
``rate`` [Hz] (50), ``lead`` [s] (0). The number of DOFs is the controller's:
``structure_file`` (the coordinates of that structure's controller, as the controller's own
``structure_file`` derives them), else ``num_dofs``, else as many as ``kinds`` has; waves
past it must be a constant 0 (the defaults' last two), and are dropped. With
``plan_file`` (a plan of ``tensegrity-plan``) it plays the plan instead: the plan's start
demand for ``plan_delay`` [s], then its rows at the plan's own sample rate (``rate`` is
then the plan's), then its last row.

Time is the simulated time itself with ``use_sim_time`` (a lockstep run starts at 0), else
the time since the node started. The waveform is sampled on a grid of ``1 / rate``: each
message holds the value at its grid time ``g`` and, with a lead, is stamped ``g``, sent
``lead`` ahead
(every grid point up to now + lead is sent, in order, none skipped; with ``use_sim_time``
at every ``/clock`` tick, else on a timer at ``rate``). The controller applies
a demand stamped ahead of its newest sample from the first sample at or after the stamp,
so with a lead of a few samples (0.1 s in lockstep) a square wave changes at the same
sample in every run, whatever the message timing. Without a lead (the default) messages
are unstamped and apply at the next sample: on two hosts whose clocks differ, a stamp
from this host's clock would mean nothing to the sampling host's. A ``/clock`` time seen
again (a lockstep plant waiting for the answer to its sample republishes it) sends the
demands from that time on again: one sent before the controller had matched is not lost.
"""

from __future__ import annotations

from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from tensegrity_control.demand.demand_signal import DemandSignal, dof_waves
from tensegrity_control.demand.plan_signal import PlanSignal
from tensegrity_msgs.msg import Demand
from tensegrity_tools.fields import time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'kinds': ParameterSpec(
        ['square', 'constant', 'constant'],
        'waveform per DOF: constant | step | square | sine | ramp (DOFs past the list hold '
        "0; constant-0 entries past the controller's DOFs are dropped)",
        read_only=True,
    ),
    'amplitudes': ParameterSpec([0.01, 0.0, 0.0], 'amplitude per DOF', 'm', read_only=True),
    'periods': ParameterSpec([3.0, 3.0, 3.0], 'period per DOF', 's', read_only=True),
    'offsets': ParameterSpec([0.0, 0.0, 0.0], 'offset per DOF', 'm', read_only=True),
    'delays': ParameterSpec([3.0, 3.0, 3.0], "start of each DOF's wave", 's', read_only=True),
    'structure_file': ParameterSpec(
        '',
        "the controller's structure (a path or a packaged name): as many DOFs as its "
        "controller has; '' = num_dofs",
        read_only=True,
    ),
    'num_dofs': ParameterSpec(
        0,
        "number of position DOFs d without structure_file (the controller's num_dofs); "
        '0 = as many as kinds has',
        '',
        (0, 63),
        read_only=True,
    ),
    'force': ParameterSpec([200.0], 'virtual force demands', 'N', read_only=True),
    'plan_file': ParameterSpec(
        '',
        "a plan file (tensegrity-plan) to play instead of the waves: its start demand "
        "until plan_delay, then its rows at its own sample rate, then its last; '' = waves",
        read_only=True,
    ),
    'plan_delay': ParameterSpec(
        3.0,
        "the plan's start demand held this long before its first row",
        's',
        (0.0, 3600.0),
        read_only=True,
    ),
    'rate': ParameterSpec(50.0, 'publishing rate', 'Hz', (0.1, 10000.0), read_only=True),
    'lead': ParameterSpec(
        0.0,
        'send each value this far ahead of its time (stamped with it)',
        's',
        (0.0, 0.5),
        read_only=True,
    ),
}

#: The most grid points sent at once after a stall (older ones are skipped).
MAX_CATCH_UP = 100


class DemandGeneratorNode(Node):
    """Publishes a demand computed from per-DOF waveforms."""

    def __init__(self):
        super().__init__('demand_generator')
        v = declare_parameters(self, PARAMETERS)
        kinds, amps, periods, offsets, delays, force, rate = (
            v['kinds'],
            v['amplitudes'],
            v['periods'],
            v['offsets'],
            v['delays'],
            v['force'],
            v['rate'],
        )
        if not rate > 0:
            raise ValueError('rate must be > 0')
        dofs = self._dofs(v['structure_file'], v['num_dofs'])
        if v['plan_file']:
            self.signal = self._plan(v['plan_file'], v['plan_delay'], dofs)
            rate = 1.0 / self.signal.sample_period  # the plan's own rows, none skipped
        else:
            self.signal = DemandSignal(
                dof_waves(dofs or len(kinds), kinds, amps, periods, offsets, delays),
                tuple(force),
            )
        self.publisher = self.create_publisher(Demand, 'demand', 10)
        self.period_ns = int(round(1e9 / rate))
        self.lead_ns = int(round(v['lead'] * 1e9))
        self.sim_time = self.get_parameter('use_sim_time').value
        self.origin: int | None = None
        self.next_grid: int | None = None  # the next grid time to send [ns from origin]
        self.last_clock: int | None = None  # the last /clock time seen [ns]
        if self.sim_time:  # every /clock tick, at once: the lead is kept to the sample
            self.create_subscription(Clock, '/clock', self.clock_callback, 100)
        else:
            self.create_timer(1.0 / rate, self.timer_callback)

    @staticmethod
    def _dofs(structure_file: str, num_dofs: int) -> int:
        """The controller's position DOFs: its structure's (``structure_file``), else
        ``num_dofs`` (0: as many as the waves).
        """
        if not structure_file:
            return num_dofs
        from tensegrity_control.analysis.kinematic_transforms import controller_names

        return len(controller_names(structure_file))

    @staticmethod
    def _plan(path: str, delay: float, dofs: int) -> PlanSignal:
        """The plan file's signal (ValueError: a file that is not a plan, or one for a
        controller of another number of coordinates than ``dofs``, if known).
        """
        from tensegrity_control.planning.plan_file import read_plan

        try:
            plan = read_plan(path)
        except OSError as exc:
            raise ValueError(f'plan_file {path}: {exc}') from None
        if dofs and plan.position.shape[1] != dofs:
            raise ValueError(
                f'plan_file {path} is for {plan.position.shape[1]} coordinates '
                f'({", ".join(plan.names)}); the controller has {dofs}'
            )
        return plan.signal(delay)

    def clock_callback(self, msg: Clock) -> None:
        now = time_ns(msg.clock)
        if now == self.last_clock and self.origin is not None:
            # The same time again: a lockstep plant waits for the answer to its sample, and
            # the demand that answer waits for may have gone to a controller not yet
            # matched (DDS discovery can take seconds under load). Send from now again.
            self.next_grid = (now - self.origin) // self.period_ns * self.period_ns
        self.last_clock = now
        self.send_up_to(now)

    def timer_callback(self) -> None:
        self.send_up_to(self.get_clock().now().nanoseconds)

    def send_up_to(self, now: int) -> None:
        """Send every grid point not sent yet up to ``now`` + lead [ns]."""
        if self.origin is None:
            self.origin = 0 if self.sim_time else now
        ahead = now - self.origin + self.lead_ns
        last = ahead // self.period_ns * self.period_ns
        if self.next_grid is None or last < self.next_grid - 2 * self.period_ns:
            # The first call, or the clock jumped back (a restart): from now, the lead
            # included, so that the sample at now has its demand. (From now + lead, the
            # samples before it were held for 'no demand yet', unless a repeated /clock
            # sent them: a run's start then depended on the message timing.)
            self.next_grid = (now - self.origin) // self.period_ns * self.period_ns
        first = max(self.next_grid, last - (MAX_CATCH_UP - 1) * self.period_ns)
        for grid in range(first, last + 1, self.period_ns):
            self._publish(grid)
        self.next_grid = max(self.next_grid, last + self.period_ns)

    def _publish(self, grid: int) -> None:
        """The demand at grid time ``grid`` [ns from the origin], stamped with that time."""
        position, force = self.signal.at(grid * 1e-9)
        msg = Demand(position=position, force=force)
        if self.lead_ns:  # sent ahead: applies from its own time
            msg.header.stamp = Time(nanoseconds=self.origin + grid).to_msg()
        # (no lead: unstamped, applied at the next sample whatever the hosts' clocks say)
        self.publisher.publish(msg)


def main(args=None) -> int:
    return run_node(DemandGeneratorNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())

"""The controller's supervision: which samples get a control step, and every hold (no ROS).

The controller node and the offline scenarios drive the same :class:`Supervisor`, so every
offline study runs the safety rules the rig runs. Its inputs are a demand, sensor samples
and the forces computed from them (each with the sensor sample's stamp, integer ns), and
the clock; each call returns the :class:`Command` to publish, if any. The maths of a step
is :func:`tensegrity_control.law.multi_axis.control_step` (thesis 4.5, Fig. 4.18).

All valves hold (a :class:`Command` with ``u = 0`` and a reason):

- before the first valid demand;
- when a sample's force does not arrive within ``stale_samples`` sample periods;
- when a sensor channel is faulty, a force is flagged invalid, or the feedback has the
  wrong size or NaN entries;
- when no sensor sample has arrived for ``stale_samples`` sample periods (stale feedback,
  which supersedes any other reason, so that it is always reported);
- when a sample is older than ``stale_samples`` periods when its step would run: by its
  stamp against the clock (:class:`~tensegrity_tools.feedback_age.FeedbackAge`, which
  needs no common clock with the sampling host) or against the newest stamp seen. A
  backlog released after a stall is answered with holds, never with commands;
- for the first sample after the stamps jumped backwards (a restarted plant, a looped
  replay): the pairing is reset and control resumes with the next sample;
- on shutdown.

Only the newest sample is answered: a pair that completes for a sample older than one
already answered gets no command at all.

Overload degrades to holds, not to a backlog: a node that finds samples queued behind the
one it is handling, while that one is older than the stale limit (:meth:`Supervisor.behind`),
answers every one but the newest with :meth:`Supervisor.supersede` (an all-hold, no
control step, no change of the hold state) and steps the newest, so that its
latency stays bounded on a machine too slow for the sample rate; the partner (sensors or
forces) of a superseded sample, arriving later, is ignored.

The usual sample (controlling, its sensors waiting when its forces come, nothing faulty,
nothing old; fields as a node gets them from rclpy) is answered by one compiled call
(:meth:`Supervisor._usual_step`) instead of the twenty-odd Python steps of the full
rules, with the same answer, statuses and log: on a node's path each step costs about ten
times more after the idle wait for the sample than back to back
(``bench/idle_cost.py``). Anything else goes through the full rules;
``tests/unit/test_supervisor_usual_step.py`` holds the two to the same answers.

Statuses ``control`` and ``demand`` (levels and counters of ``/diagnostics``) go to a
:class:`tensegrity_tools.status.StatusBoard`.
"""

from __future__ import annotations

import array
import bisect
import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Mapping, NamedTuple, Sequence

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.law.adaptive_dead_band import (
    AdaptiveDeadBands,
    AdaptiveSettings,
    BandChange,
)
from tensegrity_control.law.multi_axis import (
    ControllerConfig,
    ControlOutput,
    PreparedLaw,
    control_step,
    control_step_if_usual,
    prepare_law,
)
from tensegrity_control.law.sample_pairing import SamplePairer
from tensegrity_control.law.transforms import transforms_from_parameters
from tensegrity_pneumatics.force_estimation import FLAG_INVALID_INPUT
from tensegrity_tools.feedback_age import FeedbackAge
from tensegrity_tools.rig.limits import SAMPLE_PERIOD, STALE_SAMPLES, STATUS_OK
from tensegrity_tools.status import ERROR, OK, WARN, StatusBoard

__all__ = [
    'SensorSample',
    'ForceSample',
    'Command',
    'SupervisorSettings',
    'Supervisor',
    'settings_from_parameters',
    'STALE_REASON',
    'SUPERSEDED_REASON',
]

#: How a hold for stale feedback starts its reason (controller/state, /diagnostics).
STALE_REASON = 'feedback older than'
#: The reason of :meth:`Supervisor.supersede`'s holds.
SUPERSEDED_REASON = 'superseded: a newer sample was queued (the node fell behind)'
#: The smallest force demand accepted [N]: a pre-load that keeps every cable taut (at
#: zero the structure goes slack; the thesis's demands are 100-200 N).
FORCE_DEMAND_MIN = 20.0
#: The furthest ahead of the newest sample a demand may be scheduled [ns]; a stamp further
#: ahead means the clocks are apart, and the demand applies at once.
DEMAND_LEAD_MAX = 1_000_000_000

Log = Callable[[int, str], None]

#: The ``control`` status of a step, and of a step whose demand was clamped.
_STEP_STATUS = (OK, 'ok')
_CLAMPED_STATUS = (WARN, 'demand clamped to the muscle stroke')


# The three records are named tuples, not frozen dataclasses: one of each is built every
# sample, and a tuple is built in one call (a frozen dataclass sets its fields one by one).
class SensorSample(NamedTuple):
    """One sensor sample (the fields of tensegrity_msgs/MuscleSensors)."""

    stamp: int  # sample time [ns]
    displacement: Sequence[float]  # [m], a, contraction positive
    pressure: Sequence[float]  # gauge [Pa], a
    channel_status: Sequence[int]  # 2a (pressure channels, then displacement); 0 = ok


class ForceSample(NamedTuple):
    """The forces computed from one sensor sample (tensegrity_msgs/MuscleForces)."""

    stamp: int  # the sensor sample's stamp [ns]
    force: Sequence[float]  # tension [N], a
    flag: Sequence[int]  # per muscle; FLAG_INVALID_INPUT set = no force


class Command(NamedTuple):
    """What to publish: a valve command and the controller's state for one sample."""

    stamp: int | None  # the sensor sample answered [ns] (None: none seen yet)
    u: np.ndarray  # int8 per muscle: +1 supply, -1 discharge, 0 hold
    output: ControlOutput | None  # every signal of the step; None when holding
    hold_reason: str  # empty when not holding

    @property
    def holding(self) -> bool:
        """True when every valve is held (no control step)."""
        return self.output is None


@dataclass(frozen=True)
class SupervisorSettings:
    """The controller's settings: the control law's and the supervision's.

    Parameters
    ----------
    config : ControllerConfig
        Transforms, dead bands and limits of the control step.
    sample_period : float
        Sensor sample period [s].
    stale_samples : int
        Hold when the feedback is older than this many sample periods.
    default_force_demand : float
        Force demand [N] used when a demand has no force entries.
    demand_coverage : bool
        Answer a sample only once a demand stamped at or after it has arrived (a lockstep
        graph whose demand generator sends ahead, ``lead``): the graph then waits for the
        demand, and every run applies each demand at the same sample.
    adaptive : AdaptiveSettings or None
        Adapt the dead bands (:mod:`tensegrity_control.law.adaptive_dead_band`), starting
        from the config's ``position_tolerance`` and ``force_tolerance``; None (default):
        the bands stay the config's.
    """

    config: ControllerConfig = field(default_factory=ControllerConfig)
    sample_period: float = SAMPLE_PERIOD
    stale_samples: int = STALE_SAMPLES
    default_force_demand: float = 200.0
    demand_coverage: bool = False
    adaptive: AdaptiveSettings | None = None

    def __post_init__(self):
        if not (np.isfinite(self.sample_period) and self.sample_period > 0):
            raise ValueError(f'sample_period must be finite and > 0, got {self.sample_period!r}')
        if int(self.stale_samples) < 1:
            raise ValueError(f'stale_samples must be >= 1, got {self.stale_samples!r}')
        if not np.isfinite(self.default_force_demand):
            raise ValueError('default_force_demand must be finite')

    @cached_property
    def stale_ns(self) -> int:
        """The stale limit [ns] (computed once: it is asked several times a sample)."""
        return int(self.stale_samples * self.sample_period * 1e9)


def settings_from_parameters(values: Mapping[str, object]) -> SupervisorSettings:
    """Build (and so validate) the settings from the controller node's parameter values.

    ``P`` and ``Q`` are row-major flat lists; ``C`` and ``D`` too, empty for the defaults
    ``P^T`` and ``a Q^T``.

    Raises
    ------
    ValueError
        If a value or the combination is invalid (the message says which).
    """
    for name, value in values.items():
        if isinstance(value, float) and not np.isfinite(value):
            raise ValueError(f'{name} must be finite, got {value}')
    config = ControllerConfig(
        transforms=transforms_from_parameters(values),
        position_tolerance=float(values['position_tolerance']),
        force_tolerance=float(values['force_tolerance']),
        max_displacement=float(values['max_displacement']),
        force_limit=float(values['force_limit']),
        pressure_limit=float(values['pressure_limit']),
    )
    adaptive = None
    if values.get('adaptive_dead_band', False):
        adaptive = AdaptiveSettings(
            low=float(values['adaptive_position_low']),
            high=float(values['adaptive_position_high']),
            force_low=float(values['adaptive_force_low']),
            force_high=float(values['adaptive_force_high']),
        )
    return SupervisorSettings(
        config,
        float(values['sample_period']),
        int(values['stale_samples']),
        float(values['default_force_demand']),
        bool(values.get('demand_coverage', False)),
        adaptive,
    )


def _cause(reason: str) -> str:
    """A hold reason without its numbers: what stays the same from sample to sample."""
    return re.sub(r'[-+]?\d[\d.e+-]*', '#', reason)


def _same_transforms(a, b) -> bool:
    """Whether two :class:`~tensegrity_control.law.transforms.Transforms` are equal."""
    return all(np.array_equal(getattr(a, m), getattr(b, m)) for m in 'PCQD')


def _read_only(values: ArrayLike) -> np.ndarray:
    """A read-only copy: a demand held for many samples, which no caller can change
    (:func:`~tensegrity_control.law.multi_axis.limit_demand` then knows it by identity).
    """
    out = np.array(values, dtype=float)
    out.flags.writeable = False
    return out


#: The typecodes of a message's displacement, pressure, channel_status, force and flag.
_FIELD_TYPECODES = ('d', 'd', 'B', 'd', 'B')


def _message_fields(sensors: SensorSample, forces: ForceSample) -> bool:
    """Whether the feedback's fields are a message's arrays (``array.array`` of the
    fields' types), which the usual step's compiled law takes as they are.
    """
    d, p, s, f, g = (
        sensors.displacement, sensors.pressure, sensors.channel_status, forces.force, forces.flag
    )  # fmt: skip
    return (
        type(d) is type(p) is type(s) is type(f) is type(g) is array.array
        and (d.typecode, p.typecode, s.typecode, f.typecode, g.typecode) == _FIELD_TYPECODES
    )


def _no_log(level: int, text: str) -> None:
    """The default log: nothing."""


class Supervisor:
    """Sample pairing, demand validation, staleness and every hold of the controller.

    Parameters
    ----------
    settings : SupervisorSettings
    status : StatusBoard, optional
        Where the statuses ``control`` and ``demand`` go (default: a board of its own).
    log : callable, optional
        ``log(level, text)`` for transitions (levels of :mod:`tensegrity_tools.status`).

    Examples
    --------
    >>> sup = Supervisor(SupervisorSettings())
    >>> sup.on_demand([0.01, 0.0, 0.0], [200.0])
    ''
    >>> sup.on_sensors(SensorSample(0, [0.0] * 4, [2e5] * 4, [0] * 8), now=0)  # no force yet
    >>> sup.on_forces(ForceSample(0, [200.0] * 4, [0] * 4), now=0).u.tolist()
    [1, 1, -1, -1]
    """

    def __init__(
        self,
        settings: SupervisorSettings,
        status: StatusBoard | None = None,
        log: Log | None = None,
    ):
        self.settings = settings
        self.status = status if status is not None else StatusBoard()
        self._log = log or _no_log
        self.demand: tuple[np.ndarray, np.ndarray] | None = None
        self.pairer: SamplePairer[SensorSample, ForceSample] = SamplePairer()
        self.last_feedback_time: int | None = None  # arrival of the last sensor sample [ns]
        self.last_sensor_stamp: int | None = None
        self.last_answered: int | None = None  # stamp of the newest sample answered
        self.feedback_age = FeedbackAge()
        self.hold_reason = 'no demand yet'
        self.held_samples = 0  # samples held for the present cause
        self.step_status: tuple[int, str] | None = None  # the status a step set last
        self.scheduled: list[tuple[int, int, tuple[np.ndarray, np.ndarray]]] = []
        self._scheduled_count = 0  # insertion order: equal stamps keep their order
        self.demand_reach = -1  # the newest demand stamp received [ns]
        self.deferred: tuple[SensorSample, ForceSample] | None = None  # awaits its demand
        self.superseded_upto: int | None = None  # the newest stamp answered by supersede
        self.bands = self._new_bands(settings)
        # (demand, settings, the law prepared for them) of _usual_step
        self._usual: tuple[tuple, SupervisorSettings, PreparedLaw] | None = None
        self.status.set('control', WARN, 'holding: no demand yet')

    @staticmethod
    def _new_bands(settings: SupervisorSettings) -> AdaptiveDeadBands | None:
        """Fresh adaptive bands from the settings' (None when not adapting)."""
        if settings.adaptive is None:
            return None
        c = settings.config
        a = c.transforms.num_actuators
        return AdaptiveDeadBands(a, c.position_tolerance, c.force_tolerance, settings.adaptive)

    @property
    def config(self) -> ControllerConfig:
        """The control step's settings."""
        return self.settings.config

    # --- settings and demands -------------------------------------------------------------
    def configure(self, settings: SupervisorSettings) -> None:
        """Apply new settings; a demand of the old size is dropped (hold until a new one).

        The adaptive bands start again from the new settings' when the bands, the
        transforms (a new structure) or the adaptation's settings changed: a band set by
        hand overrides the adapted one.
        """
        old, new = self.config.transforms, settings.config.transforms
        if (old.num_actuators, old.num_dofs) != (new.num_actuators, new.num_dofs):
            self.demand = None
            self.hold_reason = 'no demand yet (a or d changed)'
        before, after = self.settings, settings
        if (
            before.adaptive != after.adaptive
            or before.config.position_tolerance != after.config.position_tolerance
            or before.config.force_tolerance != after.config.force_tolerance
            or not _same_transforms(old, new)
        ):
            self.bands = self._new_bands(settings)
        self.settings = settings

    def demand_problem(self, position: ArrayLike, force: ArrayLike) -> str:
        """Why a demand is invalid ('' if it is valid); ``force`` empty = the default."""
        t = self.config.transforms
        position = np.asarray(position, dtype=float)
        force = self._full_force(force)
        if position.size != t.num_dofs:
            return f'position has {position.size} entries, expected {t.num_dofs}'
        if force.size not in (0, t.num_forces):
            return f'force has {force.size} entries, expected {t.num_forces} (or one, or none)'
        if not (np.all(np.isfinite(position)) and np.all(np.isfinite(force))):
            return 'NaN or infinite entries'
        limit = self.config.force_limit
        # The muscle forces the demand asks for, each between the pre-load and the limit.
        muscles = t.muscle_forces(force) if force.size else force
        if force.size and not np.all(
            (muscles >= FORCE_DEMAND_MIN - 1e-9) & (muscles <= limit + 1e-9)
        ):
            asks = (
                '' if t.num_forces == 1 else f' (muscle forces {np.round(muscles, 1).tolist()} N)'
            )
            return (
                f'force demand {force.tolist()} N{asks} outside [{FORCE_DEMAND_MIN:g}, '
                f'{limit:g}] N (the pre-load that keeps the cables taut, the force limit)'
            )
        return ''

    def _full_force(self, force: ArrayLike) -> np.ndarray:
        """One force entry for several force coordinates: the mean force, the others 0
        (:meth:`~tensegrity_control.law.transforms.Transforms.force_demand`).
        """
        force = np.asarray(force, dtype=float).ravel()
        t = self.config.transforms
        return t.force_demand(force[0]) if force.size == 1 and t.num_forces > 1 else force

    def on_demand(self, position: ArrayLike, force: ArrayLike, stamp: int = 0) -> str:
        """Take a demand (position [m], force [N]; no force entries = the default).

        A demand stamped ahead of the newest sample (``stamp`` [ns], at most
        ``DEMAND_LEAD_MAX`` ahead) is scheduled: it applies from the first sample stamped at
        or after it, so that a waveform sent ahead (``demand_generator``'s ``lead``) changes
        at the same sample in every run. An unstamped (0) demand, one stamped at or before
        the newest sample, or one too far ahead (clocks apart) applies at the next sample.

        Returns '' when accepted, else the reason; a rejected demand keeps the last
        valid one.
        """
        problem = self.demand_problem(position, force)
        if problem:
            n = self.status.count('demand', 'rejected')
            self.status.set('demand', ERROR, f'demand rejected: {problem}')
            self._log(
                ERROR, f'demand rejected ({problem}); keeping the last valid one [{n} rejected]'
            )
            return problem
        force = self._full_force(force)
        if force.size == 0:
            force = self.config.transforms.force_demand(self.settings.default_force_demand)
        demand = (_read_only(position), _read_only(force))
        self.demand_reach = max(self.demand_reach, stamp)
        newest = self.last_sensor_stamp if self.last_sensor_stamp is not None else 0
        if stamp > newest and (newest == 0 or stamp - newest <= DEMAND_LEAD_MAX):
            bisect.insort(self.scheduled, (stamp, self._scheduled_count, demand))
            self._scheduled_count += 1
        else:
            self.demand = demand
        self.status.set('demand', OK, 'ok')
        return ''

    def resume(self, now: int) -> Command | None:
        """The step of a sample that waited for its demand (``demand_coverage``), once a
        demand covering it has arrived; else None.
        """
        if self.deferred is None or self.demand_reach < self.deferred[0].stamp:
            return None
        pair, self.deferred = self.deferred, None
        return self._step(*pair, now)

    def _apply_scheduled(self, stamp: int) -> None:
        """Make the newest scheduled demand due at sample ``stamp`` the demand."""
        due = bisect.bisect_right(self.scheduled, (stamp, float('inf')))
        if due:
            self.demand = self.scheduled[due - 1][2]
            del self.scheduled[:due]

    # --- feedback and time ------------------------------------------------------------------
    def on_sensors(self, sample: SensorSample, now: int) -> Command | None:
        """A sensor sample arrived at ``now`` [ns]: a step if its force is here already, a
        hold for an older sample whose force never came, or nothing.
        """
        newest = self.pairer.newest_sensor_stamp
        if newest is not None and sample.stamp < newest - self.settings.stale_ns:
            return self._restart(sample, now)
        self.last_feedback_time = now
        self.last_sensor_stamp = sample.stamp
        self.feedback_age.observe(sample.stamp, now, self.settings.stale_ns)
        if self._was_superseded(sample.stamp):
            return None
        pair = self.pairer.add_sensor(sample.stamp, sample)
        if pair:
            return self._step(*pair, now)
        late = self.pairer.missing_force(self.settings.stale_ns)
        if late is None:
            return None
        # The hold answers the sample left without a force (this one may still get its own).
        self.status.count('control', 'missing_forces')
        return self._hold(late, f'no force for the sample stamped {late * 1e-9:.3f} s')

    def on_forces(self, forces: ForceSample, now: int) -> Command | None:
        """The forces of a sample arrived at ``now`` [ns]: a step if its sensor sample is here."""
        if self._was_superseded(forces.stamp):
            return None
        usual = self._usual_step(forces, now)
        if usual is not None:
            return usual
        pair = self.pairer.add_force(forces.stamp, forces)
        return self._step(*pair, now) if pair else None

    def _usual_step(self, forces: ForceSample, now: int) -> Command | None:
        """The step of a usual sample in one compiled call
        (:func:`~tensegrity_control.law.multi_axis.control_step_if_usual`), with the same
        answer, statuses and log as :meth:`_step`; or None, nothing changed, when anything
        is unusual, for :meth:`_step` to decide.

        Usual: controlling (no hold in force), a demand in force and none scheduled, fixed
        bands, no ``demand_coverage``; the sample's sensors waiting, newer than every
        sample answered and not old (:meth:`feedback_problem`); its fields a message's
        arrays (``array.array``, as rclpy gives them: the types the law was compiled for);
        the feedback usual (:meth:`input_fault`). On a node's path this is one call where
        :meth:`_step` takes about twenty Python steps, each paid at the cold rate after
        the idle wait for the sample (``bench/idle_cost.py``).
        """
        stamp = forces.stamp
        last = self.last_answered
        if (
            self.hold_reason
            or self.scheduled
            or self.bands is not None
            or self.demand is None
            or (last is not None and stamp <= last)
        ):
            return None
        sensors = self.pairer.waiting_sensor(stamp)
        if sensors is None or not _message_fields(sensors, forces):
            return None
        usual = self._usual
        if usual is None or usual[0] is not self.demand or usual[1] is not self.settings:
            usual = self._prepare_usual()
        _, settings, law = usual
        limit = settings.stale_ns
        base = self.feedback_age.baseline
        # (A waiting sample that far behind the newest is forgotten by on_sensors already:
        # the check stays, as in feedback_problem, in case that ever changes.)
        if settings.demand_coverage or self.pairer.newest_sensor_stamp - stamp > limit:
            return None
        if base is not None and now - stamp - base > limit:
            return None
        out = control_step_if_usual(
            law, FLAG_INVALID_INPUT, sensors.displacement, sensors.pressure,
            sensors.channel_status, forces.force, forces.flag,
        )  # fmt: skip
        if out is None:
            return None
        self.pairer.add_force(stamp, forces)  # the pair: its sensors wait no longer
        self.last_answered = stamp
        status = _CLAMPED_STATUS if out.demand_clamped else _STEP_STATUS
        if status is not self.step_status:
            self.status.set('control', *status)
            self.step_status = status
        self.status.count('control', 'steps')
        return Command(stamp, out.u, out, '')

    def _prepare_usual(self) -> tuple[tuple, SupervisorSettings, PreparedLaw]:
        """What :meth:`_usual_step` needs of the demand and the settings, computed once."""
        usual = (self.demand, self.settings, prepare_law(self.config, *self.demand))
        self._usual = usual
        return usual

    def supersede(self, stamp: int) -> Command | None:
        """An all-hold answering the sample ``stamp``, for which a newer sample is already
        queued: no control step (the node that fell behind steps the newest only), the hold
        state unchanged; its sensors or forces, if they come later, are ignored. None if
        the sample was answered already (superseded or stepped).
        """
        answered = self.last_answered is not None and stamp <= self.last_answered
        if answered or self._was_superseded(stamp):
            return None
        self.pairer.forget(stamp)
        if self.superseded_upto is None or stamp > self.superseded_upto:
            self.superseded_upto = stamp
        self.status.count('control', 'superseded_samples')
        return Command(stamp, self._zeros(), None, SUPERSEDED_REASON)

    def behind(self, stamp: int, now: int) -> bool:
        """Whether the sample ``stamp``, handled at ``now`` [ns], came later than the stale
        limit (``stale_samples`` periods) after the best-delivered one
        (:class:`FeedbackAge`): the node has fallen behind so far that it would hold this
        sample anyway, and the samples queued behind it are superseded in one batch. Below
        the limit every queued sample is stepped in order (a replay faster than real time
        too), so the latency stays within the stale limit either way.
        """
        return self.feedback_age.age(stamp, now) > self.settings.stale_ns

    def _was_superseded(self, stamp: int) -> bool:
        return self.superseded_upto is not None and stamp <= self.superseded_upto

    def _restart(self, sample: SensorSample, now: int) -> Command:
        """The stamps jumped backwards: forget the old stream, hold this first sample."""
        self.pairer.restart(sample.stamp)
        self.superseded_upto = None
        self.feedback_age.reset()
        self.feedback_age.observe(sample.stamp, now, self.settings.stale_ns)
        self.last_answered = None
        self.last_feedback_time = now
        self.last_sensor_stamp = sample.stamp
        self.scheduled.clear()  # they were for the old stream's times
        self.demand_reach, self.deferred = -1, None
        self.status.count('control', 'stamp_restarts')
        return self._hold(sample.stamp, 'sample stamps jumped backwards: restarting')

    def on_tick(self, now: int) -> Command | None:
        """The clock reads ``now`` [ns]: a hold if the sensor stream has gone stale.

        The age is that of the sensor stream, not of the last control step: a controller
        that has only held (its forces never came) must still notice the plant going
        away. Stale feedback supersedes any other reason for holding, so that it is
        reported, and the all-hold sent again, once it happens.
        """
        if self.last_feedback_time is None:
            return None
        age = now - self.last_feedback_time
        if age <= self.settings.stale_ns or self.hold_reason.startswith(STALE_REASON):
            return None
        self.status.count('control', 'stale_feedback')
        return self._hold(
            self.last_sensor_stamp,
            f'{STALE_REASON} {self.settings.stale_samples} samples ({age * 1e-6:.0f} ms)',
        )

    def current_hold(self) -> Command | None:
        """The hold in force (all valves closed, its reason), or None while controlling.

        Not a step: for reporting why the controller holds when no sample arrives.
        """
        if not self.hold_reason:
            return None
        return Command(self.last_sensor_stamp, self._zeros(), None, self.hold_reason)

    def shutdown(self) -> Command:
        """The final all-hold command, answering the last sample seen."""
        self.hold_reason = 'shutdown'
        return Command(self.last_sensor_stamp, self._zeros(), None, self.hold_reason)

    # --- steps and holds ----------------------------------------------------------------------
    def input_fault(self, sensors: SensorSample, forces: ForceSample) -> str:
        """Why a (sensor, force) pair cannot be used ('' if it can)."""
        a = self.config.transforms.num_actuators
        if len(sensors.displacement) != a or len(forces.force) != a or len(sensors.pressure) != a:
            return f'feedback for {len(sensors.displacement)} muscles, expected {a}'
        # Plain Python over a few values: a tenth of numpy's cost for arrays this short;
        # first one pass for the usual sample (a sum is finite only if every term is).
        total = sum(forces.force) + sum(sensors.displacement) + sum(sensors.pressure)
        flags = forces.flag
        if (
            not any(sensors.channel_status)  # STATUS_OK is 0
            and (not any(flags) or not any(int(f) & FLAG_INVALID_INPUT for f in flags))
            and math.isfinite(total)
        ):
            return ''
        faulty = [i for i, s in enumerate(sensors.channel_status) if s != STATUS_OK]
        if faulty:
            return f'sensor channel(s) {faulty} faulty'
        invalid = [i for i, f in enumerate(forces.flag) if int(f) & FLAG_INVALID_INPUT]
        if invalid or not all(map(math.isfinite, forces.force)):
            return f'force of muscle(s) {invalid} invalid'
        finite = all(map(math.isfinite, sensors.displacement)) and all(
            map(math.isfinite, sensors.pressure)
        )
        # (Finite values whose sum overflows pass here, and are stepped.)
        return '' if finite else 'NaN in the sensor sample'

    def feedback_problem(self, stamp: int, now: int) -> str:
        """Why the sample stamped ``stamp`` is too old to act on at ``now`` ('' if not)."""
        limit = self.settings.stale_ns
        age = self.feedback_age.age(stamp, now)
        if age > limit:
            return f'feedback {age * 1e-6:.0f} ms old (limit {limit * 1e-6:.0f} ms)'
        newest = self.pairer.newest_sensor_stamp
        if newest is not None and newest - stamp > limit:
            return f'feedback {(newest - stamp) * 1e-6:.0f} ms behind the newest sample'
        return ''

    def _step(self, sensors: SensorSample, forces: ForceSample, now: int) -> Command | None:
        if self.last_answered is not None and sensors.stamp <= self.last_answered:
            self.status.count('control', 'unanswered_old_samples')
            return None
        if self.settings.demand_coverage and self.demand_reach < sensors.stamp:
            self.deferred = (sensors, forces)  # answered once its demand is here
            return None
        self.last_answered = sensors.stamp
        if self.scheduled:
            self._apply_scheduled(sensors.stamp)
        old = self.feedback_problem(sensors.stamp, now)
        if old:
            self.status.count('control', 'old_feedback')
            return self._hold(sensors.stamp, old)
        fault = self.input_fault(sensors, forces)
        if fault:
            self.status.count('control', 'input_faults')
            return self._hold(sensors.stamp, fault)
        if self.demand is None:
            return self._hold(sensors.stamp, 'no demand yet')
        bands = self.bands
        out = control_step(
            self.config,
            self.demand[0],
            self.demand[1],
            sensors.displacement,
            forces.force,
            sensors.pressure,
            None if bands is None else (bands.position_tolerances, bands.force_tolerances),
        )
        if bands is not None:
            self._adapt(sensors.stamp, out)
        if self.hold_reason:
            self._log(
                OK,
                f'control resumed (was holding: {self.hold_reason}; '
                f'{self.held_samples} sample(s) held)',
            )
            self.hold_reason = ''
            self.held_samples = 0
        status = _CLAMPED_STATUS if out.demand_clamped else _STEP_STATUS
        if status is not self.step_status:  # set on a change only: this is every sample
            self.status.set('control', *status)
            self.step_status = status
        self.status.count('control', 'steps')
        return Command(sensors.stamp, out.u, out, '')

    def _adapt(self, stamp: int, out: ControlOutput) -> list[BandChange]:
        """Let the adaptive bands see this step; log their changes."""
        t = self.config.transforms
        changes = self.bands.observe(
            stamp * 1e-9, out, t.C @ out.position_demand, t.D @ out.force_demand
        )
        for change in changes:
            self.status.count('control', 'dead_band_changes')
            self._log(WARN if change.cycle else OK, change.describe())
        return changes

    def _hold(self, stamp: int | None, reason: str) -> Command:
        # One log line per cause, not per held sample (a loaded machine held 7,216 samples
        # in 16 minutes, each its own line): a reason that differs only in its numbers
        # (the sample's stamp, an age) is the same cause; its count comes with the next line.
        if _cause(reason) != _cause(self.hold_reason):
            before = (
                f' (after {self.held_samples} sample(s) held: {self.hold_reason})'
                if self.hold_reason and self.held_samples
                else ''
            )
            self._log(WARN, f'holding all valves: {reason}{before}')
            self.held_samples = 0
        self.held_samples += stamp is not None
        self.hold_reason = reason
        self.step_status = None
        self.status.set(
            'control', ERROR if 'no demand' not in reason else WARN, f'holding: {reason}'
        )
        return Command(stamp, self._zeros(), None, reason)

    def _zeros(self) -> np.ndarray:
        return np.zeros(self.config.transforms.num_actuators, dtype=np.int8)

"""One DOF of the simulated rig as the simplified system of thesis 4.4.1, identified.

The describing-function criterion (4.13) is stated for a mass on a spring and damper whose
base the relay drives at a speed ``v`` (``m y'' = k (x - y) + c (x' - y')``, 4.4.1). The
thesis uses it "as a general rule for the adjustment of the tolerances" of the rig (6.6.1)
without the rig's ``m, k, c, v``. :func:`identify_axis` measures them on the plant model:

1. pressurise all muscles alike to the mean tension ``force`` and let the structure settle;
2. open the valves of one DOF's relay (supply where ``C`` is positive, discharge where it
   is negative) for ``pulse`` seconds: ``v`` is the DOF's steady rate over its second half;
3. hold every valve and fit the DOF's coast, sampled every ``step``, by a second-order
   linear recurrence (:func:`fit_second_order`): its poles give ``w_n`` and ``zeta``.

The criterion depends on ``m, k, c`` only through ``w_n = sqrt(k / m)`` and
``zeta = c / (2 sqrt(k m))``, so :class:`AxisModel` is per unit mass (``m = 1``).

The loop's dead time (:func:`loop_delay`): a sample held for a period is, on average,
half a period old, the command reaches the valves its latency after the sample (2 ms in
the default graph, the DAQ writing on arrival), and each valve opens with a first-order
lag of its response time; for the rig, 5 + 2 + 10 = 17 ms. With it, the describing
function's limit-cycle frequency is within 11 % (200 N) to 18 % (100 N) of the simulated
rig's limit cycles at B = 0.1 mm; without it (the thesis's form) it is twice theirs
(``tests/unit/test_axis_identification.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tensegrity_control.analysis.describing_function import StabilityReport, stability_report
from tensegrity_control.law.transforms import Transforms, rig_transforms
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.rig.limits import COMMAND_LATENCY, SAMPLE_PERIOD

__all__ = [
    'AxisModel',
    'fit_second_order',
    'identify_axis',
    'identify_structure_axis',
    'loop_delay',
]

#: The relay pulse that measures the speed [s], the coast that measures w_n and zeta [s],
#: and the interval the coast is sampled at [s] (the rig's bend mode is about 9 Hz).
PULSE, COAST, STEP = 0.3, 0.6, 0.002
#: Mean muscle tension within which the structure counts as pressurised [N].
FORCE_MATCH = 2.0


@dataclass(frozen=True)
class AxisModel:
    """One DOF as the simplified system of 4.4.1, per unit mass (SI units)."""

    dof: int
    force: float  # the mean muscle tension it was identified at [N]
    natural_frequency: float  # w_n [rad/s]
    damping_ratio: float  # zeta
    speed: float  # v: the DOF's rate with its relay's valves open [m/s]
    delay: float  # the loop's dead time (:func:`loop_delay`) [s]

    @property
    def system(self) -> tuple[float, float, float, float]:
        """``(m, k, c, v)`` of the simplified system, per unit mass."""
        wn, zeta = self.natural_frequency, self.damping_ratio
        return 1.0, wn**2, 2.0 * zeta * wn, self.speed

    def report(self, tolerance: float | None = None, delay: float = 0.0) -> StabilityReport:
        """The criterion (4.13) and tolerances of this axis (:func:`stability_report`);
        ``delay`` 0 is the thesis's form, ``self.delay`` the loop's dead time.
        """
        return stability_report(*self.system, tolerance, delay=delay)


def loop_delay(
    sample_period: float, valve_response_time: float, command_latency: float = COMMAND_LATENCY
) -> float:
    """The loop's dead time [s]: half a sample period (the hold), the command's latency
    from its sample to the valves (:data:`~tensegrity_tools.rig.limits.COMMAND_LATENCY`,
    the DAQ writing on arrival; a full period for a DAQ that writes at the next sample)
    and the valves' lag.
    """
    return 0.5 * sample_period + command_latency + valve_response_time


def fit_second_order(y: np.ndarray, step: float) -> tuple[float, float]:
    """``(w_n, zeta)`` of a free second-order response ``y`` sampled every ``step`` [s].

    Least squares on ``y[k+1] = a1 y[k] + a2 y[k-1] + b`` (the exact recurrence of a
    sampled free response about any rest value); the poles ``z`` of ``z^2 - a1 z - a2``
    give ``s = ln(z) / step``, ``w_n = sqrt(s1 s2)``, ``zeta = -(s1 + s2) / (2 w_n)``,
    under- or overdamped alike.

    Raises
    ------
    ValueError
        For fewer than 5 samples, or a response without two stable poles.
    """
    y = np.asarray(y, dtype=float)
    if y.size < 5 or not np.isfinite(y).all():
        raise ValueError('need at least 5 finite samples')
    A = np.column_stack([y[1:-1], y[:-2], np.ones(y.size - 2)])
    (a1, a2, _), *_ = np.linalg.lstsq(A, y[2:], rcond=None)
    z = np.roots([1.0, -a1, -a2]).astype(complex)
    if np.any(np.abs(z) >= 1.0) or np.any(np.abs(z) == 0.0):
        raise ValueError(f'not a stable second-order response (poles {z})')
    s = np.log(z) / step
    wn = float(np.sqrt(np.prod(s)).real)
    return wn, float(-np.sum(s).real / (2.0 * wn))


def _pressurise(plant: Plant, force: float) -> None:
    """All valves alike until the mean muscle tension is ``force``, then 1.5 s held."""
    hold = np.zeros(plant.num_muscles, dtype=np.int64)
    plant.advance(hold, 0.01)
    for _ in range(2000):  # 10 s at most
        mean = float(plant.force.mean())
        if abs(mean - force) < FORCE_MATCH:
            break
        plant.advance(hold + (1 if mean < force else -1), 0.005)
    else:
        raise ValueError(f'the muscles cannot reach a mean tension of {force} N')
    plant.advance(hold, 1.5)


def identify_axis(
    plant: Plant,
    dof: int,
    force: float,
    transforms: Transforms | None = None,
    pulse: float = PULSE,
    coast: float = COAST,
    step: float = STEP,
) -> AxisModel:
    """DOF ``dof`` of a fresh ``plant`` at mean muscle tension ``force`` [N] (see module).

    The plant is advanced (its state is the identification's end); ``transforms``
    defaults to the rig's (thesis 4.15-4.17).
    """
    tr = transforms or rig_transforms()
    _pressurise(plant, force)
    relay = np.sign(tr.C[:, dof]).astype(np.int64)
    hold = np.zeros_like(relay)

    def run(u: np.ndarray, seconds: float) -> np.ndarray:
        out = []
        for _ in range(int(round(seconds / step))):
            plant.advance(u, step)
            out.append((tr.P @ plant.displacement())[dof])
        return np.array(out)

    moving = run(relay, pulse)
    half = moving.size // 2
    speed = float(np.polyfit(np.arange(half, moving.size) * step, moving[half:], 1)[0])
    if not speed > 0:
        raise ValueError(f'DOF {dof} does not move with its relay open (rate {speed} m/s)')
    wn, zeta = fit_second_order(run(hold, coast), step)
    delay = loop_delay(SAMPLE_PERIOD, plant.cfg.pneumatics.valve.response_time)
    return AxisModel(dof, float(force), wn, zeta, speed, delay)


def identify_structure_axis(
    structure: str, dof: int | str, force: float, plant_config: PlantConfig | None = None
) -> AxisModel:
    """:func:`identify_axis` on a fresh plant of ``structure`` (a path or a packaged name),
    with the transforms its controller runs (its file's ``control``, or derived:
    :func:`~tensegrity_control.analysis.kinematic_transforms.structure_transforms`);
    ``dof`` an index or one of their coordinates' names.

    Raises
    ------
    ValueError
        An unknown DOF name (the message lists the structure's), or an axis that cannot
        be identified.
    """
    from tensegrity_control.analysis.kinematic_transforms import structure_transforms
    from tensegrity_pneumatics.kinematics import ActuatedStatics

    plant = Plant(Structure.load(resolve_structure(structure)), plant_config)
    transforms, names = structure_transforms(ActuatedStatics(plant))
    if isinstance(dof, str):
        if dof not in names:
            known = ', '.join(names)
            raise ValueError(f'{structure} has no coordinate {dof!r}; its coordinates: {known}')
        dof = names.index(dof)
    if not 0 <= dof < transforms.num_dofs:
        raise ValueError(f'DOF {dof}: {structure} has {transforms.num_dofs} ({", ".join(names)})')
    return identify_axis(plant, dof, force, transforms)

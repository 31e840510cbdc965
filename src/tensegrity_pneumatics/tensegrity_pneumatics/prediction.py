"""Live fault detection: each closed muscle's air must stay in it (thesis 6.2.1).

With both valves of a muscle closed, no air enters or leaves it. The pressure dynamics
(6.10) with ``m' = 0`` keep ``P V^k`` constant: the pressure changes only with the volume
(6.14), and the volume only with the muscle's length. :class:`ClosedValvePredictor` uses
only what the rig measures (the pressure and the draw-wire length at one sample, the length
at the next) and predicts the next pressure ``P1 = P0 (V0 / V1)^k``. It does not depend on
the structure's model, the supply line or the valve flow, so it can start at any moment of
a run. A prediction is made only where the valves have been closed for ``CLOSED_SAMPLES``
(5) samples: the valves close with a 10 ms lag (Table 6.2), and 50 ms leaves under 1 % of
an opening.

:class:`LeakDetector` runs a one-sided CUSUM per muscle on the residual ``measured -
predicted``: ``s = max(0, s - r - slack)`` flags a muscle once ``s > threshold``. A leaking
fitting empties a closed muscle, and nothing else does. The defaults are slack 10 Pa per
sample and threshold 1 kPa. A leak through a 1e-8 m^2 orifice at 3-4 bar is about 40 Pa
per 10 ms sample, caught in well under a second of closed valves. Healthy simulated
square, sine and mixed runs reach a score of at most 109 Pa: their residual is the ADC
steps of pressure and length, about +-15 Pa.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_pneumatics.muscle import volume
from tensegrity_pneumatics.parameters import PneumaticParameters, load_parameters
from tensegrity_tools.rig.limits import MID_STROKE_LENGTH

__all__ = ['ClosedValvePredictor', 'LeakDetector', 'CLOSED_SAMPLES']

#: Samples a muscle's valves must have been closed before its pressure is predicted.
CLOSED_SAMPLES = 5


class ClosedValvePredictor:
    """``P1 = P0 (V0 / V1)^k`` for the muscles whose valves stayed closed."""

    def __init__(
        self,
        params: PneumaticParameters | None = None,
        zero_length: float = MID_STROKE_LENGTH,
    ):
        self.params = params or load_parameters()
        self.zero_length = zero_length

    def predict(
        self,
        gauge_pressure: ArrayLike,
        displacement: ArrayLike,
        next_displacement: ArrayLike,
        closed: ArrayLike,
    ) -> np.ndarray:
        """The next gauge pressures [Pa]; NaN where ``closed`` is False (no prediction).

        Displacements are the sensors' (from mid-stroke, + = contraction) [m].
        """
        prm = self.params
        v0 = volume(self.zero_length - np.asarray(displacement, dtype=float), prm.muscle)
        v1 = volume(self.zero_length - np.asarray(next_displacement, dtype=float), prm.muscle)
        p1 = (np.asarray(gauge_pressure, dtype=float) + prm.atmospheric_pressure) * (
            v0 / v1
        ) ** prm.heat_capacity_ratio
        return np.where(np.asarray(closed, dtype=bool), p1 - prm.atmospheric_pressure, np.nan)


class LeakDetector:
    """One-sided CUSUM of the pressure residual per muscle (see the module)."""

    def __init__(self, num_muscles: int, slack: float = 10.0, threshold: float = 1000.0):
        if not (slack >= 0 and threshold > 0):
            raise ValueError('need slack >= 0 and threshold > 0 [Pa]')
        self.slack, self.threshold = slack, threshold
        self.score = np.zeros(num_muscles)

    def update(self, residual: ArrayLike) -> np.ndarray:
        """Add one sample's residual [Pa] (NaN: no prediction, the score holds); returns
        which muscles are flagged.
        """
        r = np.asarray(residual, dtype=float)
        step = np.maximum(0.0, self.score - r - self.slack)
        self.score = np.where(np.isnan(r), self.score, step)
        return self.score > self.threshold

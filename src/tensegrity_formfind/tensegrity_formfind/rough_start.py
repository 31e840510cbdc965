"""Form-finding from rough starts: perturbed geometries and the share that converges.

A user's hand-entered geometry is rarely within a few per cent of an equilibrium. This
module measures how the solver copes: every free node of a structure is moved by normal
noise of a given fraction of the structure's size (the largest side of its bounding box),
the perturbed structure is form-found, and the outcome is classed against the reference
equilibrium (the one found from the structure's own positions):

- ``reference``: converged, every member force equal to the reference's within
  ``FORCE_MATCH`` of the largest reference force, both polished first by Newton's method
  to the round-off floor (a converged result meets the solver's tolerance on the
  residual, 1e-9 relative, which on a structure with soft modes leaves its forces
  about 1e-6 apart);
- ``other``: converged to another equilibrium (said so, with its largest force change);
- ``failed``: not converged (the solver's message is kept).

``bench/formfind_rough_start.py`` prints the table for the packaged structures, for the
plain line-search Newton method and the default method in the same run.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from tensegrity_formfind.solver import FormFindResult, form_find, round_off_floor
from tensegrity_formfind.structure import Structure

__all__ = [
    'FORCE_MATCH',
    'structure_size',
    'perturbed',
    'polished',
    'StartOutcome',
    'StudyRow',
    'convergence_study',
]

#: Two equilibria are the same when every member force agrees within this fraction of
#: the largest reference force.
FORCE_MATCH = 1e-6


def structure_size(s: Structure) -> float:
    """The largest side of the bounding box of the node centres [m]."""
    return float(np.max(np.ptp(s.positions, axis=0)))


def perturbed(s: Structure, fraction: float, rng: np.random.Generator) -> Structure:
    """``s`` with every free translation of every node moved by normal noise of standard
    deviation ``fraction`` of :func:`structure_size` (fixed coordinates stay put).
    """
    if not (np.isfinite(fraction) and fraction >= 0):
        raise ValueError(f'fraction must be >= 0, got {fraction!r}')
    noise = rng.normal(0.0, fraction * structure_size(s), s.positions.shape)
    noise[s.fixed[:, :3]] = 0.0
    return replace(s, positions=s.positions + noise)


@dataclass(frozen=True)
class StartOutcome:
    """One rough start: ``kind`` is 'reference', 'other' or 'failed'."""

    seed: int
    kind: str
    iterations: int
    force_change: float  # largest |f - f_ref| / max |f_ref| (nan when failed)
    message: str


@dataclass
class StudyRow:
    """The outcomes of every seed at one noise level of one structure."""

    structure: str
    fraction: float
    outcomes: list[StartOutcome] = field(default_factory=list)

    def count(self, kind: str) -> int:
        """How many starts ended as ``kind``."""
        return sum(o.kind == kind for o in self.outcomes)

    @property
    def converged(self) -> int:
        """Starts that converged (to the reference equilibrium or another)."""
        return self.count('reference') + self.count('other')

    @property
    def median_iterations(self) -> float:
        """Median iterations of the converged starts (nan if none)."""
        its = [o.iterations for o in self.outcomes if o.kind != 'failed']
        return float(np.median(its)) if its else float('nan')


def polished(r: FormFindResult) -> FormFindResult:
    """``r`` after Newton's method to the round-off floor (:func:`round_off_floor`)."""
    floor = round_off_floor(r.structure, r.positions)
    return form_find(r.structure, r.finite, tolerance=floor, start=r, relax=False)


def _classify(seed: int, r: FormFindResult, reference: FormFindResult) -> StartOutcome:
    if not r.converged:
        return StartOutcome(seed, 'failed', r.iterations, float('nan'), r.message)
    scale = float(np.max(np.abs(reference.forces)))
    change = float(np.max(np.abs(polished(r).forces - reference.forces))) / scale
    kind = 'reference' if change <= FORCE_MATCH else 'other'
    return StartOutcome(seed, kind, r.iterations, change, r.message)


def convergence_study(
    s: Structure,
    fractions: Sequence[float],
    seeds: Sequence[int],
    finite: bool = True,
    solve: Callable[[Structure], FormFindResult] | None = None,
    name: str = '',
) -> list[StudyRow]:
    """Form-find ``s`` from ``len(seeds)`` rough starts at each noise fraction.

    Parameters
    ----------
    s : Structure
    fractions : sequence of float
        Noise standard deviations as fractions of :func:`structure_size`.
    seeds : sequence of int
        One start per seed (``numpy.random.default_rng(seed)``) at each fraction.
    finite : bool
        Finite nodes (the structure's offsets) or pin-jointed.
    solve : callable, optional
        ``solve(structure) -> FormFindResult``; default ``form_find(structure,
        finite=finite, max_iterations=500)``.
    name : str
        The structure's name in the rows.

    Raises
    ------
    ValueError
        If the reference equilibrium (from the structure's own positions) does not
        converge: there is nothing to compare with.
    """
    solve = solve or (lambda x: form_find(x, finite=finite, max_iterations=500))
    reference = solve(s)
    if reference.converged:
        reference = polished(reference)
    if not reference.converged:
        raise ValueError(f'{name or s.name}: no reference equilibrium ({reference.message})')
    rows = []
    for fraction in fractions:
        row = StudyRow(name or s.name, float(fraction))
        for seed in seeds:
            start = perturbed(s, fraction, np.random.default_rng(seed))
            row.outcomes.append(_classify(seed, solve(start), reference))
        rows.append(row)
    return rows

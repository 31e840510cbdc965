"""The multi-objective search over a design family: NSGA-II, against random sampling.

:func:`search_designs` runs pymoo's NSGA-II (Deb et al. 2002: non-dominated sorting and
crowding, with simulated binary crossover and polynomial mutation) on the family's
variables, each design judged by :func:`~tensegrity_control.design.evaluation.evaluate_design`
(feasibility first: a feasible design beats an infeasible one, and infeasible ones are
ranked by their total violation). :func:`random_designs` draws the same budget uniformly,
the baseline a search must beat. Both run their evaluations as tasks on a
:class:`~tensegrity_tools.case_runner.CaseEngine` (a process pool, a Dask LocalCluster or
an existing cluster), one batch per generation; a seeded study gives the same designs on
every engine, because each design's judgement depends on the design and the spec alone.

The variables (pymoo's mixed types): the number of cells (whole), the cell length, chord,
thickness and prestress (real, within the family's ranges) and one placement per cell up
to the most cells (a choice); a cell beyond a design's count has no say.

:func:`hypervolume` measures a front (pymoo's exact HV) in objectives normalised between
the ideal and a reference point 10 % beyond the nadir of everything compared.
"""

from __future__ import annotations

import numpy as np

from tensegrity_control.design.cell_stack import CellStackDesign
from tensegrity_control.design.design_spec import DesignSpec
from tensegrity_control.design.evaluation import (
    CONSTRAINTS,
    OBJECTIVES,
    DesignEvaluation,
    evaluate_design,
)
from tensegrity_tools.case_runner import CaseEngine

__all__ = [
    'design_of',
    'search_designs',
    'random_designs',
    'feasible_front',
    'hypervolume',
    'pick_design',
]

#: The reference point's distance beyond the nadir, as a fraction of the range.
REFERENCE_OFFSET = 0.1


def _variables_of(spec: DesignSpec) -> dict:
    """The family's variables as pymoo's mixed types (whole, real, a choice per cell)."""
    from pymoo.core.variable import Choice, Integer, Real

    f = spec.family
    out = {
        'cells': Integer(bounds=f.cells),
        'cell_length': Real(bounds=f.cell_length),
        'chord': Real(bounds=f.chord),
        'thickness': Real(bounds=f.thickness),
        'prestress': Real(bounds=f.prestress),
    }
    for k in range(f.cells[1]):
        out[f'placement_{k}'] = Choice(options=list(f.placements))
    return out


def design_of(values: dict) -> CellStackDesign:
    """The design a search's variables (:func:`_variables_of`) stand for (rounded to
    0.1 mm and 0.1 N: nearer designs are one).
    """
    cells = int(values['cells'])
    return CellStackDesign(
        cells,
        round(float(values['cell_length']), 4),
        round(float(values['chord']), 4),
        round(float(values['thickness']), 4),
        round(float(values['prestress']), 1),
        tuple(str(values[f'placement_{k}']) for k in range(cells)),
    )


def search_designs(spec: DesignSpec, engine: CaseEngine, progress=None) -> list[DesignEvaluation]:
    """NSGA-II on the spec's family (population x generations evaluations, seeded by the
    spec's ``search.seed``), with pymoo's mixed-variable operators (simulated binary
    crossover and polynomial mutation on the sizes, rounded on the cell count; uniform
    crossover and random mutation on the placements); ``progress(generation, evaluated)``
    after each generation. Returns every design judged, each once, in the order judged.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2, binary_tournament
    from pymoo.core.mixed import (
        MixedVariableDuplicateElimination,
        MixedVariableMating,
        MixedVariableSampling,
    )
    from pymoo.core.problem import Problem
    from pymoo.operators.selection.tournament import TournamentSelection
    from pymoo.optimize import minimize

    cache: dict = {}
    order: list[DesignEvaluation] = []

    class _Designs(Problem):
        def __init__(self):
            super().__init__(vars=_variables_of(spec), n_obj=len(OBJECTIVES),
                             n_ieq_constr=len(CONSTRAINTS))  # fmt: skip

        def _evaluate(self, X, out, *args, **kwargs):
            judged = _judge_all(engine, spec, [design_of(x) for x in X], cache, order)
            out['F'] = np.array([e.objectives for e in judged])
            out['G'] = np.array([e.constraints for e in judged])

    def callback(algorithm):
        if progress is not None:
            progress(algorithm.n_gen, len(order))

    same = MixedVariableDuplicateElimination()
    algorithm = NSGA2(
        pop_size=spec.search.population,
        sampling=MixedVariableSampling(),
        mating=MixedVariableMating(
            selection=TournamentSelection(func_comp=binary_tournament),
            eliminate_duplicates=same,
        ),
        eliminate_duplicates=same,
    )
    minimize(
        _Designs(),
        algorithm,
        ('n_gen', spec.search.generations),
        seed=spec.search.seed,
        callback=callback,
        verbose=False,
    )
    return order


def _judge_all(engine, spec, designs, cache: dict, order: list) -> list[DesignEvaluation]:
    """Each design judged on ``engine``, once (a design judged before comes from
    ``cache``; the new ones are appended to ``order``).
    """
    new = list(dict.fromkeys(d for d in designs if d not in cache))
    for d, e in zip(new, engine.map(evaluate_design, [(spec, d) for d in new])):
        cache[d] = e
        order.append(e)
    return [cache[d] for d in designs]


def random_designs(spec: DesignSpec, engine: CaseEngine, count: int) -> list[DesignEvaluation]:
    """``count`` different designs drawn uniformly over the family (seeded by
    ``search.seed``): each whole number, size and placement equally likely, as the
    search's first generation is drawn.
    """
    rng = np.random.default_rng(spec.search.seed + 1)
    f = spec.family
    designs: dict = {}
    while len(designs) < count:
        values = {
            'cells': rng.integers(f.cells[0], f.cells[1] + 1),
            **{
                k: rng.uniform(*getattr(f, k))
                for k in ('cell_length', 'chord', 'thickness', 'prestress')
            },
            **{
                f'placement_{k}': f.placements[rng.integers(len(f.placements))]
                for k in range(f.cells[1])
            },
        }
        designs.setdefault(design_of(values), None)
    return _judge_all(engine, spec, list(designs), {}, [])


def feasible_front(evaluated: list[DesignEvaluation]) -> list[DesignEvaluation]:
    """The feasible designs no other feasible design dominates (each design once)."""
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    unique = list({e.design: e for e in evaluated if e.feasible}.values())
    if not unique:
        return []
    F = np.array([e.objectives for e in unique])
    best = NonDominatedSorting().do(F, only_non_dominated_front=True)
    return sorted((unique[i] for i in best), key=lambda e: tuple(e.objectives))


def hypervolume(fronts: list[list[DesignEvaluation]]) -> list[float]:
    """Each front's hypervolume, in objectives normalised over all the fronts: the ideal
    at 0 and the reference point (the nadir plus :data:`REFERENCE_OFFSET` of the range)
    at 1 on every axis; an empty front has 0.
    """
    from pymoo.indicators.hv import HV

    every = np.array([e.objectives for front in fronts for e in front])
    if every.size == 0:
        return [0.0 for _ in fronts]
    ideal, nadir = every.min(axis=0), every.max(axis=0)
    span = np.where(nadir > ideal, nadir - ideal, 1.0)
    reference = nadir + REFERENCE_OFFSET * span
    indicator = HV(ref_point=np.ones(every.shape[1]))
    out = []
    for front in fronts:
        if not front:
            out.append(0.0)
            continue
        F = (np.array([e.objectives for e in front]) - ideal) / (reference - ideal)
        out.append(float(indicator(F)))
    return out


def pick_design(spec: DesignSpec, front: list[DesignEvaluation]) -> DesignEvaluation:
    """The front's design with the fewest muscles, then the least mass, among those that
    reach every target with at least ``pick.min_margin`` to spare.

    Raises
    ------
    ValueError
        When no design on the front has that margin (the message gives the best one).
    """
    good = [e for e in front if e.margin >= spec.min_margin]
    if not good:
        best = max((e.margin for e in front), default=float('nan'))
        raise ValueError(
            f'no feasible design reaches every target with a margin of {spec.min_margin:g} '
            f'(the best: {best:.3g}); widen the family or ease the task'
        )
    return min(good, key=lambda e: (e.design.muscles, e.mass))

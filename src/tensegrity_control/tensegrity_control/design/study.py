"""A whole design study: the search, the random baseline of the same budget, the
hypervolumes, the pick, the files (what ``tensegrity-design`` runs).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from tensegrity_control.design.design_output import (
    design_figure,
    front_figure,
    summary,
    write_design,
    write_designs_csv,
)
from tensegrity_control.design.design_spec import DesignSpec
from tensegrity_control.design.evaluation import DesignEvaluation
from tensegrity_control.design.search import (
    feasible_front,
    hypervolume,
    pick_design,
    random_designs,
    search_designs,
)
from tensegrity_tools.case_runner import CaseEngine

__all__ = ['StudyResult', 'run_study', 'write_study']


@dataclass
class StudyResult:
    """A study's designs, fronts, hypervolumes, pick and times [s]."""

    spec: DesignSpec
    searches: dict[str, list[DesignEvaluation]]  # 'nsga2', 'random': every design judged
    fronts: dict[str, list[DesignEvaluation]]
    hypervolumes: dict[str, float]
    pick: DesignEvaluation | None
    pick_message: str
    seconds: dict[str, float]


def run_study(
    spec: DesignSpec,
    workers: int | None = None,
    scheduler: str | None = None,
    baseline: bool = True,
    progress=None,
) -> StudyResult:
    """Search the spec's family, draw as many random designs (``baseline``), measure both
    fronts and pick a design (see :mod:`tensegrity_control.design.search`); the designs are
    judged on a :class:`~tensegrity_tools.case_runner.CaseEngine` of ``workers`` and
    ``scheduler``.
    """
    seconds = {}
    with CaseEngine(workers, scheduler) as engine:
        start = time.perf_counter()
        found = search_designs(spec, engine, progress)
        seconds['nsga2'] = time.perf_counter() - start
        searches = {'nsga2': found}
        if baseline:
            start = time.perf_counter()
            searches['random'] = random_designs(spec, engine, len(found))
            seconds['random'] = time.perf_counter() - start
    fronts = {name: feasible_front(evaluated) for name, evaluated in searches.items()}
    hv = dict(zip(fronts, hypervolume(list(fronts.values()))))
    try:
        pick, message = pick_design(spec, fronts['nsga2']), 'picked'
    except ValueError as exc:
        pick, message = None, str(exc)
    return StudyResult(spec, searches, fronts, hv, pick, message, seconds)


def write_study(result: StudyResult, out: Path) -> list[Path]:
    """Every file of :mod:`~tensegrity_control.design.design_output` into ``out``."""
    import yaml

    out.mkdir(parents=True, exist_ok=True)
    written = [out / 'designs.csv', out / 'front.csv', out / 'front.png', out / 'summary.yaml']
    write_designs_csv(written[0], result.searches)
    write_designs_csv(written[1], result.fronts)
    fig = front_figure(result.fronts, result.pick)
    fig.savefig(written[2], dpi=110)
    info = summary(result.spec, result.searches, result.hypervolumes, result.seconds, result.pick)
    info['pick_message'] = result.pick_message
    written[3].write_text(yaml.safe_dump(info, sort_keys=False))
    if result.pick is not None:
        written += list(write_design(out, result.spec, result.pick))
        written.append(out / 'design.png')
        fig = design_figure(result.spec, result.pick)
        fig.savefig(written[-1], dpi=90)
    return written

"""What a design study writes: the picked design as files the toolkit runs, the
designs as CSV, the front as a figure.

- ``design_structure.yaml``: the picked design's structure (sized members, the tip plate
  as ``top``, the task's reach coordinates as ``control.coordinates``): every tool of the
  toolkit takes it (``--structure``, ``structure_file``);
- ``design_plant.yaml``: its plant parameters (the sized tube and cable as the plant's
  strut and cable sections, :data:`~tensegrity_pneumatics.plant_config.PLANT_FILE_KEYS`);
- ``designs.csv``: every design judged, by both searches (mm, N, kg, N/m: the header says);
- ``front.csv``: the feasible non-dominated designs of each search;
- ``design.png``: the pick's neutral shape, members coloured by force;
- ``front.png``: mass against reach margin, one marker per muscle count, the search's
  front against random sampling's, the pick ringed;
- ``summary.yaml``: the counts, the hypervolumes, the times, the pick and the task.
"""

from __future__ import annotations

import csv
from pathlib import Path

from tensegrity_control.design.design_spec import DesignSpec
from tensegrity_control.design.evaluation import DesignEvaluation, design_statics

__all__ = [
    'CSV_COLUMNS',
    'write_design',
    'write_designs_csv',
    'front_figure',
    'design_figure',
    'summary',
]

#: The CSV's columns (units in the names).
CSV_COLUMNS = (
    'search', 'feasible', 'muscles', 'mass_kg', 'margin', 'cells', 'cell_length_mm',
    'chord_mm', 'thickness_mm', 'prestress_N', 'placement', 'stiffness_x_N_per_m',
    'stiffness_y_N_per_m', 'stiffness_z_N_per_m', 'strut_diameter_mm', 'strut_wall_mm',
    'cable_diameter_mm', 'operating_pressure_bar', 'message',
)  # fmt: skip


def _row(search: str, e: DesignEvaluation) -> list:
    d = e.design
    strut = e.strut
    return [
        search, int(e.feasible), d.muscles, f'{e.mass:.4f}', f'{e.margin:.4f}', d.cells,
        f'{d.cell_length * 1e3:.1f}', f'{d.chord * 1e3:.1f}', f'{d.thickness * 1e3:.1f}',
        f'{d.prestress:.1f}', ' '.join(d.placement),
        *(f'{k:.1f}' for k in e.stiffness),
        f'{strut.diameter * 1e3:.2f}' if strut else '',
        f'{strut.thickness * 1e3:.2f}' if strut else '',
        f'{e.cable_diameter * 1e3:.2f}', f'{e.operating_pressure / 1e5:.3f}', e.message,
    ]  # fmt: skip


def write_designs_csv(path: Path, searches: dict[str, list[DesignEvaluation]]) -> None:
    """One row per design of each search (the search's name in the first column)."""
    with open(path, 'w', newline='') as f:
        out = csv.writer(f)
        out.writerow(CSV_COLUMNS)
        for name, evaluated in searches.items():
            for e in evaluated:
                out.writerow(_row(name, e))


def write_design(out: Path, spec: DesignSpec, pick: DesignEvaluation) -> tuple[Path, Path]:
    """The picked design's structure and plant files in ``out`` (see the module)."""
    import yaml

    structure, config, _ = design_statics(spec, pick.design, pick.strut, pick.cable_diameter)
    data = structure.to_dict()
    data['name'] = f'{spec.name}: the picked design'
    data['description'] = pick.design.describe()
    data['control'] = {'coordinates': list(spec.task.reach)}
    header = (
        f'# Written by tensegrity-design for "{spec.name}": {pick.design.describe()}.\n'
        f'# Sized (thesis 3.6): strut tube {pick.strut.diameter * 1e3:.2f} x '
        f'{pick.strut.thickness * 1e3:.2f} mm, cable {pick.cable_diameter * 1e3:.2f} mm; '
        f'{pick.mass:.3f} kg. Run it with its plant file: design_plant.yaml. SI units.\n'
    )
    structure_file = out / 'design_structure.yaml'
    structure_file.write_text(header + yaml.safe_dump(data, sort_keys=False))
    plant = {
        'plant': {
            'strut_diameter': float(config.strut_diameter),
            'strut_density': float(config.strut_density),
            'cable_side': float(config.cable_side),
            'cable_density': float(config.cable_density),
        }
    }
    plant_file = out / 'design_plant.yaml'
    plant_file.write_text(
        '# The picked design\'s members for the plant (tensegrity-design): its tube as a solid\n'
        '# rod of equal mass per length, its cable as a square of equal area. SI units.\n'
        + yaml.safe_dump(plant, sort_keys=False)
    )
    return structure_file, plant_file


def front_figure(fronts: dict[str, list[DesignEvaluation]], pick: DesignEvaluation | None):
    """Mass against reach margin of each search's front (a matplotlib Figure)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout='constrained')
    markers = 'osD^vP*X'
    counts = sorted({e.design.muscles for front in fronts.values() for e in front})
    styles = {'nsga2': dict(color='C0'), 'random': dict(color='C3', alpha=0.7)}
    for name, front in fronts.items():
        for i, m in enumerate(counts):
            pts = [e for e in front if e.design.muscles == m]
            if pts:
                ax.scatter([e.margin * 100 for e in pts], [e.mass for e in pts],
                           marker=markers[i % len(markers)], s=36,
                           label=f'{name}: {m} muscles', **styles.get(name, {}))  # fmt: skip
    if pick is not None:
        ax.scatter([pick.margin * 100], [pick.mass], s=260, facecolors='none',
                   edgecolors='k', linewidths=1.5, label='the pick')  # fmt: skip
    ax.set_xlabel('reach margin over the task [%] (larger is better)')
    ax.set_ylabel('mass [kg] (smaller is better)')
    ax.set_title('Feasible designs no other beats: NSGA-II against random sampling')
    ax.grid(alpha=0.3)
    ax.legend(loc='upper left', bbox_to_anchor=(1.02, 1.0), fontsize=8)
    return fig


def design_figure(spec: DesignSpec, pick: DesignEvaluation):
    """The picked design's neutral shape, members coloured by force (plan and elevations,
    :func:`tensegrity_formfind.plotting.plot_result`).
    """
    import matplotlib

    matplotlib.use('Agg')
    _, _, statics = design_statics(spec, pick.design, pick.strut, pick.cable_diameter)
    d = pick.design
    return statics.model.equilibrium.plot(
        title=f'the pick: {d.muscles} muscles, {pick.mass:.2f} kg'
    )


def summary(
    spec: DesignSpec,
    searches: dict[str, list[DesignEvaluation]],
    hypervolumes: dict[str, float],
    seconds: dict[str, float],
    pick: DesignEvaluation | None,
) -> dict:
    """The study's summary (summary.yaml), in the units its keys name."""
    return {
        'spec': spec.name,
        'designs_judged': {k: len(v) for k, v in searches.items()},
        'feasible': {k: sum(e.feasible for e in v) for k, v in searches.items()},
        'hypervolume': {k: round(float(v), 6) for k, v in hypervolumes.items()},
        'wall_time_s': {k: round(float(v), 1) for k, v in seconds.items()},
        'pick': None
        if pick is None
        else {
            'design': pick.design.describe(),
            'muscles': pick.design.muscles,
            'mass_kg': round(pick.mass, 4),
            'margin': round(pick.margin, 4),
            'stiffness_N_per_m': [round(k, 1) for k in pick.stiffness],
            'operating_pressure_Pa': round(pick.operating_pressure, 1),
        },
        'task': {
            'reach': {k: list(v) for k, v in spec.task.reach.items()},
            'loads_N': {k: list(v) for k, v in spec.task.loads.items()},
            'stiffness_N_per_m': dict(spec.task.stiffness),
        },
    }

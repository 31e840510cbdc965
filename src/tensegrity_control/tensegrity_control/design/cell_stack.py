"""A family of designs: the thesis's cells stacked along the span, resized and re-shaped,
with muscles placed cell by cell (thesis 8.2: "the basic tensegrity configuration may
need to be resized and its aspect ratio may need to be adjusted. It may be necessary to
redistribute actuators and/or re-stack tensegrity unit cells").

The cells are :func:`tensegrity_formfind.lattice.cell_structure`'s (the rig's: struts
along the cube axes, cables along the body diagonals), scaled along each axis: the span
per cell along y (``cell_length``, the rig's 462.7 mm), the A-B strut along z (``chord``,
the rig's 654.4 mm) and the zig-zag's width along x (``thickness``, the rig's 462.7 mm).
An affine map keeps every force density of a self-stress in equilibrium
(``sum w_ij A (x_j - x_i) = A sum w_ij (x_j - x_i) = 0``), so each scaled cell can still
be prestressed; its stability is not kept, and every design's is checked.

Each cell's four crossing diagonals (A_kC_k+1, B_kC_k+1, C_kA_k+1, C_kB_k+1: the rig's
muscles in its bottom cell) hold muscles by the cell's placement: none, the pair from
A_k and B_k, the pair from C_k, or all four. Layer 0 is fixed (the root), gravity is -y
and the last layer is the tip plate. SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tensegrity_formfind.lattice import cell_structure
from tensegrity_formfind.structure import Structure

__all__ = ['PLACEMENTS', 'CellStackDesign', 'cell_stack', 'longest_strut', 'muscle_labels']

#: A cell's muscle placements: which of its four crossing diagonals are muscles.
PLACEMENTS = ('none', 'pair_ab', 'pair_c', 'all')
#: The base lattice's spans along x (width), y (cell) and z (A-B strut) at unit spacing.
_UNIT_SPANS = np.array([np.sqrt(2.0), np.sqrt(2.0), 2.0])


@dataclass(frozen=True)
class CellStackDesign:
    """One design of the family (SI).

    Attributes
    ----------
    cells : int
        Cells stacked along the span (y).
    cell_length, chord, thickness : float
        The cell's span along y, its A-B strut along z, its width along x [m].
    prestress : float
        Each muscle's pull at the neutral shape, at mid-stroke [N].
    placement : tuple of str
        Per cell (root first), one of :data:`PLACEMENTS`.
    """

    cells: int
    cell_length: float
    chord: float
    thickness: float
    prestress: float
    placement: tuple[str, ...]

    def __post_init__(self):
        if self.cells < 1 or len(self.placement) != self.cells:
            raise ValueError(
                f'{self.cells} cells need one placement each, got {list(self.placement)}'
            )
        bad = [p for p in self.placement if p not in PLACEMENTS]
        if bad:
            raise ValueError(f'unknown placement(s) {bad}: known are {PLACEMENTS}')
        sizes = (self.cell_length, self.chord, self.thickness, self.prestress)
        if not all(np.isfinite(v) and v > 0 for v in sizes):
            raise ValueError(f'cell sizes and prestress must be finite and > 0, got {sizes}')

    @property
    def muscles(self) -> int:
        """How many muscles the design has."""
        return sum(len(_cell_muscles(0, p)) for p in self.placement)

    @property
    def span(self) -> float:
        """Root to tip [m]."""
        return self.cells * self.cell_length

    def describe(self) -> str:
        """One line: the design's numbers (mm, N)."""
        return (
            f'{self.cells} cell(s) of {self.cell_length * 1e3:.0f} x {self.chord * 1e3:.0f} x '
            f'{self.thickness * 1e3:.0f} mm (span x chord x thickness), '
            f'{self.muscles} muscles ({", ".join(self.placement)}), '
            f'prestress {self.prestress:.0f} N'
        )


def _cell_muscles(k: int, placement: str) -> list[str]:
    """Cell k's muscle members' labels (the lattice's one-floor labels)."""
    ab = [f'A{k}C{k + 1}', f'B{k}C{k + 1}']
    c = [f'C{k}A{k + 1}', f'C{k}B{k + 1}']
    return {'none': [], 'pair_ab': ab, 'pair_c': c, 'all': ab + c}[placement]


def muscle_labels(design: CellStackDesign) -> list[str]:
    """The design's muscle members, root cell first (the DAQ's channel order)."""
    return [m for k, p in enumerate(design.placement) for m in _cell_muscles(k, p)]


def longest_strut(design: CellStackDesign) -> float:
    """The design's longest strut [m]: the A-B strut (the chord) or one between layers
    (across the thickness and along the span).
    """
    return float(max(design.chord, np.hypot(design.thickness, design.cell_length)))


def cell_stack(
    design: CellStackDesign,
    strut_rigidity: float,
    cable_rigidity: float,
    muscle_stiffness: float,
    cable_shortening: float,
    node_size: float = 0.0,
    node_mass: float = 0.0,
    name: str = '',
) -> Structure:
    """The design's structure, ready to form-find (joints at the node centres).

    Parameters
    ----------
    design : CellStackDesign
    strut_rigidity, cable_rigidity : float
        Axial rigidity E A of every strut and cable [N]: each member's stiffness is E A over
        its own length (a scaled cell's members differ in length).
    muscle_stiffness : float
        Each muscle member's axial stiffness [N/m], for the neutral shape's form-finding
        (the plant uses its force table).
    cable_shortening : float
        How much shorter than the node-centre distance each cable rests [m] (the rig's
        0.25 mm); each muscle rests ``prestress / muscle_stiffness`` short.
    node_size, node_mass : float
        Every node's cube side [m] and mass [kg].

    Returns
    -------
    Structure
        Layer 0 fixed, gravity -y, the last layer as the tip plate (``top``).

    Examples
    --------
    >>> d = CellStackDesign(2, 0.4627, 0.6544, 0.4627, 200.0, ('all', 'none'))
    >>> s = cell_stack(d, 4.1e6 * 0.6544, 1.6e6 * 0.5667, 1e4, 2.5e-4)
    >>> int((s.kinds == 'actuated').sum()), s.actuation.top
    (4, ('A2', 'B2', 'C2'))
    """
    base = cell_structure(design.cells, 1.0, 0.0, 0.0, 1.0, 1.0, fix_layer0=True)
    scale = np.array([design.thickness, design.cell_length, design.chord]) / _UNIT_SPANS
    data = base.to_dict()
    for node in data['nodes']:
        node['position'] = (np.asarray(node['position']) * scale).tolist()
        if node_size:
            node['size'] = node_size
        if node_mass:
            node['mass'] = node_mass
    muscles = set(muscle_labels(design))
    at = {n['label']: np.asarray(n['position']) for n in data['nodes']}
    for m in data['members']:
        m.pop('offsets', None)
        length = float(np.linalg.norm(at[m['nodes'][1]] - at[m['nodes'][0]]))
        if m['label'] in muscles:
            m['kind'], m['stiffness'] = 'actuated', muscle_stiffness
            m['rest_length'] = length - design.prestress / muscle_stiffness
        elif m['kind'] == 'cable':
            m['rest_length'] = length - cable_shortening
            m['stiffness'] = cable_rigidity / length
        else:
            m['rest_length'] = length
            m['stiffness'] = strut_rigidity / length
    n = design.cells
    data.update(
        name=name or f'cell stack: {design.describe()}',
        gravity=[0.0, -9.81, 0.0],
        top=[f'A{n}', f'B{n}', f'C{n}'],
    )
    return Structure.from_dict(data)

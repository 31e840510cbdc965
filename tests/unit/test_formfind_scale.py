"""Form-finding at scale: a residual at float64 round-off is convergence, and says so."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from tensegrity_formfind.lattice import cell_structure
from tensegrity_formfind.solver import form_find, round_off_floor
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR


def _tower(cells: int) -> Structure:
    """The thesis cell stacked ``cells`` high (as bench/formfind_scaling.py builds it)."""
    s = cell_structure(
        cells, 0.1192, 0.005, 0.008 * np.sqrt(3), 2.3262e7, 8.7947e5, fix_layer0=True
    )
    rest = s.rest_lengths.copy()
    rest[~s.compressive] *= 0.999
    return replace(s, rest_lengths=rest)


def test_a_1000_cell_tower_converges_to_round_off_and_says_so():
    s = _tower(1000)  # 3,003 finite nodes, about 100 m tall
    r = form_find(s)
    assert r.converged and 'round-off' in r.message
    assert r.residual_force <= round_off_floor(s, r.positions)
    # far below the member forces: 1e-8 of them or better
    assert r.residual_force < 1e-8 * np.abs(r.members.force).max()


def test_small_structures_still_meet_the_relative_tolerance():
    r = form_find(Structure.load(STRUCTURES_DIR / 'thesis_example.yaml'))
    assert r.converged and r.message.startswith('converged in')
    assert round_off_floor(r.structure, r.positions) < 1e-9 * np.abs(r.members.force).max()

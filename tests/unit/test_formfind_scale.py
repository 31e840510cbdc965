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


def _plate(n: int) -> Structure:
    """n x n cells: the tower's cell stacked n long and n floors across, base edge fixed."""
    s = cell_structure(
        n, 0.1192, 0.005, 0.008 * np.sqrt(3), 2.3262e7, 8.7947e5, fix_layer0=True, floors=n
    )
    rest = s.rest_lengths.copy()
    rest[~s.compressive] *= 0.999
    return replace(s, rest_lengths=rest)


def test_a_plate_of_cells_is_prestressed_with_every_cable_taut_and_stable():
    # 16 x 16 cells (561 nodes, 3,264 free DOF): past the 3000 DOF where the verdict
    # switches to the sparse shift-invert; its smallest eigenvalues equal the dense ones.
    from scipy.linalg import eigvalsh

    from tensegrity_formfind.analysis import stiffness_eigenvalues

    s = _plate(16)
    assert s.num_nodes == 17 * 17 + 16 * 17
    r = form_find(s)
    assert r.converged and r.iterations <= 5
    cables = ~s.compressive
    assert not r.slack.any() and r.forces[cables].min() > 50.0  # [N]
    # every strut in compression but those between two base nodes (fixed: no load)
    a, b = s.connectivity.T
    based = s.fixed[a].all(axis=1) & s.fixed[b].all(axis=1)
    assert r.forces[s.compressive & ~based].max() < -50.0
    assert np.abs(r.forces[based & s.compressive]).max() < 1e-6
    st = stiffness_eigenvalues(r, 6)
    assert st.stable and st.verdict.startswith('stable')
    K = r.stiffness_matrix(sparse=False)
    K = 0.5 * (K + K.T)
    dense = eigvalsh(K[np.ix_(r.free, r.free)], subset_by_index=[0, 5])
    np.testing.assert_allclose(st.eigenvalues, dense, rtol=1e-6)


def test_one_floor_regenerates_the_packaged_three_cell_structure():
    # floors=1 is the one-floor generator the packaged rig_three_cell.yaml was made with
    # (its header's call): the same labels, order, kinds, geometry and supports.
    stored = Structure.load(STRUCTURES_DIR / 'rig_three_cell.yaml')
    s = cell_structure(
        3, 0.3272, 0, 0, 4.1e6, 1.6e6, actuated_cell=1, actuated_stiffness=1e4,
        node_size=0.054, node_mass=0.125971, fix_layer0=True,
    )  # fmt: skip
    assert s.node_labels == stored.node_labels and s.member_labels == stored.member_labels
    assert list(s.kinds) == list(stored.kinds)
    np.testing.assert_array_equal(s.connectivity, stored.connectivity)
    np.testing.assert_allclose(s.positions, stored.positions, atol=1e-12)
    np.testing.assert_array_equal(s.fixed, stored.fixed)
    shorter = {'cable': 0.00025, 'actuated': 0.020}
    expected = s.rest_lengths - np.array([shorter.get(k, 0.0) for k in s.kinds])
    np.testing.assert_allclose(stored.rest_lengths, expected, atol=1e-9)

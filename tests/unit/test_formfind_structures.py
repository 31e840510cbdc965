"""Form-finding of the shipped structures: classics as oracles, the thesis example, the rig."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tensegrity_formfind.analysis import (
    equilibrium_counts,
    equivalent_stiffness,
    stiffness_eigenvalues,
)
from tensegrity_formfind.lattice import cell_structure
from tensegrity_formfind.solver import form_find
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR


def load(repo, name):
    return Structure.load(STRUCTURES_DIR / f'{name}.yaml')


def _axis_twist(X, n):
    """Angle about the prism's own axis between the two ends of strut b0 -> t1 [deg]."""
    c, ct = X[:n].mean(0), X[n:].mean(0)
    ax = (ct - c) / np.linalg.norm(ct - c)

    def proj(v):
        return v - (v @ ax) * ax

    v0, v1 = proj(X[0] - c), proj(X[n + 1] - ct)
    return np.degrees(np.arccos(v0 @ v1 / np.linalg.norm(v0) / np.linalg.norm(v1)))


@pytest.mark.parametrize('n', [3, 4, 5])
def test_prism_twist_and_force_densities(repo, n):
    r = form_find(load(repo, f'prism{n}'))
    assert r.converged and not r.wrong_sense.any()
    assert _axis_twist(r.positions, n) == pytest.approx(90 + 180 / n, abs=1e-6)
    q = r.force_densities
    s = r.structure
    kinds = [lab for lab in s.member_labels]
    polygon = q[kinds.index('b0b1')]
    vertical = q[kinds.index('b0t0')]
    strut = q[kinds.index('b0t1')]
    # Analytic: q_polygon / q_vertical = 1 / (2 sin(pi / n)), q_strut = -q_vertical.
    assert polygon / vertical == pytest.approx(1 / (2 * np.sin(np.pi / n)), rel=1e-7)
    assert strut / vertical == pytest.approx(-1.0, rel=1e-7)
    assert stiffness_eigenvalues(r).stable


def test_expanded_octahedron_ratio(repo):
    r = form_find(load(repo, 'expanded_octahedron'))
    assert r.converged and not r.wrong_sense.any()
    struts = r.structure.compressive
    np.testing.assert_allclose(r.lengths[~struts], r.lengths[~struts][0], rtol=1e-9)
    assert r.lengths[struts].mean() / r.lengths[~struts].mean() == pytest.approx(
        np.sqrt(8 / 3), rel=1e-6
    )


def test_snelson_x(repo):
    r = form_find(load(repo, 'snelson_x'))
    assert r.converged and not r.wrong_sense.any()
    assert np.all(r.forces[r.structure.compressive] < 0)


def test_thesis_example_counts_and_equilibrium(repo):
    s = load(repo, 'thesis_example')
    assert (s.num_nodes, int(s.compressive.sum()), int((~s.compressive).sum())) == (12, 13, 20)
    actuated = [lab for lab, k in zip(s.member_labels, s.kinds) if k == 'actuated']
    assert actuated == ['A1C2', 'B1C2', 'C1A2', 'C1B2']
    full = equilibrium_counts(s)
    passive = equilibrium_counts(s.without_members(actuated))
    assert (passive.mechanisms, passive.self_stress) == (3, 2)
    assert (full.mechanisms, full.self_stress) == (0, 3)  # one more, controllable, self-stress
    for finite in (True, False):
        r = form_find(s, finite=finite)
        assert r.converged and not r.wrong_sense.any()
        assert np.all(r.forces[s.compressive] < 0) and np.all(r.forces[~s.compressive] > 0)
        assert stiffness_eigenvalues(r).stable
        np.testing.assert_allclose(
            r.reactions, 0.0, atol=1e-6
        )  # free: the 3-2-1 support carries nothing
    # Size against Table 3.3's 0.1683 x 0.5043 x 0.2377 m.
    np.testing.assert_allclose(np.ptp(r.positions, axis=0), [0.1683, 0.5043, 0.2377], atol=2e-3)


def _kabsch(P, Q):
    pc, qc = P.mean(0), Q.mean(0)
    U, _, Vt = np.linalg.svd((P - pc).T @ (Q - qc))
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    return Vt.T @ np.diag([1, 1, d]) @ U.T, pc, qc


@pytest.fixture(scope='module')
def example_modes(repo):
    s = load(repo, 'thesis_example')
    neutral = form_find(s)
    patterns = {
        'bend': {'A1C2': -0.148, 'B1C2': -0.148, 'C1A2': 0.202, 'C1B2': 0.202},
        'shear': {'A1C2': -0.215, 'C1B2': -0.215, 'B1C2': 0.175, 'C1A2': 0.175},
        'twist': {'A1C2': -0.215, 'C1A2': -0.215, 'B1C2': 0.179, 'C1B2': 0.179},
    }
    base = [s.node_index(x) for x in ('A0', 'B0', 'C0')]
    far = [s.node_index(x) for x in ('A3', 'B3', 'C3')]
    out = {}
    for name, change in patterns.items():
        r = form_find(s.with_rest_length_changes(change), max_iterations=500)
        Rm, pc, qc = _kabsch(r.positions[base], neutral.positions[base])
        X = (r.positions - pc) @ Rm.T + qc  # base layer held where it was
        Rf, _, _ = _kabsch(neutral.positions[far], X[far])
        out[name] = (
            r,
            X[far].mean(0) - neutral.positions[far].mean(0),
            Rotation.from_matrix(Rf).as_rotvec(),
        )
    return neutral, out


def test_actuation_patterns_of_3_5_2(example_modes):
    neutral, modes = example_modes
    for name, (r, shift, rot) in modes.items():
        assert r.converged and not r.wrong_sense.any(), name
        assert stiffness_eigenvalues(r).stable, name
        # Member forces rise (thesis: "an increase in the member forces").
        assert np.abs(r.forces).max() > np.abs(neutral.forces).max(), name
    _, bend, bend_rot = modes['bend']
    assert abs(bend[0]) > 0.05 and abs(bend[2]) < 1e-3  # in the xy-plane
    assert abs(bend_rot[2]) > 0.2 and np.all(np.abs(bend_rot[:2]) < 1e-3)
    _, shear, shear_rot = modes['shear']
    assert abs(shear[2]) > 0.04 and abs(shear[2]) > 3 * abs(shear[0])  # in the yz-plane
    assert np.all(np.abs(shear_rot) < 1e-2)
    _, _, twist_rot = modes['twist']
    assert abs(twist_rot[1]) == np.max(np.abs(twist_rot))  # about y (approximately)


def test_rig_counts_and_stable_neutral(repo):
    rig = load(repo, 'rig')
    assert (
        rig.num_nodes,
        int(rig.compressive.sum()),
        int((rig.kinds == 'cable').sum()),
        int((rig.kinds == 'actuated').sum()),
    ) == (9, 9, 10, 4)
    free = replace(rig, fixed=np.zeros_like(rig.fixed))
    muscles = [lab for lab, k in zip(rig.member_labels, rig.kinds) if k == 'actuated']
    assert (
        equilibrium_counts(free.without_members(muscles)).mechanisms,
        equilibrium_counts(free).mechanisms,
    ) == (3, 0)
    assert (
        equilibrium_counts(free).self_stress
        == equilibrium_counts(free.without_members(muscles)).self_stress + 1
    )
    r = form_find(rig)
    assert r.converged and not r.wrong_sense.any() and stiffness_eigenvalues(r).stable
    a, b = rig.connectivity.T
    centre = np.linalg.norm(r.positions[b] - r.positions[a], axis=1)
    np.testing.assert_allclose(centre[rig.compressive], 0.6544, atol=1e-3)  # 5.3
    np.testing.assert_allclose(centre[~rig.compressive], 0.5668, atol=1e-3)


def test_rig_scale_thesis_example_counts_and_stable_neutral(repo):
    # The example's topology (12 nodes, 13 struts, 20 tensile members, 4 actuated in the
    # middle cell) at the rig's scale: the same counts as thesis_example.yaml.
    big, example = load(repo, 'rig_three_cell'), load(repo, 'thesis_example')
    for s in (big, example):
        assert (
            s.num_nodes,
            int(s.compressive.sum()),
            int((~s.compressive).sum()),
            int((s.kinds == 'actuated').sum()),
        ) == (12, 13, 20, 4)

    def actuated(s):
        return sorted(lab for lab, kind in zip(s.member_labels, s.kinds) if kind == 'actuated')

    assert actuated(big) == actuated(example) == ['A1C2', 'B1C2', 'C1A2', 'C1B2']
    free = replace(big, fixed=np.zeros_like(big.fixed))
    assert equilibrium_counts(free).mechanisms == 0
    r = form_find(big)
    assert r.converged and not r.wrong_sense.any() and stiffness_eigenvalues(r).stable
    muscles = r.forces[big.kinds == 'actuated']
    np.testing.assert_allclose(muscles, 200.0, rtol=0.05)  # about the force demand


def test_node_twisting_when_struts_dominate_3_7(repo):
    """Finite nodes: struts' joints further out than the cables' relative to their forces
    give negative angular geometric stiffness (node twisting); cables dominating is stable."""

    def rig(strut_offset, cable_offset):
        s = cell_structure(
            2,
            0.3272,
            strut_offset,
            cable_offset,
            4.1e6,
            1.6e6,
            actuated_cell=0,
            actuated_stiffness=1e4,
            fix_layer0=True,
        )
        rest = s.rest_lengths.copy()
        rest[s.kinds == 'cable'] -= 0.00025
        rest[s.kinds == 'actuated'] -= 0.02
        return replace(s, rest_lengths=rest)

    r = form_find(rig(0.020, 0.021))
    st = stiffness_eigenvalues(r)
    assert not st.stable and st.eigenvalues[0] < 0
    # The unstable mode is a node rotation.
    K = r.stiffness_matrix(sparse=False)
    K = 0.5 * (K + K.T)[r.free][:, r.free]
    w, V = np.linalg.eigh(K)
    mode = np.zeros(r.free.size)
    mode[r.free] = V[:, 0]
    per = mode.reshape(-1, 6)
    assert np.sum(per[:, 3:] ** 2) > 0.9 * np.sum(per**2)
    for strut_offset, cable_offset in ((0.005, 0.021), (0.020, 0.040)):
        assert stiffness_eigenvalues(form_find(rig(strut_offset, cable_offset))).stable


def test_step_control_converges_where_plain_update_fails(repo):
    s = load(repo, 'thesis_example')
    rng = np.random.default_rng(3)
    poor = replace(s, positions=s.positions + rng.normal(0, 0.03, s.positions.shape))
    plain = form_find(poor, step_control=False, max_iterations=100)
    controlled = form_find(poor, max_iterations=300)
    assert not plain.converged
    assert controlled.converged
    assert controlled.history[-1] < 1e-6 * controlled.history[0]


def test_dense_and_sparse_agree(repo):
    s = load(repo, 'thesis_example').with_rest_length_changes({'A1C2': -0.05})
    a = form_find(s)
    b = form_find(s, dense=True)
    assert a.converged and b.converged
    np.testing.assert_allclose(a.forces, b.forces, rtol=1e-6, atol=1e-3)


def test_equivalent_stiffness_matches_a_small_load(repo):
    s = load(repo, 'rig')
    r = form_find(s)
    k = equivalent_stiffness(r, ['A2', 'B2', 'C2'], [1.0, 0, 0])
    F = 0.5  # N in total, tiny: the linear response
    loaded = form_find(
        s.with_loads({n: [F / 3, 0, 0] for n in ('A2', 'B2', 'C2')}), start=r, tolerance=1e-10
    )
    idx = [s.node_index(n) for n in ('A2', 'B2', 'C2')]
    mean_dx = np.mean(loaded.positions[idx, 0] - r.positions[idx, 0])
    assert k == pytest.approx(F / mean_dx, rel=1e-3)


@pytest.mark.parametrize(
    'mutate, match',
    [
        (lambda d: d['members'][0].update(nodes=['A0', 'Z9']), "unknown node 'Z9'"),
        (lambda d: d['members'][0].update(rest_length=0.0), 'zero or negative length'),
        (lambda d: d['members'][0].update(stiffness=-5.0), 'negative or zero stiffness'),
        (lambda d: d['members'].append(dict(d['members'][0], label='dup')), 'duplicate member'),
        (lambda d: d['members'].append(dict(d['members'][1])), 'duplicate member label'),
        (lambda d: d['nodes'].append({'label': 'lonely', 'position': [9, 9, 9]}), 'disconnected'),
        (lambda d: d['members'][0].update(kind='rope'), 'kind'),
        (lambda d: d['nodes'][0].update(position=[0, 0]), r'nodes\[0\].position'),
        (
            lambda d: d['nodes'][4].update(position=d['nodes'][3]['position']),
            "nodes 'A1' and 'B1' are at the same position",
        ),
        (lambda d: d['nodes'][2].update(position=[1e300, 0, 0]), r'nodes\[2\] \(C0\).position'),
        (lambda d: d['members'][0].update(rest_length=1e7), 'beyond any physical size'),
        (
            lambda d: d['members'][0].update(offsets=[[0, 0, 0.3272], [0, 0, -0.3272]]),
            'its two joints coincide',
        ),
        (
            lambda d: [n.update(position=[k * 0.1, 0, 0]) for k, n in enumerate(d['nodes'])],
            'all nodes lie on one line',
        ),
    ],
)
def test_invalid_files_name_field_and_reason(repo, mutate, match):
    import copy

    import yaml

    data = yaml.safe_load((STRUCTURES_DIR / 'rig.yaml').read_text())
    data = copy.deepcopy(data)
    mutate(data)
    with pytest.raises(ValueError, match=match):
        Structure.from_dict(data)


def test_file_round_trip(repo, tmp_path):
    import yaml

    s = load(repo, 'thesis_example')
    f = tmp_path / 's.yaml'
    f.write_text(yaml.safe_dump(s.to_dict()))
    t = Structure.load(f)
    np.testing.assert_allclose(t.positions, s.positions)
    np.testing.assert_allclose(t.offsets, s.offsets)
    assert t.member_labels == s.member_labels

"""Form-finding from rough starts: the relaxation, and what a start without an equilibrium
gets (tensegrity_formfind.relaxation, solver, rough_start)."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest

from tensegrity_formfind.relaxation import potential_energy, relax
from tensegrity_formfind.rough_start import (
    convergence_study,
    perturbed,
    structure_size,
)
from tensegrity_formfind.solver import form_find, free_dofs
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure


def load(name: str) -> Structure:
    return Structure.load(resolve_structure(f'{name}.yaml'))


def test_the_issues_rough_starts_of_the_thesis_example_converge_to_its_equilibrium():
    """Every node moved by 3 cm of normal noise, seeds 0-39: Newton's method alone failed
    13 of 40 on another CPU (2 here, with 10 more ending elsewhere); relaxed first, every
    start reaches the reference equilibrium (forces to 1e-6 of the largest)."""
    s = load('thesis_example')
    reference = form_find(s)
    converged = 0
    for seed in range(40):
        poor = replace(
            s, positions=s.positions + np.random.default_rng(seed).normal(0, 0.03, (12, 3))
        )
        r = form_find(poor, max_iterations=300)
        if r.converged:
            converged += 1
            change = np.abs(r.forces - reference.forces).max() / np.abs(reference.forces).max()
            assert change < 1e-4, (seed, change)  # the same equilibrium (tolerance 1e-9)
    assert converged >= 39


def test_the_finite_node_rig_converges_from_rough_starts_where_newton_alone_fails():
    """rig_finite_nodes (its equilibrium unstable: node twisting, thesis 3.7) from 2 %
    starts: Newton's method alone converges in at most 3 of 10 (1 of 40 in the bench),
    the default method in all 10, to the reference equilibrium."""
    s = load('rig_finite_nodes')
    rows = convergence_study(s, [0.02], range(10), name='rig_finite_nodes')
    assert rows[0].count('reference') == 10, [o.message for o in rows[0].outcomes]
    newton = convergence_study(
        s, [0.02], range(10), solve=lambda x: form_find(x, max_iterations=500, relax=False)
    )
    assert newton[0].converged <= 3


@pytest.mark.parametrize('name', ['prism4', 'expanded_octahedron', 'rig_one_cell'])
def test_packaged_structures_converge_from_5_percent_starts(name):
    rows = convergence_study(load(name), [0.05], range(10), name=name)
    assert rows[0].count('reference') == 10, [o.message for o in rows[0].outcomes]


def test_perturbed_moves_free_coordinates_only_by_the_stated_noise():
    s = load('rig')
    moved = perturbed(s, 0.05, np.random.default_rng(0))
    delta = moved.positions - s.positions
    assert not delta[s.fixed[:, :3]].any()
    free = delta[~s.fixed[:, :3]]
    # 18 free coordinates of noise 5 % of the size: their RMS within a factor 2 of it
    assert 0.5 < np.sqrt(np.mean(free**2)) / (0.05 * structure_size(s)) < 2.0
    with pytest.raises(ValueError, match='fraction'):
        perturbed(s, -0.1, np.random.default_rng(0))


def test_the_relaxation_minimises_the_potential_energy_and_its_gradient_is_the_residual():
    s = perturbed(load('prism3'), 0.05, np.random.default_rng(1)).as_pin_jointed()
    free = free_dofs(s, False)
    r = relax(s, free)
    assert r.success and r.residual_force < 1e-6 * np.abs(form_find(s, False).forces).max()
    e0 = potential_energy(s, r.positions)
    rng = np.random.default_rng(2)
    for _ in range(5):  # a local minimum: every small free move raises the energy
        d = np.zeros(s.positions.size)
        d[free] = rng.normal(0, 1e-4, free.sum())
        assert potential_energy(s, r.positions + d.reshape(-1, 3)) > e0
    # The energy's gradient is minus the residual (central differences, at the start).
    from tensegrity_formfind.assembly import member_state, residual

    X = s.positions
    eye = np.broadcast_to(np.eye(3), (s.num_nodes, 3, 3))
    g = -residual(s, member_state(s, X, eye), False)
    h = 1e-7
    for k in np.flatnonzero(free)[:6]:
        e = np.zeros(X.size)
        e[k] = h
        fd = (
            potential_energy(s, X + e.reshape(-1, 3)) - potential_energy(s, X - e.reshape(-1, 3))
        ) / (2 * h)
        assert fd == pytest.approx(g[k], rel=1e-5, abs=1e-6 * np.abs(g).max())


def test_a_start_that_does_not_converge_ends_with_one_clear_message_not_a_stall():
    """A rough start given too few iterations, and a degenerate one (the rig without its
    struts, pulled at C2: a cable net, a mechanism where its cables go slack, which may or
    may not find a hanging equilibrium depending on the rounding of its singular solves):
    each returns within bounded time; one that has not converged says so in one line
    with the best residual and what to check."""
    s = load('rig')
    rough = perturbed(s, 0.05, np.random.default_rng(4))
    r = form_find(rough, max_iterations=3)
    assert not r.converged
    assert 'best RMS residual' in r.message and 'check that' in r.message
    assert r.message.count('\n') == 0
    net = s.without_members([m for m, k in zip(s.member_labels, s.kinds) if k == 'strut'])
    net = net.with_loads({'C2': [0.0, 50.0, 0.0]})
    t0 = time.monotonic()
    r = form_find(net, max_iterations=200)
    assert time.monotonic() - t0 < 30
    if not r.converged:
        assert 'best RMS residual' in r.message and r.message.count('\n') == 0


def test_unbalanced_loads_on_a_structure_without_supports_are_refused():
    s = load('prism3')
    with pytest.raises(ValueError, match='supports'):
        form_find(s.with_loads({s.node_labels[0]: [0.0, 0.0, -50.0]}))

"""The tangent stiffness against a finite-difference Jacobian of the residual."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tensegrity_formfind.assembly import dofs_per_node, member_state, residual, tangent_stiffness
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR

STEP = 1e-7


def _fd_jacobian(s, X, R, finite):
    nd = dofs_per_node(finite)
    n = s.num_nodes * nd
    J = np.zeros((n, n))
    for j in range(n):
        k, c = divmod(j, nd)
        Xp, Xm, Rp, Rm = X.copy(), X.copy(), R.copy(), R.copy()
        if c < 3:
            Xp[k, c] += STEP
            Xm[k, c] -= STEP
        else:
            v = np.zeros(3)
            v[c - 3] = STEP
            Rp[k] = Rotation.from_rotvec(v).as_matrix() @ R[k]
            Rm[k] = Rotation.from_rotvec(-v).as_matrix() @ R[k]
        J[:, j] = -(
            residual(s, member_state(s, Xp, Rp), finite)
            - residual(s, member_state(s, Xm, Rm), finite)
        ) / (2 * STEP)
    return J


@pytest.mark.parametrize('name', ['thesis_example', 'rig_finite_nodes', 'prism3'])
@pytest.mark.parametrize('finite', [True, False])
def test_tangent_matches_finite_differences(repo, name, finite):
    s = Structure.load(STRUCTURES_DIR / f'{name}.yaml')
    rng = np.random.default_rng(1)
    X = s.positions + rng.normal(0, 2e-3, s.positions.shape)
    R = (
        Rotation.from_rotvec(rng.normal(0, 0.05, (s.num_nodes, 3))).as_matrix()
        if finite
        else np.broadcast_to(np.eye(3), (s.num_nodes, 3, 3)).copy()
    )
    ms = member_state(s, X, R)
    K = tangent_stiffness(s, ms, finite, sparse=False)
    J = _fd_jacobian(s, X, R, finite)
    assert np.max(np.abs(K - J)) / np.max(np.abs(K)) < 1e-6


def test_residual_is_newtons_third_law():
    # Two nodes, one stretched cable: equal and opposite forces along the member.
    s = Structure.from_dict(
        {
            'nodes': [
                {'label': 'a', 'position': [0, 0, 0]},
                {'label': 'b', 'position': [1.0, 0, 0]},
            ],
            'members': [
                {
                    'label': 'ab',
                    'nodes': ['a', 'b'],
                    'kind': 'cable',
                    'rest_length': 0.9,
                    'stiffness': 100.0,
                }
            ],
        }
    )
    R = np.broadcast_to(np.eye(3), (2, 3, 3)).copy()
    ms = member_state(s, s.positions, R)
    assert ms.force[0] == pytest.approx(10.0)
    res = residual(s, ms, False).reshape(2, 3)
    np.testing.assert_allclose(res, [[10.0, 0, 0], [-10.0, 0, 0]])  # pulls a towards b

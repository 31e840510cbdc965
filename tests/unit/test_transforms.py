import numpy as np
import pytest

from tensegrity_control.law.transforms import Transforms, rig_transforms


def test_rig_transforms_as_thesis():
    t = rig_transforms()
    np.testing.assert_allclose(t.C, t.P.T)
    np.testing.assert_allclose(t.D, 4 * t.Q.T)
    np.testing.assert_allclose(t.Q @ np.full(4, 200.0), [200.0])  # mean force
    # P's rows are orthonormal, so C = P^T maps back exactly: P C = I.
    np.testing.assert_allclose(t.P @ t.C, np.eye(3), atol=1e-15)
    # The force loop's common mode is invisible to the position loops.
    np.testing.assert_allclose(t.P @ t.D, np.zeros((3, 1)), atol=1e-15)


def test_workspace_errors_of_thesis_6_6_2_map_to_actuator_space():
    # 0.54 / 0.65 / 0.75 mm in bend / shear / twist -> 0.27 / 0.325 / 0.375 mm per muscle.
    t = rig_transforms()
    for dof, (ew, ea) in enumerate([(0.54, 0.27), (0.65, 0.325), (0.75, 0.375)]):
        e = np.zeros(3)
        e[dof] = ew
        np.testing.assert_allclose(np.abs(t.C @ e), ea)


def test_shapes_checked():
    P = np.ones((3, 4))
    with pytest.raises(ValueError, match='C must be 4 x 3'):
        Transforms(P, np.ones((3, 4)), np.ones((1, 4)), np.ones((4, 1)))
    with pytest.raises(ValueError, match='Q must be 1 x 4'):
        Transforms(P, P.T, np.ones((2, 4)), np.ones((4, 1)))
    with pytest.raises(ValueError, match='num_dofs'):
        Transforms(np.ones((4, 4)), np.ones((4, 4)), np.ones((0, 4)), np.ones((4, 0)))
    with pytest.raises(ValueError, match='non-finite'):
        Transforms(P * np.nan, P.T, np.ones((1, 4)), np.ones((4, 1)))


def test_general_a_and_d_from_config():
    # Two antagonistic actuators: one position DOF, one force loop (thesis 4.2).
    t = Transforms.from_config({'P': [[0.5, -0.5]], 'Q': [[0.5, 0.5]]})
    assert (t.num_actuators, t.num_dofs, t.num_forces) == (2, 1, 1)
    np.testing.assert_allclose(t.C, [[0.5], [-0.5]])
    np.testing.assert_allclose(t.D, [[1.0], [1.0]])


def test_flat_config_needs_sizes():
    with pytest.raises(ValueError, match='num_actuators'):
        Transforms.from_config({'P': [1, 2, 3, 4], 'Q': [1, 1]})
    t = Transforms.from_config(
        {'P': [0.5, -0.5], 'Q': [0.5, 0.5], 'num_actuators': 2, 'num_dofs': 1}
    )
    assert t.P.shape == (1, 2)

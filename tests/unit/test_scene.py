"""The scene a viewer draws (tensegrity_formfind.scene): segments per kind, force colours."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from tensegrity_formfind.plotting import CMAP
from tensegrity_formfind.scene import KIND_THICKNESS, force_colours, scene_lines


def test_force_colours_run_from_blue_compression_through_white_to_red_tension():
    cmap = plt.get_cmap(CMAP)
    c = force_colours([-450.0, 0.0, 450.0, 900.0, -900.0, 225.0], 450.0)
    assert c[0] == pytest.approx(cmap(0.0)) and c[2] == pytest.approx(cmap(1.0))
    assert c[1] == pytest.approx(cmap(0.5))
    assert c[3] == pytest.approx(cmap(1.0)) and c[4] == pytest.approx(cmap(0.0))  # clipped
    assert c[5] == pytest.approx(cmap(0.75))
    assert c[2][0] > c[2][2] and c[0][2] > c[0][0]  # red, blue
    with pytest.raises(ValueError, match='positive'):
        force_colours([1.0], 0.0)


def test_segments_per_kind_join_each_members_nodes_in_its_colour():
    X = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    starts, ends = [0, 1, 2, 0], [1, 2, 3, 3]
    kinds = ['cable', 'strut', 'actuated', 'cable']
    forces = [10.0, -20.0, 30.0, 40.0]
    lines = scene_lines(X, starts, ends, kinds, forces, 40.0)
    assert [ln.kind for ln in lines] == ['strut', 'cable', 'actuated']
    by = {ln.kind: ln for ln in lines}
    assert by['cable'].points.tolist() == X[[0, 1, 0, 3]].tolist()
    assert by['strut'].points.tolist() == [X[1].tolist(), X[2].tolist()]
    expected = force_colours(forces, 40.0)
    assert by['cable'].colours == pytest.approx(expected[[0, 0, 3, 3]])
    assert by['actuated'].colours == pytest.approx(expected[[2, 2]])
    assert by['actuated'].thickness == KIND_THICKNESS['actuated'] == 0.020


@pytest.mark.parametrize(
    'starts, ends, kinds, message',
    [
        ([0], [4], ['cable'], 'not one of the 4 nodes'),
        ([0], [1], ['rope'], 'unknown member kind'),
        ([0, 1], [1], ['cable'], 'one per member'),
    ],
)
def test_a_malformed_shape_is_refused(starts, ends, kinds, message):
    X = np.zeros((4, 3))
    with pytest.raises(ValueError, match=message):
        scene_lines(X, starts, ends, kinds, [1.0] * len(kinds), 10.0)

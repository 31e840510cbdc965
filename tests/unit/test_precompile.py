"""``python -m tensegrity_pneumatics.precompile``: what setup.sh runs to fill numba's cache."""

from __future__ import annotations

from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_pneumatics import precompile


def test_precompile_runs_every_kernel_on_the_rig(repo, capsys):
    assert precompile.RIG_FILE == STRUCTURES_DIR / 'rig.yaml'
    assert precompile.main([]) == 0
    assert 'numba kernels ready' in capsys.readouterr().out


def test_missing_structure_file_is_a_clear_error(tmp_path, capsys):
    assert precompile.main([str(tmp_path / 'none.yaml')]) == 2
    assert 'not found' in capsys.readouterr().err

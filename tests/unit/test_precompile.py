"""``python -m tensegrity_control.offline.precompile``: what setup.sh runs to fill the cache."""

from __future__ import annotations

import pytest

from tensegrity_control.offline import precompile as control_precompile
from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_pneumatics import precompile


def test_precompile_runs_every_kernel_on_the_rig(repo, capsys):
    assert precompile.RIG_FILE == STRUCTURES_DIR / 'rig.yaml'
    assert precompile.main([]) == 0
    assert 'numba kernels ready' in capsys.readouterr().out
    assert control_precompile.main([]) == 0  # and the control law, the compiled loop
    assert 'numba kernels ready' in capsys.readouterr().out


@pytest.mark.parametrize('module', [precompile, control_precompile])
def test_missing_structure_file_is_a_clear_error(module, tmp_path, capsys):
    assert module.main([str(tmp_path / 'none.yaml')]) == 2
    assert 'not found' in capsys.readouterr().err

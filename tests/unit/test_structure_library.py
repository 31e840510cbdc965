"""Structure files found by name, path or search path, from any working directory."""

from __future__ import annotations

import pytest

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import (
    SEARCH_PATH_VARIABLE,
    STRUCTURES_DIR,
    packaged_structures,
    resolve_structure,
)


def test_packaged_structures_load_from_any_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert {'rig.yaml', 'thesis_example.yaml', 'rig_three_cell.yaml'} <= set(packaged_structures())
    for name in ('rig.yaml', 'structures/rig.yaml', 'config/structures/rig.yaml'):
        assert resolve_structure(name) == STRUCTURES_DIR / 'rig.yaml'
    assert Structure.load(resolve_structure('rig.yaml')).num_nodes > 0


def test_working_directory_and_search_path_come_before_the_library(tmp_path, monkeypatch):
    mine = tmp_path / 'rig.yaml'
    mine.write_text((STRUCTURES_DIR / 'rig.yaml').read_text())
    monkeypatch.chdir(tmp_path)
    assert resolve_structure('rig.yaml') == mine
    assert resolve_structure('rig.yaml', from_cwd=False) == STRUCTURES_DIR / 'rig.yaml'
    other = tmp_path / 'lib'
    other.mkdir()
    (other / 'rig.yaml').write_text(mine.read_text())
    monkeypatch.setenv(SEARCH_PATH_VARIABLE, f'/nonexistent:{other}')
    assert resolve_structure('rig.yaml', from_cwd=False) == other / 'rig.yaml'


def test_a_missing_structure_names_every_place_tried(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(SEARCH_PATH_VARIABLE, str(tmp_path / 'lib'))
    with pytest.raises(FileNotFoundError) as err:
        resolve_structure('nope.yaml')
    text = str(err.value)
    for place in (
        tmp_path / 'nope.yaml',
        tmp_path / 'lib' / 'nope.yaml',
        STRUCTURES_DIR / 'nope.yaml',
    ):
        assert str(place) in text
    with pytest.raises(FileNotFoundError, match='tried: /abs/nope.yaml$'):
        resolve_structure('/abs/nope.yaml')

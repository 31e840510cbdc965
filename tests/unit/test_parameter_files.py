"""YAML 1.2 numbers, and parameter files read as a node reads them
(tensegrity_tools.parameter_files)."""

from __future__ import annotations

import textwrap

import pytest

import tensegrity_formfind.structure as structure_module
from tensegrity_formfind.structure import Structure
from tensegrity_tools.parameter_files import load_yaml, node_parameters


@pytest.mark.parametrize(
    'text, value',
    [
        ('2.0e6', 2.0e6),  # a string to YAML 1.1 (PyYAML's safe_load)
        ('1e-3', 1e-3),
        ('1e3', 1e3),
        ('-1.5E+3', -1500.0),
        ('.5', 0.5),
        ('3', 3),
        ('0x1f', 31),
        ('.inf', float('inf')),
        ("'2e6'", '2e6'),
        ('yes', True),
    ],
)
def test_numbers_load_as_yaml_1_2_reads_them(text, value):
    got = load_yaml(f'v: {text}')['v']
    assert got == value and type(got) is type(value)


def test_the_structure_formats_documented_example_loads():
    """The file format in tensegrity_formfind.structure's docstring, as written there
    (``stiffness: 2.0e6`` was a string to PyYAML's YAML 1.1 resolver)."""
    doc = structure_module.__doc__
    block = doc.split('File format (SI units; angles in radians)::')[1].split('\n\n')[1]
    text = textwrap.dedent(block).replace('node: B2', 'node: B0')  # the member's far end
    b0 = '  - {label: B0, position: [0.0, 0.0, 0.6144]}\n'
    s = Structure.load(text.replace('members:', b0 + 'members:', 1))
    assert s.stiffness[0] == 2.0e6


def test_node_parameters_merge_files_in_order_with_the_exact_name_winning(tmp_path):
    a = tmp_path / 'a.yaml'
    b = tmp_path / 'b.yaml'
    a.write_text(
        '/**:\n  ros__parameters:\n    x: 1\n    y: 2\n'
        '/tensegrity/controller:\n  ros__parameters:\n    y: 3\n'
        '/other:\n  ros__parameters:\n    z: 9\n'
    )
    b.write_text('/**/controller:\n  ros__parameters:\n    x: 1.0e1\n    g: {h: 4}\n')
    assert node_parameters([a, b], '/tensegrity/controller') == {
        'x': 10.0,
        'y': 3,
        'g.h': 4,
    }
    assert node_parameters([a], '/other') == {'x': 1, 'y': 2, 'z': 9}
    with pytest.raises(ValueError, match='cannot read'):
        node_parameters([tmp_path / 'missing.yaml'], '/n')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**: [1, 2]\n')
    with pytest.raises(ValueError, match='ros__parameters'):
        node_parameters([bad], '/n')

"""Sphinx extension: the parameter reference, generated from every node's ``PARAMETERS``.

At ``builder-inited`` it writes ``reference/parameters.md`` (not in git): one table per node
executable (the console scripts ``<pkg>.nodes:<name>_main``), with each parameter's
default, unit, range, whether it is read-only and its description, exactly as the node
declares them (:class:`tensegrity_tools.ros_parameters.ParameterSpec`), so the reference
cannot drift from the code.
"""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points
from pathlib import Path

OUT = Path('reference') / 'parameters.md'


def node_modules() -> dict[str, str]:
    """Node executable -> the module it runs, from the installed entry points."""
    found = {}
    for ep in entry_points(group='console_scripts'):
        if ep.value.startswith('tensegrity_') and '.nodes:' in ep.value:
            found[ep.name] = ep.load().node_module
    return dict(sorted(found.items()))


def _cell(value) -> str:
    return str(value).replace('|', '\\|').replace('\n', ' ')


def node_table(executable: str, module_name: str) -> str:
    """The Markdown section of one node."""
    module = importlib.import_module(module_name)
    summary = (module.__doc__ or '').strip().split('\n\n')[0].replace('\n', ' ')
    rows = [
        f'## `{executable}`',
        '',
        f'{summary} (`{module_name}`)',
        '',
        '| parameter | default | unit | range | read-only | what |',
        '|---|---|---|---|---|---|',
    ]
    for name, spec in module.PARAMETERS.items():
        limits = '' if spec.limits is None else f'[{spec.limits[0]:g}, {spec.limits[1]:g}]'
        default = repr(spec.default) if isinstance(spec.default, str) else spec.default
        rows.append(
            f'| `{name}` | `{_cell(default)}` | {spec.unit} | {limits} | '
            f'{"yes" if spec.read_only else "no"} | {_cell(spec.description)} |'
        )
    return '\n'.join(rows) + '\n'


def write_reference(app) -> None:
    """Write ``reference/parameters.md`` under the source directory."""
    tables = [node_table(exe, module) for exe, module in node_modules().items()]
    text = '\n'.join(
        [
            '# Parameters of every node',
            '',
            'Generated from each node\'s `PARAMETERS` table when the documentation is built',
            '(`docs/_ext/parameter_reference.py`). SI units; `ros2 param describe` and',
            '`NODE --help` print the same. Read-only parameters are set at start-up only',
            '(`--ros-args -p name:=value` or a parameter file under `config/`).',
            '',
            *tables,
        ]
    )
    path = Path(app.srcdir) / OUT
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def setup(app):
    """Register the generator with Sphinx."""
    app.connect('builder-inited', write_reference)
    return {'parallel_read_safe': True, 'parallel_write_safe': True}

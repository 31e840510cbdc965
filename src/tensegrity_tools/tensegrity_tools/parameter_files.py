"""ROS 2 parameter files read as a node would read them, without ROS.

A parameter file (``--params-file``) maps node names to ``ros__parameters``::

    /**:                          # every node
      ros__parameters:
        position_tolerance: 0.0004
    /tensegrity/controller:       # one node, by its fully qualified name
      ros__parameters:
        P: [...]

A key is a node's fully qualified name, where ``*`` stands for one name token and ``**``
for any number of them (``/**`` matches every node; a key without a leading ``/`` is
taken from the root, as rcl does). Nested mappings under ``ros__parameters`` are
parameter namespaces (``a: {b: 1}`` is ``a.b``). Files given later override earlier ones,
and within a file a key that names the node exactly overrides a wildcard, as for
``--params-file`` given twice.

Numbers are read as YAML 1.2 reads them (``2.0e6``, ``1e-3`` are floats), as rcl does:
:func:`load_yaml` is the project's one YAML loader for files users write.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

__all__ = ['load_yaml', 'node_parameters', 'YAML12Loader']


class YAML12Loader(getattr(yaml, 'CSafeLoader', yaml.SafeLoader)):  # type: ignore[misc]
    """PyYAML's safe loader with YAML 1.2's floats (PyYAML follows YAML 1.1, where
    ``2.0e6`` and ``1e-3``, without a sign after the ``e`` or without a dot, are strings).
    """


# YAML 1.2 core schema floats: [-+]? ( \. [0-9]+ | [0-9]+ ( \. [0-9]* )? ) ( [eE] [-+]? [0-9]+ )?
# plus .inf and .nan; PyYAML's own pattern (YAML 1.1) kept for the sexagesimal and _ forms.
_FLOAT_12 = re.compile(
    r'''^(?:[-+]?(?:\.[0-9]+|[0-9][0-9_]*(?:\.[0-9_]*)?)(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$''',
    re.X,
)
YAML12Loader.yaml_implicit_resolvers = {
    key: [(tag, rx) for tag, rx in rules if tag != 'tag:yaml.org,2002:float']
    for key, rules in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
YAML12Loader.add_implicit_resolver('tag:yaml.org,2002:float', _FLOAT_12, list('-+0123456789.'))
# An integer stays an integer: resolvers are tried in order, and int's comes first.
for _first, _rules in YAML12Loader.yaml_implicit_resolvers.items():
    _rules.sort(key=lambda r: r[0] != 'tag:yaml.org,2002:int')


def load_yaml(text: str) -> Any:
    """Parse YAML text with YAML 1.2's numbers (:class:`YAML12Loader`).

    Raises
    ------
    yaml.YAMLError
        For text that is not YAML.

    Examples
    --------
    >>> load_yaml('stiffness: 2.0e6')
    {'stiffness': 2000000.0}
    """
    return yaml.load(text, Loader=YAML12Loader)


def _pattern(key: str) -> re.Pattern:
    key = key if key.startswith('/') else '/' + key
    parts = []
    for token in re.split(r'(/\*\*|\*)', key):
        if token == '/**':
            parts.append(r'(?:/[^/]+)*')
        elif token == '*':
            parts.append(r'[^/]*')
        else:
            parts.append(re.escape(token))
    return re.compile(''.join(parts) + '$')


def _flatten(params: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, value in params.items():
        if isinstance(value, Mapping):
            out.update(_flatten(value, f'{prefix}{name}.'))
        else:
            out[f'{prefix}{name}'] = value
    return out


def node_parameters(paths: Iterable[str | Path], node: str) -> dict[str, Any]:
    """The parameters that ``paths`` (in order) give the node ``node``.

    Parameters
    ----------
    paths : iterable of path
        Parameter files, later overriding earlier.
    node : str
        The node's fully qualified name, e.g. ``/tensegrity/controller``.

    Raises
    ------
    ValueError
        A file that cannot be read, is not YAML, or is not a parameter file (the message
        names the file and what is wrong).
    """
    fqn = node if node.startswith('/') else '/' + node
    merged: dict[str, Any] = {}
    for path in paths:
        try:
            data = load_yaml(Path(path).read_text())
        except OSError as exc:
            raise ValueError(f'cannot read parameter file {path}: {exc.strerror}') from exc
        except yaml.YAMLError as exc:
            raise ValueError(f'parameter file {path} is not valid YAML: {exc}') from exc
        if not isinstance(data, Mapping):
            raise ValueError(f'parameter file {path}: expected a mapping of node names')
        matches = [(k, v) for k, v in data.items() if _pattern(str(k)).match(fqn)]
        matches.sort(key=lambda kv: '*' not in str(kv[0]))  # the exact name last: it wins
        for key, entry in matches:
            if not isinstance(entry, Mapping) or not isinstance(
                entry.get('ros__parameters', {}), Mapping
            ):
                raise ValueError(f'parameter file {path}: {key}: expected ros__parameters')
            merged.update(_flatten(entry.get('ros__parameters') or {}))
    return merged

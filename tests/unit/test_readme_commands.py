"""Every command in the READMEs' and docs' bash blocks runs as written.

Each line (continuations joined) is checked without running the graph:

- our command-line tools: their argument parser accepts the arguments (parsed in-process,
  then stopped before anything runs);
- our nodes (directly, or through ``ros2 run``): every ``-p name:=value`` names a declared
  parameter, and every ``--params-file`` exists;
- ``ros2 topic pub`` / ``ros2 service call`` / ``tensegrity-topic pub|call``: the type
  exists and the YAML fills its fields.
"""

from __future__ import annotations

import argparse
import importlib
import re
import shlex
from importlib.metadata import entry_points
from pathlib import Path

import pytest
import yaml

from tensegrity_tools.messages import data_to_message, import_type
from tensegrity_tools.processes import node_executables

REPO = Path(__file__).resolve().parents[2]
DOCS = [
    REPO / 'README.md',
    *sorted(p for p in (REPO / 'docs').rglob('*.md') if '_build' not in p.parts),
    *sorted(REPO.glob('src/*/README.md')),
    REPO / 'bench' / 'README.md',
]
NODES = node_executables()
SCRIPTS = {
    ep.name: ep.value
    for ep in entry_points(group='console_scripts')
    if ep.value.startswith('tensegrity_')
}


def _inline_command(text: str) -> bool:
    """An inline span that is a whole command of ours, not a usage line or a mention."""
    words = text.split()
    if len(words) < 3 or words[0] not in SCRIPTS or re.search(r'[|\[\]<>]|\.\.\.', text):
        return False
    return not any(w.isupper() and len(w) > 1 for w in words) and '/' not in words[1]


def _commands() -> list[tuple[str, str]]:
    found = []
    for doc in DOCS:
        if not doc.exists():
            continue
        text = doc.read_text()
        lines = [
            line
            for block in re.findall(r'```(?:bash|sh)\n(.*?)```', text, re.S)
            for line in block.replace('\\\n', ' ').splitlines()
        ]
        # and our commands quoted in full inline in the text (not usage lines or mentions)
        prose = re.sub(r'```.*?```', '', text, flags=re.S).replace('\n', ' ')
        lines += [c for c in re.findall(r'`([^`]+)`', prose) if _inline_command(c)]
        if True:
            for line in lines:
                try:
                    argv = shlex.split(line, comments=True)
                except ValueError:
                    continue
                if argv and (
                    argv[0] in SCRIPTS
                    or argv[:2] in (['ros2', 'topic'], ['ros2', 'run'])
                    or argv[:2] == ['ros2', 'service']
                ):
                    found.append((f'{doc.relative_to(REPO)}: {line.strip()[:80]}', line))
    return found


class _Parsed(Exception):
    def __init__(self, namespace):
        super().__init__()
        self.namespace = namespace


#: Checks a CLI makes after parsing, before it does anything: run them too.
AFTER_PARSING = {'tensegrity-demand': 'tensegrity_control.cli.demand_cli:build_signal'}


def _check_cli(monkeypatch, argv: list[str]) -> None:
    original = argparse.ArgumentParser.parse_args

    def parse_then_stop(self, args=None, namespace=None):
        raise _Parsed(original(self, args, namespace))

    monkeypatch.setattr(argparse.ArgumentParser, 'parse_args', parse_then_stop)
    module, _, func = SCRIPTS[argv[0]].partition(':')
    main = getattr(importlib.import_module(module), func)
    with pytest.raises(_Parsed) as parsed:
        main(argv[1:])
    if argv[0] in AFTER_PARSING:
        module, _, func = AFTER_PARSING[argv[0]].partition(':')
        getattr(importlib.import_module(module), func)(parsed.value.namespace)


def _node_module(script: str):
    """The module a node's console script runs (its entry point is a lazy_main)."""
    package, _, name = SCRIPTS[script].partition(':')
    return importlib.import_module(getattr(importlib.import_module(package), name).node_module)


def _check_node(argv: list[str]) -> None:
    module = _node_module(argv[0])
    known = set(module.PARAMETERS) | {'use_sim_time'}
    for flag, value in zip(argv, argv[1:]):
        if flag == '-p':
            name = value.split(':=', 1)[0]
            assert name in known, f'{argv[0]} has no parameter {name!r}'
        elif flag == '--params-file':
            assert (REPO / value).is_file(), f'no parameter file {value}'


def _check_message(type_name: str, text: str) -> None:
    cls = import_type(type_name)
    if '/srv/' in type_name:
        cls = cls.Request
    data_to_message(cls, yaml.safe_load(text))


def _positional(argv: list[str]) -> list[str]:
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a in ('-r', '--rate', '--times', '--count', '--timeout'):
            skip = True
        elif not a.startswith('-'):
            out.append(a)
    return out


@pytest.mark.parametrize('where, line', _commands(), ids=[w for w, _ in _commands()])
def test_the_command_runs_as_written(monkeypatch, where, line):
    argv = shlex.split(line, comments=True)
    if argv[:2] == ['ros2', 'run']:
        argv = argv[3:]  # ros2 run PACKAGE EXECUTABLE ...
        assert argv[0] in SCRIPTS, f'no executable {argv[0]}'
    if argv[:2] in (['ros2', 'topic'], ['ros2', 'service']):
        if argv[2] in ('pub', 'call'):
            _, type_name, text = _positional(argv[3:])[:3]
            _check_message(type_name, text)
        return
    if argv[0] in NODES:
        _check_node(argv)
        return
    _check_cli(monkeypatch, argv)
    if argv[0] == 'tensegrity-topic' and argv[1] in ('pub', 'call'):
        _, type_name, text = _positional(argv[2:])[:3]
        _check_message(type_name, text)


def test_the_readmes_have_commands_to_check():
    assert len(_commands()) > 30


def test_a_wrong_flag_is_caught(monkeypatch):
    with pytest.raises(SystemExit):
        _check_cli(monkeypatch, ['tensegrity-demand', 'square', '--kind', 'square'])
    with pytest.raises(ValueError, match='take'):
        _check_cli(monkeypatch, ['tensegrity-demand', 'square', '--bend', '2'])
    with pytest.raises(AssertionError, match='no parameter'):
        _check_node(['demand_generator', '--ros-args', '-p', 'kind:=[square]'])

"""The layout docs/explanation/architecture.md states, beyond what import-linter checks:
no import cycle between the product's modules (function-level imports included), and every
console script of tensegrity_control in its cli/ or nodes/."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / 'src'


def module_name(path: Path) -> str:
    """``src/tensegrity_x/tensegrity_x/a/b.py`` -> ``tensegrity_x.a.b``."""
    parts = path.relative_to(SRC).with_suffix('').parts[1:]
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the project modules it imports (anywhere in it)."""
    sources = {module_name(p): p for p in SRC.rglob('*.py') if p.parent.name != 'test'}
    sources = {m: p for m, p in sources.items() if m.startswith('tensegrity_')}
    graph = {}
    for name, path in sources.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                deps |= {node.module} | {f'{node.module}.{a.name}' for a in node.names}
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names}
        graph[name] = {d for d in deps if d in sources and d != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_the_cycle_check_finds_a_cycle():
    assert cycles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == [['a', 'b', 'c']]


def test_no_import_cycle_between_the_products_modules():
    graph = import_graph()
    assert len(graph) > 100  # every module was found
    assert cycles(graph) == []


def test_every_console_script_of_the_controller_is_in_cli_or_nodes():
    setup = (SRC / 'tensegrity_control/setup.py').read_text()
    targets = re.findall(r"'[\w-]+ = (tensegrity_control\.[\w.]+):\w+'", setup)
    assert len(targets) >= 9
    assert [
        t
        for t in targets
        if not t.startswith(('tensegrity_control.cli.', 'tensegrity_control.nodes'))
    ] == []

"""The rig's limits live once (tensegrity_tools.rig.limits): no literal copy in the product,
the shipped parameter files agree with them, and the status codes are the message's."""

import ast
import math
from pathlib import Path

import pytest

from tensegrity_msgs.msg import MuscleSensors
from tensegrity_tools.parameter_files import load_yaml, node_parameters
from tensegrity_tools.rig import limits

ROOT = Path(__file__).resolve().parents[2]
LIMITS_FILE = ROOT / 'src/tensegrity_tools/tensegrity_tools/rig/limits.py'
PRODUCT = sorted(p for p in (ROOT / 'src').rglob('*.py') if p != LIMITS_FILE)

#: Values distinctive enough that any literal copy in the product is one of these limits.
DISTINCTIVE = {
    'MUSCLE_NOMINAL_LENGTH': limits.MUSCLE_NOMINAL_LENGTH,
    'MAX_DISPLACEMENT': limits.MAX_DISPLACEMENT,
    'MID_STROKE_LENGTH': limits.MID_STROKE_LENGTH,
    'PRESSURE_LIMIT': limits.PRESSURE_LIMIT,
    'NODE_FAILURE_FORCE': limits.NODE_FAILURE_FORCE,
    'FORCE_LIMIT': limits.FORCE_LIMIT,
    'FORCE_LIMIT_MAX': limits.FORCE_LIMIT_MAX,
    'PLAUSIBLE_DISPLACEMENT': limits.PLAUSIBLE_DISPLACEMENT[1],
    # the two limits that once were copies: the kinematics' 700 N, the DAQ's 5.5 bar
    'the old kinematics force limit': 700.0,
    'the old DAQ pressure limit': 5.5e5,
}
#: Settings whose common values (0.01 s, 0.05 s, 100 Hz) are too ordinary to search for:
#: a parameter, field or keyword of one of these names must not be given as a number.
BY_NAME = {
    'sample_rate',
    'sample_period',
    'watchdog',
    'watchdog_timeout',
    'force_limit',
    'pressure_limit',
    'max_displacement',
    'stroke',
    'nominal_length',
    'displacement_limits',
    'stale_samples',
}


def _number(node: ast.AST) -> bool:
    return (
        isinstance(node, ast.Constant)
        and isinstance(node.value, (int, float))
        and not isinstance(node.value, bool)
    )


def literal_copies(source: str, name: str = '<string>') -> list[str]:
    """Every place in ``source`` that writes one of the rig's limits as a number."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if _number(node) and node.value != 0:
            for what, value in DISTINCTIVE.items():
                if math.isclose(node.value, value, rel_tol=1e-12):
                    found.append(f'{name}:{node.lineno}: {node.value!r} is {what}')
        if isinstance(node, ast.Dict):  # PARAMETERS = {'sample_rate': ParameterSpec(100.0, ...)}
            for key, value in zip(node.keys, node.values):
                if (
                    isinstance(key, ast.Constant)
                    and key.value in BY_NAME
                    and isinstance(value, ast.Call)
                    and value.args
                    and _number(value.args[0])
                ):
                    found.append(f'{name}:{key.lineno}: parameter {key.value} = a number')
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            if node.target.id in BY_NAME and node.value is not None and _number(node.value):
                found.append(f'{name}:{node.lineno}: field {node.target.id} = a number')
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = node.args.args + node.args.kwonlyargs
            defaults = [None] * (len(node.args.args) - len(node.args.defaults))
            defaults += node.args.defaults + node.args.kw_defaults
            for arg, default in zip(args, defaults):
                if arg.arg in BY_NAME and default is not None and _number(default):
                    found.append(f'{name}:{node.lineno}: argument {arg.arg} = a number')
        if isinstance(node, ast.keyword) and node.arg in BY_NAME and _number(node.value):
            found.append(f'{name}:{node.value.lineno}: keyword {node.arg} = a number')
        if isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name) and target.id.startswith('STATUS_'):
                    found.append(f'{name}:{node.lineno}: status code {target.id} defined again')
    return found


def test_the_scan_finds_a_planted_copy():
    """The check below can fail: each kind of copy is found in a planted snippet."""
    snippet = (
        'FORCE = 450.0\n'
        "P = {'sample_rate': ParameterSpec(100.0, 'rate')}\n"
        'class C:\n    sample_period: float = 0.01\n'
        'def f(watchdog=0.05):\n    pass\n'
        'g(pressure_limit=6e5)\n'
        'STATUS_OK = 0\n'
    )
    assert len(literal_copies(snippet)) == 7  # 6e5 counts twice: a keyword and a limit
    assert literal_copies('x = 0.01\ny = 0.05\n') == []


@pytest.mark.parametrize('path', PRODUCT, ids=lambda p: str(p.relative_to(ROOT / 'src')))
def test_no_literal_copy_of_a_rig_limit_in_the_product(path):
    assert literal_copies(path.read_text(), str(path.relative_to(ROOT))) == []


SHIPPED = {
    'max_displacement': limits.MAX_DISPLACEMENT,
    'force_limit': limits.FORCE_LIMIT,
    'pressure_limit': limits.PRESSURE_LIMIT,
    'sample_period': limits.SAMPLE_PERIOD,
    'sample_rate': limits.SAMPLE_RATE,
    'watchdog_timeout': limits.COMMAND_WATCHDOG,
    'stale_samples': limits.STALE_SAMPLES,
    'nominal_length': limits.MUSCLE_NOMINAL_LENGTH,
}


@pytest.mark.parametrize('name', ['controller', 'daq', 'plant', 'force_lookup'])
def test_the_shipped_parameter_files_agree_with_the_limits(name):
    """config/*.yaml describe the thesis's rig: each limit they set is the module's (the
    values are read from YAML text, so equal to the last bit of a 15-digit decimal)."""
    values = node_parameters([ROOT / 'config' / f'{name}.yaml'], name)
    checked = {k: v for k, v in values.items() if k in SHIPPED}
    assert checked, f'config/{name}.yaml sets none of the limits'
    for key, value in checked.items():
        assert value == pytest.approx(SHIPPED[key], rel=1e-12), key


def test_the_packaged_muscle_model_is_the_rigs_muscle():
    data = load_yaml(
        (ROOT / 'src/tensegrity_pneumatics/tensegrity_pneumatics/data/pneumatics.yaml').read_text()
    )
    assert data['muscle']['nominal_length'] == pytest.approx(limits.MUSCLE_NOMINAL_LENGTH)
    # 7 bar abs against 1.01325 bar is 5.987 bar gauge: the rig's "6 bar" to 0.3 %
    supply_gauge = data['supply_pressure'] - data['atmospheric_pressure']
    assert supply_gauge == pytest.approx(limits.SUPPLY_PRESSURE, rel=3e-3)


def test_status_codes_are_the_messages():
    for name in ('STATUS_OK', 'STATUS_UNDER_RANGE', 'STATUS_OVER_RANGE', 'STATUS_INVALID'):
        assert getattr(limits, name) == getattr(MuscleSensors, name), name


def test_the_limits_hold_together():
    """Stroke and mid-stroke from Table 5.1 / 5.3; the working force limit below the
    largest allowed, that below the node's failure; the watchdog a whole number of samples."""
    assert limits.MID_STROKE_LENGTH + limits.MAX_DISPLACEMENT == limits.MUSCLE_NOMINAL_LENGTH
    assert limits.MAX_DISPLACEMENT == pytest.approx(0.03625)
    assert limits.FORCE_LIMIT < limits.FORCE_LIMIT_MAX < limits.NODE_FAILURE_FORCE
    assert limits.PRESSURE_LIMIT <= limits.MUSCLE_RATED_PRESSURE
    assert limits.COMMAND_WATCHDOG / limits.SAMPLE_PERIOD == pytest.approx(5)
    low, high = limits.PLAUSIBLE_DISPLACEMENT
    assert low < -limits.MAX_DISPLACEMENT and high > limits.MAX_DISPLACEMENT

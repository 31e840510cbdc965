import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tensegrity_formfind import formfind_cli, sizing_cli
from tensegrity_formfind.structure_library import STRUCTURES_DIR


def test_cli_actuates_and_writes(repo, tmp_path, capsys):
    out, png = tmp_path / 'r.yaml', tmp_path / 'r.png'
    code = formfind_cli.main(
        [
            str(STRUCTURES_DIR / 'thesis_example.yaml'),
            '--actuate',
            'A1C2=-1',
            '--json',
            '--out',
            str(out),
            '--plot',
            str(png),
            '--no-progress',
        ]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data['converged'] and data['stable'] and data['mechanisms'] == 0
    assert out.stat().st_size > 1000 and png.stat().st_size > 20000


def test_cli_bad_argument(repo, capsys):
    assert formfind_cli.main([str(STRUCTURES_DIR / 'rig.yaml'), '--actuate', 'XX=5']) == 2
    assert "unknown member 'XX'" in capsys.readouterr().err


def test_size_cli(capsys):
    assert sizing_cli.main(['strut', '--compression', '3562', '--length', '0.2278', '--json']) == 0
    d = json.loads(capsys.readouterr().out)
    assert round(d['diameter_mm'], 2) == 13.52


PACKAGED = [
    'rig.yaml',
    'prism3.yaml',
    'snelson_x.yaml',
    'thesis_example.yaml',
    'rig_one_cell.yaml',
]
_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.text(max_size=5),
    st.none(),
    st.booleans(),
    st.lists(st.floats(min_value=-10, max_value=10), max_size=4),
    st.just({}),
)


def _paths(data, prefix=()):
    """Every (container, key) of the file's tree."""
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = enumerate(data)
    else:
        return
    for k, v in items:
        yield data, k
        yield from _paths(v, (*prefix, k))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.sampled_from(PACKAGED),
    picks=st.lists(
        st.tuples(st.integers(0, 10**6), _VALUES, st.booleans()), min_size=1, max_size=3
    ),
)
def test_no_mutated_structure_file_ends_in_a_traceback(name, picks):
    """Random mutations of packaged files (a value replaced by any float, int, string,
    None, list, or a key deleted): the CLI answers 0, 1 or 2, an error in one line."""
    import contextlib
    import copy
    import io
    import tempfile

    import yaml

    data = copy.deepcopy(yaml.safe_load((STRUCTURES_DIR / name).read_text()))
    for index, value, delete in picks:
        paths = list(_paths(data))
        container, key = paths[index % len(paths)]
        if delete and isinstance(container, dict):
            del container[key]
        else:
            container[key] = value
    with tempfile.TemporaryDirectory() as d:
        path = f'{d}/s.yaml'
        with open(path, 'w') as f:
            yaml.safe_dump(data, f)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = formfind_cli.main([path, '--no-progress', '--max-iterations', '30'])
    assert code in (0, 1, 2)
    if code == 2:
        lines = err.getvalue().strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('tensegrity-formfind: '), lines


def test_outputs_into_a_missing_folder_are_refused_before_any_work(tmp_path, capsys):
    for option in ('--out', '--plot'):
        code = formfind_cli.main(['rig.yaml', option, str(tmp_path / 'no' / 'x'), '--no-progress'])
        assert code == 2
        assert 'does not exist' in capsys.readouterr().err


def test_the_far_end_of_the_bent_thesis_example_moves_110_mm_with_the_base_held(capsys):
    """3.5.2's bend, reported with A0, B0, C0 held (--hold): the far end's centroid
    +110 mm in x (the README's figure); without --hold the output names its frame."""
    import numpy as np

    bend = ['--actuate', 'A1C2=-14.8', '--actuate', 'B1C2=-14.8']
    bend += ['--actuate', 'C1A2=20.2', '--actuate', 'C1B2=20.2']
    assert formfind_cli.main(['thesis_example.yaml', '--json', '--no-progress']) == 0
    neutral = json.loads(capsys.readouterr().out)
    assert neutral['frame'].startswith('no supports: an automatic 3-2-1 support holds A0')
    assert formfind_cli.main(['thesis_example.yaml', *bend, '--hold', 'A0,B0,C0', '--json']) == 0
    bent = json.loads(capsys.readouterr().out)
    assert bent['frame'] == 'A0, B0, C0 held where the file has them'
    far = ['A3', 'B3', 'C3']

    def centroid(d):
        return np.mean([d['nodes'][n]['position_m'] for n in far], axis=0)

    moved = centroid(bent) - centroid(neutral)
    assert moved[0] == pytest.approx(0.110, abs=0.001) and abs(moved[2]) < 1e-3


def test_the_workspace_map_refuses_a_missing_output_folder_before_its_work(tmp_path, capsys):
    import time

    from tensegrity_pneumatics.workspace_cli import main as workspace_main

    t0 = time.monotonic()
    assert workspace_main(['rig.yaml', '--plot', str(tmp_path / 'no' / 'w.png')]) == 2
    assert time.monotonic() - t0 < 5  # the map itself takes 14 s
    assert 'does not exist' in capsys.readouterr().err


def test_a_scenario_result_plots_into_a_folder_given_as_text(tmp_path):
    from tensegrity_control.offline.scenario import SCENARIOS, run_scenario

    r = run_scenario(SCENARIOS['square10-b04'], duration=1.0)
    paths = r.plot(str(tmp_path / 'plots'))
    assert all(p.stat().st_size > 1000 for p in paths)

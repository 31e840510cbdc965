"""``tensegrity-design`` on the shipped winglet spec (issue #25 Part 2), and the pick
checked independently: its written files through forward and inverse kinematics and a
workspace sample, with the loads, and through the controller's transforms."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import numpy as np
import pytest
import yaml

from tensegrity_control.analysis.kinematic_transforms import structure_transforms
from tensegrity_control.design.design_spec import load_spec
from tensegrity_control.design.evaluation import reach_targets
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.workspace import plate_stiffness

#: The issue's bound on the whole study on 2 cores [s] (measured here: about 210 s).
STUDY_BOUND = 600.0


def _run(args, timeout: float) -> tuple[int, str, str, float]:
    """Run a command in its own process group; past ``timeout`` the group is killed."""
    start = time.monotonic()
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f'{args[0]} still running after {timeout:.0f} s: {err[-2000:]}')
    return proc.returncode, out, err, time.monotonic() - start


@pytest.mark.slow
def test_the_winglet_study_beats_random_sampling_and_its_pick_meets_the_spec(tmp_path):
    out = tmp_path / 'winglet'
    code, stdout, stderr, seconds = _run(
        ['tensegrity-design', 'winglet.yaml', '--out', str(out), '--workers', '2'], STUDY_BOUND
    )
    assert code == 0, stderr
    assert seconds < STUDY_BOUND
    summary = yaml.safe_load((out / 'summary.yaml').read_text())
    judged, hv = summary['designs_judged'], summary['hypervolume']
    assert judged['nsga2'] >= 1000 and judged['random'] == judged['nsga2']
    assert hv['nsga2'] > hv['random'] > 0, hv
    assert 'hypervolume' in stdout and 'picked' in stdout
    assert (out / 'front.png').stat().st_size > 20_000
    rows = (out / 'designs.csv').read_text().splitlines()
    assert len(rows) == 1 + judged['nsga2'] + judged['random']

    # The pick, from its files alone: every target by IK under the loads, the stiffness,
    # stability over a workspace sample, a controller of the task's coordinates.
    spec = load_spec('winglet.yaml')
    files = (str(out / 'design_structure.yaml'), str(out / 'design_plant.yaml'))
    bare = ActuatedStatics.from_files(*files)
    total = spec.task.total_load()
    statics = ActuatedStatics.from_files(*files, loads={n: total / 3 for n in bare.labels})
    index, targets = reach_targets(spec)
    for t in targets:
        want = np.full(6, np.nan)
        want[index] = t
        found = statics.inverse(want)
        assert found.reachable, (t, found.message)
    p0 = summary['pick']['operating_pressure_Pa']
    eq0 = statics.forward(np.full(statics.muscle_members.size, p0))
    assert eq0.stable and statics.within_limits(eq0)
    assert plate_stiffness(statics, eq0)[0] >= spec.task.stiffness['x']
    rng = np.random.default_rng(7)  # another sample than the search's own
    inside = 0
    for p in rng.uniform(1e5, statics.pressure_limit, (60, statics.muscle_members.size)):
        try:
            eq = statics.forward(p, start=eq0)
        except ValueError:
            continue
        if statics.within_limits(eq):
            inside += 1
            assert eq.stable, p
    assert inside >= 5
    transforms, names = structure_transforms(statics)
    assert names == tuple(spec.task.reach)
    assert transforms.P.shape == (len(names), statics.muscle_members.size)
    assert (out / 'design.png').stat().st_size > 20_000

    # ... and it closes the loop (Part 1): the square wave on its first coordinate, offline
    code, stdout, stderr, _ = _run(
        ['tensegrity-scenario', 'square10-b04', '--json', '--structure', files[0],
         '--params', files[1]], 120,
    )  # fmt: skip
    assert code == 0, stderr
    run = json.loads(stdout)
    assert not run['limit_cycle']
    assert set(run['steady_state_error_mm']) == set(names)
    assert max(run['steady_state_error_mm'].values()) <= run['tolerance_mm']


def test_a_bad_spec_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('task: {reach: {rz: [0.1, 0.2]}}\n')
    code, _, stderr, _ = _run(['tensegrity-design', str(bad), '--out', str(tmp_path)], 60)
    assert code == 2
    assert stderr.strip().count('\n') == 0 and 'hold 0' in stderr

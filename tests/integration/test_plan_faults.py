"""A bad plan never reaches the controller (issue 27): the demand generator, as its own
process, refuses a plan file that is missing, not a plan, or for a controller of another
number of coordinates, in one line (exit 2), before it publishes anything; with no demand,
the controller holds every valve (test_controller_node.py)."""

from __future__ import annotations

import subprocess

import pytest


def _refused(ros_domain, plan: str, *extra: str) -> str:
    out = subprocess.run(
        ['demand_generator', '--ros-args', '-p', f'plan_file:={plan}', *extra],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    text = out.stdout + out.stderr
    assert out.returncode == 2 and 'refusing to start' in text, text
    assert 'Traceback' not in text and 'FATAL' not in text, text
    return text


def test_a_missing_plan_file_is_one_line(ros_domain, tmp_path):
    text = _refused(ros_domain, str(tmp_path / 'nowhere.csv'))
    assert 'nowhere.csv' in text


@pytest.mark.parametrize(
    'content, says',
    [
        ('t_s,bend_m\n0,0\n', 'not a tensegrity plan file'),
        ('# tensegrity plan: 1\n# dofs: [a]\n', "the header has no 'start_m'"),
    ],
)
def test_a_file_that_is_not_a_plan_is_one_line(ros_domain, tmp_path, content, says):
    path = tmp_path / 'bad.csv'
    path.write_text(content)
    assert says in _refused(ros_domain, str(path))


def test_a_plan_for_another_controller_is_one_line(ros_domain, repo):
    """The rig's 3-coordinate plan for the prism's 2-coordinate controller."""
    plan = repo / 'config' / 'plans' / 'mixed_least_air.csv'
    text = _refused(ros_domain, str(plan), '-p', 'structure_file:=prism3_muscles.yaml')
    assert 'is for 3 coordinates (bend, shear, twist); the controller has 2' in text

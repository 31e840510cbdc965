"""Sweeps and studies on a Dask cluster: a scheduler and two workers, each its own process
(``dask scheduler``, ``dask worker``, localhost), against the local process pool."""

from __future__ import annotations

import signal
import time

import pytest

from tensegrity_control.offline.sweep import parse_sweep, run_sweep

GRID = ['B_mm=0.2,0.3,0.4,0.5', 'force_N=150,200,250']  # 12 cases


def _cluster(graph, tmp_path, workers: int = 2):
    """A scheduler and ``workers`` single-threaded workers; returns (file, worker procs)."""
    from dask.distributed import Client

    file = tmp_path / 'scheduler.json'
    local = ['--host', '127.0.0.1', '--no-dashboard', '--dashboard-address', '127.0.0.1:0']
    graph.launch(
        ['dask', 'scheduler', '--scheduler-file', str(file), '--port', '0', *local],
        name='scheduler',
    )
    deadline = time.monotonic() + 60
    while not file.exists():
        assert time.monotonic() < deadline, 'the scheduler never wrote its file'
        time.sleep(0.1)
    procs = [
        graph.launch(
            ['dask', 'worker', '--scheduler-file', str(file), '--nthreads', '1', *local],
            name=f'worker{i}',
        )
        for i in range(workers)
    ]
    with Client(scheduler_file=str(file), timeout=30) as client:
        client.wait_for_workers(workers, timeout=60)
    return file, procs


def _same(a: list[dict], b: list[dict]) -> None:
    """The same rows: the same cases, their metrics to round-off (each case is seeded and
    runs the same code on this machine; the tolerance allows another process's BLAS)."""
    assert [r['B_mm'] for r in a] == [r['B_mm'] for r in b]
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for k in x:
            assert x[k] == pytest.approx(y[k], rel=1e-9, abs=1e-12), k


@pytest.mark.slow
def test_a_sweep_on_a_cluster_is_the_local_one(graph, tmp_path):
    file, _ = _cluster(graph, tmp_path)
    grid = parse_sweep(GRID)
    local = run_sweep('square10-b04', grid, duration=4.5, workers=2, progress=False)
    remote = run_sweep('square10-b04', grid, duration=4.5, progress=False, scheduler=str(file))
    _same(local, remote)
    in_process = run_sweep(
        'square10-b04', grid, duration=4.5, workers=2, progress=False, scheduler='local'
    )
    _same(local, in_process)


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_nothing(graph, tmp_path):
    file, workers = _cluster(graph, tmp_path)
    grid = parse_sweep(GRID)
    killed = []

    def kill_one(done: int, total: int) -> None:
        if done == 1:  # the first case is back: the others are running or queued
            workers[0].send_signal(signal.SIGKILL)
            killed.append(done)

    remote = run_sweep('square10-b04', grid, duration=9.0, progress=kill_one, scheduler=str(file))
    assert killed and not workers[0].running()
    local = run_sweep('square10-b04', grid, duration=9.0, workers=2, progress=False)
    _same(local, remote)
    assert len(remote) == 12 and not any('error' in r for r in remote)


def _small_study():
    """The winglet spec at 16 designs a generation for 3 generations (48 designs)."""
    from dataclasses import replace

    from tensegrity_control.design.design_spec import load_spec

    spec = load_spec('winglet.yaml')
    return replace(spec, search=replace(spec.search, population=16, generations=3))


def _same_front(a, b) -> None:
    """The same designs judged, in the same order, to the same objectives (round-off:
    another process's BLAS)."""
    assert [e.design for e in a.searches['nsga2']] == [e.design for e in b.searches['nsga2']]
    assert [e.design for e in a.fronts['nsga2']] == [e.design for e in b.fronts['nsga2']]
    for x, y in zip(a.fronts['nsga2'], b.fronts['nsga2']):
        assert x.objectives == pytest.approx(y.objectives, rel=1e-9, abs=1e-12)


@pytest.mark.slow
def test_a_design_study_on_a_cluster_finds_the_local_clusters_front(graph, tmp_path):
    from tensegrity_control.design.study import run_study

    file, _ = _cluster(graph, tmp_path)
    spec = _small_study()
    local = run_study(spec, workers=2, scheduler='local', baseline=False)
    remote = run_study(spec, scheduler=str(file), baseline=False)
    assert len(local.searches['nsga2']) >= 40 and local.fronts['nsga2']
    _same_front(local, remote)


@pytest.mark.slow
def test_a_worker_killed_mid_study_loses_nothing(graph, tmp_path):
    import threading

    from tensegrity_control.design.study import run_study

    file, workers = _cluster(graph, tmp_path)
    spec = _small_study()
    killed = []

    def kill_soon(generation: int, judged: int) -> None:
        if generation == 1:  # 0.2 s into the second generation's 16 tasks (about 1 s)
            timer = threading.Timer(0.2, lambda: workers[0].send_signal(signal.SIGKILL))
            timer.start()
            killed.append(timer)

    remote = run_study(spec, scheduler=str(file), baseline=False, progress=kill_soon)
    killed[0].join()
    assert not workers[0].running()
    local = run_study(spec, workers=2, scheduler='local', baseline=False)
    _same_front(local, remote)
    assert len(remote.searches['nsga2']) == len(local.searches['nsga2'])

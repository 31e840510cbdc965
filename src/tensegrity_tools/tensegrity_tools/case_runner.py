"""Run many independent cases (a sweep, a study) on this PC or on a Dask cluster.

:func:`run_cases` maps a function over jobs and returns the results in the jobs' order,
on one of three engines:

- ``scheduler=None`` (default): a process pool on this PC (``spawn``: the caller may have
  threads, which ``fork`` can deadlock), ``workers`` processes (default: every core);
- ``scheduler='local'``: a Dask ``LocalCluster`` of ``workers`` single-threaded worker
  processes, started and stopped here (nothing to set up; the same code path as a real
  cluster);
- ``scheduler='tcp://HOST:PORT'``, or the path of a scheduler file (``dask scheduler
  --scheduler-file F``): an existing Dask cluster (``dask scheduler`` and ``dask worker``
  processes on other machines, each with this toolkit installed and sourced).

A job carries everything it needs (its seed included), so a seeded study gives the same
results on every engine. On Dask, a worker that dies mid-study loses nothing: its tasks run
again on the others (up to Dask's ``allowed-failures``, 3, per task).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, Callable, Sequence

__all__ = ['CaseEngine', 'Progress', 'run_cases', 'scheduler_address']

#: ``progress(done, total)`` after each finished case (``True``: a tqdm bar).
Progress = Callable[[int, int], None]
#: How long to wait for an existing scheduler [s].
CONNECT_TIMEOUT = 30.0


def scheduler_address(scheduler: str) -> str:
    """The address to connect to: ``scheduler`` itself, or the one a scheduler file holds.

    Raises
    ------
    ValueError
        For something that is neither an address (``tcp://``, ``tls://``, ``inproc://``)
        nor a readable scheduler file.
    """
    if '://' in scheduler:
        return scheduler
    path = Path(scheduler)
    try:
        import json

        return str(json.loads(path.read_text())['address'])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(
            f'--scheduler {scheduler!r}: neither an address (tcp://HOST:PORT) nor a '
            f'scheduler file ({exc})'
        ) from exc


def run_cases(
    fn: Callable[[Any], Any],
    jobs: Sequence[Any],
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | Progress = True,
    desc: str = 'cases',
) -> list:
    """``[fn(job) for job in jobs]``, in parallel on the engine ``scheduler`` names (see
    the module); ``fn`` must be importable by name (a module-level function).

    Parameters
    ----------
    fn : callable
        One case: a job in, a result out (both picklable).
    jobs : sequence
    workers : int, optional
        Processes of the local pool or the LocalCluster (default: every core); ignored for
        an existing cluster.
    scheduler : str, optional
        None (a process pool), ``'local'`` (a Dask LocalCluster), or an existing Dask
        scheduler's address or scheduler file.
    progress : bool or callable
        A tqdm bar (True), nothing (False), or ``progress(done, total)``.
    desc : str
        The bar's label.

    Raises
    ------
    ValueError
        For a bad scheduler or worker count.
    OSError
        When an existing scheduler cannot be reached within ``CONNECT_TIMEOUT``.
    """
    with CaseEngine(workers, scheduler) as engine:
        return engine.map(fn, jobs, progress, desc)


class CaseEngine:
    """The engine of :func:`run_cases`, kept open for many batches (a search's
    generations): ``with CaseEngine(workers, scheduler) as engine: engine.map(fn, jobs)``.
    Its processes, or its LocalCluster, stop when the ``with`` block ends (a connection to
    an existing cluster closes; the cluster stays).

    Raises
    ------
    ValueError, OSError
        As :func:`run_cases`.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        if workers is not None and workers < 1:
            raise ValueError(f'workers must be >= 1, got {workers}')
        self.workers, self.scheduler = workers, scheduler
        self._pool = self._client = self._cluster = None

    def __enter__(self) -> 'CaseEngine':
        if self.scheduler is None:
            context = multiprocessing.get_context('spawn')
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)
        else:
            self._client, self._cluster = _dask_client(self.workers, self.scheduler)
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def map(
        self,
        fn: Callable[[Any], Any],
        jobs: Sequence[Any],
        progress: bool | Progress = False,
        desc: str = 'cases',
    ) -> list:
        """``[fn(job) for job in jobs]`` on the engine, in the jobs' order."""
        report = _Report(progress, len(jobs), desc)
        try:
            if self._pool is not None:
                out = []
                for result in self._pool.map(fn, jobs, chunksize=1):
                    out.append(result)
                    report.step()
                return out
            from dask.distributed import as_completed

            # pure=False: every job is its own task, even if two jobs are equal
            futures = self._client.map(fn, list(jobs), pure=False)
            for _ in as_completed(futures):
                report.step()
            return self._client.gather(futures)
        finally:
            report.close()


class _Report:
    """Progress as cases finish: a tqdm bar, a callback, or nothing."""

    def __init__(self, progress: bool | Progress, total: int, desc: str):
        self.total, self.done, self.bar, self.callback = total, 0, None, None
        if callable(progress):
            self.callback = progress
        elif progress:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=desc, unit='case')

    def step(self) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        if self.callback is not None:
            self.callback(self.done, self.total)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _dask_client(workers: int | None, scheduler: str):
    """A Dask client, and the LocalCluster it runs on (None for an existing cluster)."""
    import logging

    from dask.distributed import Client, LocalCluster

    if scheduler != 'local':
        return Client(scheduler_address(scheduler), timeout=CONNECT_TIMEOUT), None
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.WARNING,
    )
    return Client(cluster), cluster

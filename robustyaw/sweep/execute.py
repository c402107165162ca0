"""Run a study's tasks serially or on Dask, writing each finished task at once.

``scheduler``:

- ``"local"`` (default): a :class:`distributed.LocalCluster` of ``n_workers``
  processes with ``threads_per_worker`` threads each, started and stopped here;
- ``"tcp://HOST:PORT"`` (or any Dask scheduler address): an existing cluster
  (dask-jobqueue, Kubernetes, ``dask scheduler`` + ``dask worker``); the workers need
  robustyaw installed. Results travel back to this process, which alone writes;
- ``"none"``: serial, in this process; bit-identical results (same task function on
  the same plain data).

A worker lost mid-run loses no task: the scheduler re-runs the tasks it held (and
``retries`` re-runs a task that raised). Tasks already in the output are skipped with
``resume=True``.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from robustyaw.sweep.store import SweepError, SweepStore
from robustyaw.sweep.study import Study
from robustyaw.sweep.tasks import Task, plan_tasks, run_task

__all__ = ["run_sweep", "pending_tasks", "warm_up"]


def pending_tasks(study: Study, store: SweepStore, resume: bool) -> list[Task]:
    """Tasks still to run; checks that a sweep already in ``store`` matches ``study``."""
    tasks = plan_tasks(study)
    if store.exists():
        if not resume:
            raise SweepError(f"`out` {str(store.root)!r} already holds a sweep; pass "
                             "--resume to continue it or choose another directory")
        stored = store.manifest()
        if stored["digest"] != study.digest():
            raise SweepError(f"`out` {str(store.root)!r} holds a different study (digest "
                             f"{stored['digest'][:12]}, this one {study.digest()[:12]}); "
                             "cannot resume it with this study")
    done = store.finished()
    return [t for t in tasks if t.key not in done]


class _Reporter:
    """Plain progress lines (one per finished task) on stderr unless quiet; stdout is left
    for results (as for ``robustyaw report``)."""

    def __init__(self, total: int, done: int, quiet: bool, stream=None):
        self.total, self.done, self.quiet = total, done, quiet
        self.stream = stream or sys.stderr
        self.task_seconds = 0.0

    def line(self, text: str) -> None:
        if not self.quiet:
            print(text, file=self.stream, flush=True)

    def task(self, key: str, prov: dict[str, Any]) -> None:
        self.done += 1
        self.task_seconds += float(prov["task_seconds"])
        self.line(f"sweep: {self.done}/{self.total} {key} ({prov['task_seconds']:.2f} s on "
                  f"{prov['worker']})")


def _serial(study_data, todo, write, rep: _Reporter) -> None:
    for task in todo:
        cols, prov = run_task(study_data, task)
        write(task, cols, prov)
        rep.task(task.key, prov)


def _dask(client, study_data, todo, write, rep: _Reporter, run_id: str, retries: int) -> None:
    from distributed import as_completed

    futures = {}
    for task in todo:
        f = client.submit(run_task, study_data, task, key=f"sweep-{run_id[:8]}-{task.key}",
                          pure=False, retries=retries)
        futures[f.key] = (f, task)
    try:
        # the loop of *this* client: as_completed would otherwise take the default client's
        # loop (a Client made current by the caller's `with Client(...)`), and a future
        # awaited on two loops fails ("bound to a different event loop") when not yet done
        for fut in as_completed([f for f, _ in futures.values()], loop=client.loop):
            task = futures[fut.key][1]
            cols, prov = fut.result()
            write(task, cols, prov)
            fut.release()
            rep.task(task.key, prov)
    finally:
        client.cancel([f for f, _ in futures.values()])


def dashboard_link(client) -> str | None:
    """The dashboard's address when the scheduler really serves one, else None.

    ``Client.dashboard_link`` is formatted from the configuration even for a scheduler
    started with ``--no-dashboard``; the scheduler's own list of services tells.
    """
    try:
        services = client.scheduler_info().get("services") or {}
    except Exception:  # noqa: BLE001 - a scheduler that cannot say has no dashboard to show
        return None
    return client.dashboard_link if "dashboard" in services else None


def slow_cluster_hint(wall_s: float, task_s: float, n_workers: int) -> str | None:
    """A hint when the LocalCluster took longer than running its tasks one after the other.

    Examples
    --------
    >>> slow_cluster_hint(10.0, 20.0, 2) is None
    True
    >>> slow_cluster_hint(22.0, 10.0, 2).startswith("sweep: hint:")
    True
    """
    if task_s <= 0 or wall_s <= task_s:
        return None
    cores = os.cpu_count() or 1
    try:
        load = f"load average {os.getloadavg()[0]:.1f} on {cores} cores"
    except OSError:  # pragma: no cover - no load average on this platform
        load = f"{cores} cores"
    return (f"sweep: hint: the {n_workers}-worker LocalCluster took {wall_s:.1f} s, longer than "
            f"the {task_s:.1f} s its tasks took one by one ({load}): the workers compete for "
            "too few free cores. On a loaded or small machine try `--scheduler none` (serial, "
            "same results) or fewer `--workers`.")


def run_sweep(
    study: Study,
    out: str | Path,
    *,
    scheduler: str = "local",
    n_workers: int = 2,
    threads_per_worker: int = 1,
    resume: bool = False,
    quiet: bool = False,
    retries: int = 2,
    on_task: Callable[[Task], None] | None = None,
    dashboard: bool = True,
):
    """Run (or resume) ``study`` into the directory ``out``; returns the sweep result.

    Parameters
    ----------
    scheduler : str
        ``"local"``, ``"none"`` or a Dask scheduler address (``tcp://HOST:PORT``).
    n_workers, threads_per_worker : int
        Size of the LocalCluster (``scheduler="local"`` only).
    resume : bool
        Continue a sweep already in ``out`` (same study), skipping finished tasks.
    quiet : bool
        No progress output.
    retries : int
        Re-runs of a task that raised on a worker.
    on_task : callable(Task), optional
        Called after each task file is written (e.g. to watch a run).
    dashboard : bool
        Serve the Dask dashboard of a LocalCluster (its address is printed only when a
        dashboard really serves, for an existing scheduler too).

    Returns
    -------
    ToleranceMap, ScenarioSweep or MonteCarloSweep
        See :func:`robustyaw.sweep.results.load_sweep`.
    """
    from robustyaw.sweep.results import load_sweep

    if not isinstance(study, Study):
        raise SweepError(f"`study` must be a Study, got {type(study).__name__}")
    if not isinstance(scheduler, str) or (scheduler not in ("local", "none")
                                          and "://" not in scheduler):
        raise SweepError("`scheduler` must be 'local', 'none' or an address like "
                         f"'tcp://HOST:PORT', got {scheduler!r}")
    for name, v in (("n_workers", n_workers), ("threads_per_worker", threads_per_worker)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise SweepError(f"`{name}` must be an integer >= 1, got {v!r}")
    store = SweepStore(Path(out))
    todo = pending_tasks(study, store, resume)
    n_total = len(plan_tasks(study))
    rep = _Reporter(n_total, n_total - len(todo), quiet)
    run_id = uuid.uuid4().hex
    data = study.to_dict()
    rep.line(f"sweep: {study.summary()}; {len(todo)} of {n_total} tasks to run "
             f"({scheduler}) into {store.root}")

    def start() -> None:  # the directory is created once the scheduler answers
        if not store.exists():
            store.create(study, n_total)

    def write(task: Task, cols, prov) -> None:
        store.write(task.key, cols, prov, run_id)
        if on_task is not None:
            on_task(task)

    t0 = time.perf_counter()
    if todo and scheduler == "none":
        start()
        _serial(data, todo, write, rep)
    elif todo:
        with _client(scheduler, n_workers, threads_per_worker, dashboard) as client:
            start()
            link = dashboard_link(client) if not quiet else None
            if link:
                rep.line(f"sweep: Dask dashboard {link}")
            t_tasks = time.perf_counter()  # the cluster's start-up is not the tasks' time
            _dask(client, data, todo, write, rep, run_id, retries)
            wall = time.perf_counter() - t_tasks
        hint = slow_cluster_hint(wall, rep.task_seconds, n_workers) \
            if scheduler == "local" else None
        if hint:
            rep.line(hint)
    rep.line(f"sweep: done in {time.perf_counter() - t0:.1f} s")
    return load_sweep(store.root)


def warm_up() -> str:
    """Import the task code and certify one gain cell, so that a worker's first task
    does not pay for imports and first-call set-up (about 1 s here); returns the
    worker's ``host:pid``."""
    from robustyaw.model.scenario import Scenario
    from robustyaw.sweep.engine import cell_certified

    cell_certified(Scenario.paper(), [[1.3, 1.36, 0.19, 0.21]], 1.0)
    return f"{socket.gethostname()}:{os.getpid()}"


class _client:
    """Context manager: a Client on a new LocalCluster (its workers warmed up, see
    :func:`warm_up`) or on an existing scheduler."""

    def __init__(self, scheduler: str, n_workers: int, threads_per_worker: int,
                 dashboard: bool = True):
        self.scheduler, self.n, self.t = scheduler, n_workers, threads_per_worker
        self.dashboard = dashboard
        self.cluster = None
        self.client = None

    def __enter__(self):
        import logging

        from distributed import Client, LocalCluster

        if self.scheduler == "local":
            self.cluster = LocalCluster(n_workers=self.n, threads_per_worker=self.t,
                                        processes=True,
                                        dashboard_address=":0" if self.dashboard else None,
                                        silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            self.client.run(warm_up)
        else:
            try:
                self.client = Client(self.scheduler)  # distributed.comm.timeouts.connect
            except (OSError, TimeoutError, ValueError) as exc:
                raise SweepError(f"`scheduler` {self.scheduler!r}: cannot connect: "
                                 f"{' '.join(str(exc).split())}") from None
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False

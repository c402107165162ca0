"""Run the study's tasks in dependency order, optionally in worker processes.

The tasks form a small graph (region -> design -> certificates, time-varying,
simulation; the witness and the paper reproduction beside them). With ``jobs > 1``
independent tasks run concurrently in a :class:`concurrent.futures.ProcessPoolExecutor`
(the analyses are numpy/solver bound, so threads would not help); with ``jobs = 1``
they run one after the other in this process. A task that fails is recorded with its
reason and the tasks that need it are skipped, with a reason naming it.
"""

from __future__ import annotations

import multiprocessing
import sys
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

__all__ = ["Task", "TaskOutcome", "run_tasks", "ProgressEvents", "NotApplicable", "reason_of"]


class NotApplicable(Exception):
    """Raised by a task whose inputs do not allow it to run; the message is the reason."""


@dataclass(frozen=True)
class Task:
    """One node of the graph.

    ``args(results)`` builds the positional arguments of ``fn`` from the results of
    ``deps`` (a dict by task name), or returns ``None`` when the task does not apply
    (it is then skipped with ``skip_reason``).
    """

    name: str
    fn: Callable[..., Any]
    deps: tuple[str, ...]
    args: Callable[[dict[str, Any]], tuple | None]
    skip_reason: str = "not applicable to this scenario"


@dataclass(frozen=True)
class TaskOutcome:
    """What happened to a task: its result or the reason it has none, and its cost."""

    name: str
    result: Any = None
    reason: str | None = None
    wall_s: float = 0.0
    cpu_s: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the task ran and returned."""
        return self.reason is None


class ProgressEvents:
    """Callbacks of a run (default: do nothing); see :mod:`robustyaw.report.progress`."""

    def started(self, name: str) -> None:
        """Task ``name`` started."""

    def finished(self, outcome: TaskOutcome) -> None:
        """Task finished (or failed, or was skipped)."""

    def tick(self) -> None:
        """Called about once a second while tasks run (refresh elapsed time)."""


def reason_of(exc: BaseException) -> str:
    """One-line reason for a failed task.

    Examples
    --------
    >>> reason_of(ValueError("bad\\nthing"))
    'computation failed: ValueError: bad thing'
    """
    if isinstance(exc, NotApplicable):
        return " ".join(str(exc).split())
    return f"computation failed: {type(exc).__name__}: {' '.join(str(exc).split())}"


def _call(fn: Callable[..., Any], args: tuple) -> tuple[Any, float, float]:
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - w0, time.process_time() - c0


def _worker_init() -> None:
    """Worker initializer. Ctrl-C reaches every process of the terminal's group: the
    parent alone handles it (and stops the workers), so workers ignore it and print no
    traceback. A worker also ends as soon as the parent process does (a thread waits on
    the parent's sentinel), so no worker outlives an interrupted run."""
    import os
    import signal
    import threading
    from multiprocessing.connection import wait as wait_for

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = multiprocessing.parent_process()
    if parent is not None:
        def watch() -> None:
            wait_for([parent.sentinel])
            os._exit(1)

        threading.Thread(target=watch, daemon=True, name="robustyaw-parent-watch").start()


def _stop(pool: ProcessPoolExecutor) -> None:
    """Stop the pool now: cancel what has not started and end the running workers."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    procs += [p for p in (getattr(pool, "_processes", None) or {}).values() if p not in procs]
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5.0)


def _context():
    """Workers start from a clean server process ("forkserver"), not by forking this one:
    a fork copies locks held by this process's threads (progress bar, BLAS, solver
    threads) and can leave a worker waiting on one forever."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def run_tasks(tasks: list[Task], *, jobs: int = 1, events: ProgressEvents | None = None,
              strict: bool = False) -> dict[str, TaskOutcome]:
    """Run ``tasks`` (listed in a valid dependency order) and return their outcomes.

    Parameters
    ----------
    tasks : list of Task
    jobs : int
        Worker processes (1: everything in this process).
    events : ProgressEvents, optional
    strict : bool
        Re-raise the first failure instead of recording it.
    """
    events = events or ProgressEvents()
    by_name = {t.name: t for t in tasks}
    done: dict[str, TaskOutcome] = {}
    pending = list(tasks)

    def ready() -> list[Task]:
        return [t for t in pending if all(d in done for d in t.deps)]

    def prepare(t: Task) -> tuple | None:
        """Arguments, or None after recording a skip."""
        pending.remove(t)
        failed = [d for d in t.deps if not done[d].ok]
        if failed:
            done[t.name] = TaskOutcome(t.name, reason=f"needs {failed[0]}, which has no result "
                                                      f"({done[failed[0]].reason})")
            events.finished(done[t.name])
            return None
        args = t.args({d: done[d].result for d in t.deps})
        if args is None:
            done[t.name] = TaskOutcome(t.name, reason=t.skip_reason)
            events.finished(done[t.name])
        return args

    def record(name: str, fut_result: Callable[[], tuple[Any, float, float]]) -> None:
        try:
            out, wall, cpu = fut_result()
            done[name] = TaskOutcome(name, out, None, wall, cpu)
        except KeyboardInterrupt:
            raise
        except Exception as exc:  # noqa: BLE001 - every failure becomes an explicit reason
            if strict and not isinstance(exc, NotApplicable):
                raise
            done[name] = TaskOutcome(name, reason=reason_of(exc))
        events.finished(done[name])

    if jobs <= 1:
        while pending:
            batch = ready()
            if not batch:  # pragma: no cover - a cycle in the graph
                break
            for t in batch:
                args = prepare(t)
                if args is not None:
                    events.started(t.name)
                    record(t.name, lambda t=t, args=args: _call(t.fn, args))
        return {t.name: done[t.name] for t in tasks}

    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=_context(),
                               initializer=_worker_init)
    running: dict[Future, str] = {}
    try:
        while pending or running:
            for t in ready():
                if len(running) >= jobs:
                    break
                args = prepare(t)
                if args is not None:
                    events.started(t.name)
                    running[pool.submit(_call, t.fn, args)] = t.name
            if not running:
                if pending and not ready():  # pragma: no cover - a cycle in the graph
                    break
                continue
            finished, _ = wait(list(running), timeout=1.0, return_when=FIRST_COMPLETED)
            events.tick()
            for fut in finished:
                record(running.pop(fut), fut.result)
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)
    missing = set(by_name) - set(done)
    if missing:  # pragma: no cover - a cycle in the graph
        print(f"robustyaw: internal error: tasks never ran: {sorted(missing)}", file=sys.stderr)
    return {t.name: done[t.name] for t in tasks}

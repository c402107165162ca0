"""Task planning and the task functions (pure: plain data in, columns out).

A study is cut into tasks of a few seconds each: chunks of gain cells (tolerance
map), one scenario (scenario sweep), or a chunk of draws for one gain pair (Monte
Carlo). :func:`run_task` takes the study's plain data and a :class:`Task` and returns
the task's rows as a dict of equal-length columns; it is deterministic, so serial and
distributed runs give bit-identical tables.
"""

from __future__ import annotations

import json
import os
import socket
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.region.cells import cell_grid
from robustyaw.sim.integrate import simulate_batch
from robustyaw.sim.montecarlo import box_draws
from robustyaw.sweep.engine import cell_certified, region_summary, scale_limit
from robustyaw.sweep.study import (
    MonteCarloSpec,
    ScenarioSweepSpec,
    Study,
    StudyKind,
    ToleranceMapSpec,
)

__all__ = ["Task", "plan_tasks", "run_task", "gain_cells", "tolerance_bisection"]


@dataclass(frozen=True)
class Task:
    """One unit of work: ``key`` (unique in the study, sortable) and its range.

    ``start``/``stop``: cell indices (tolerance map), the scenario index (``stop =
    start + 1``, scenario sweep) or draw indices (Monte Carlo, for gain ``group``).
    """

    key: str
    start: int
    stop: int
    group: int = 0


def gain_cells(scenario, spec: ToleranceMapSpec) -> np.ndarray:
    """The ``nx * ny`` cells ``(kp_lo, kp_hi, kd_lo, kd_hi)``, Kp index major."""
    return cell_grid((spec.kp_range or scenario.kp_range, spec.kd_range or scenario.kd_range),
                     spec.grid)


def plan_tasks(study: Study) -> tuple[Task, ...]:
    """The study's tasks, in a fixed order (keys sort in that order)."""
    spec = study.spec
    if isinstance(spec, ToleranceMapSpec):
        n, c = spec.grid[0] * spec.grid[1], spec.cells_per_task
        return tuple(Task(f"cells-{i:07d}", i, min(i + c, n)) for i in range(0, n, c))
    if isinstance(spec, ScenarioSweepSpec):
        return tuple(Task(f"scenario-{i:05d}", i, i + 1) for i in range(len(spec.overrides)))
    assert isinstance(spec, MonteCarloSpec)
    c = spec.draws_per_task
    return tuple(Task(f"gain-{g:03d}-draws-{i:09d}", i, min(i + c, spec.n), g)
                 for g in range(len(spec.gains)) for i in range(0, spec.n, c))


def tolerance_bisection(test, n: int, s_cap: float, tol: float):
    """Per cell, bracket the largest scaling ``s`` in ``[0, s_cap]`` that passes ``test``.

    ``test(index, s) -> bool array`` is called on the active cells only. ``s = 1`` (the
    scenario's box) is tried first, then ``0`` (below) or ``s_cap`` (above), then the
    bracket is halved until narrower than ``tol``.

    Returns
    -------
    s_pass, s_fail, at_box, calls : numpy.ndarray
        ``s_pass``: largest scaling that passed (NaN if even ``s = 0`` failed);
        ``s_fail``: smallest that failed above it (NaN if ``s_cap`` passed);
        ``at_box``: ``s = 1`` passed (False when ``s_cap < 1`` and not tested);
        ``calls``: tests per cell.

    Examples
    --------
    >>> t = np.array([0.37, 1.5, -1.0])          # exact thresholds: s passes if s <= t
    >>> lo, hi, at_box, _ = tolerance_bisection(lambda i, s: s <= t[i], 3, 1.2, 0.01)
    >>> bool(lo[0] <= 0.37 < hi[0] and hi[0] - lo[0] <= 0.01), float(lo[1]), at_box.tolist()
    (True, 1.2, [False, True, False])
    >>> bool(np.isnan(lo[2]))
    True
    """
    lo = np.full(n, np.nan)
    hi = np.full(n, np.nan)
    calls = np.zeros(n, dtype=np.int64)
    idx = np.arange(n)
    s0 = min(1.0, s_cap)
    ok = test(idx, np.full(n, s0))
    calls += 1
    at_box = ok & (s0 == 1.0)
    lo[ok], hi[~ok] = s0, s0
    # second probe: 0 below a failure, s_cap above a pass (if s_cap > s0)
    probe = np.where(ok, s_cap, 0.0)
    act = np.flatnonzero(~ok | (s_cap > s0))
    if act.size:
        r = test(act, probe[act])
        calls[act] += 1
        lo[act[r]] = probe[act[r]]
        # a failing s = 0 leaves lo = NaN (hi = 0): nothing certified, bracket closed
        hi[act[~r]] = probe[act[~r]]
    while True:
        act = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi) & (hi - lo > tol))
        if not act.size:
            break
        mid = 0.5 * (lo[act] + hi[act])
        r = test(act, mid)
        calls[act] += 1
        lo[act[r]] = mid[r]
        hi[act[~r]] = mid[~r]
    return lo, hi, at_box, calls


def _tolerance_rows(study: Study, task: Task) -> dict[str, Any]:
    spec = study.spec
    assert isinstance(spec, ToleranceMapSpec)
    cells = gain_cells(study.scenario, spec)[task.start:task.stop]
    s_cap = min(spec.s_max, scale_limit(study.scenario))
    s_pass, s_fail, at_box, calls = tolerance_bisection(
        lambda i, s: cell_certified(study.scenario, cells[i], s), cells.shape[0], s_cap,
        spec.tol)
    cell = np.arange(task.start, task.stop)
    return {"cell": cell, "i_kp": cell // spec.grid[1], "i_kd": cell % spec.grid[1],
            "kp_lo": cells[:, 0], "kp_hi": cells[:, 1], "kd_lo": cells[:, 2],
            "kd_hi": cells[:, 3], "s_certified": s_pass, "s_failed": s_fail,
            "certified_at_box": at_box, "s_cap": np.full(cells.shape[0], s_cap),
            "n_tests": calls}


def _scenario_rows(study: Study, task: Task) -> dict[str, Any]:
    spec = study.spec
    assert isinstance(spec, ScenarioSweepSpec)
    sc = spec.scenarios(study.scenario)[task.start]
    r = region_summary(sc, spec.resolution)
    return {"index": [task.start], "name": [sc.name],
            "overrides": [json.dumps(spec.overrides[task.start], sort_keys=True)],
            "scenario": [json.dumps(sc.to_dict(), sort_keys=True)],
            "scenario_digest": [sc.digest()],
            **{k: [r[k]] for k in ("sampled_area", "certified_area", "conservatism",
                                   "sampled_max_kp", "sampled_max_kd",
                                   "paper_gains_certified", "n_certified_cells")},
            "certified_kp_min": [r["certified_kp"][0]], "certified_kp_max": [r["certified_kp"][1]],
            "certified_kd_min": [r["certified_kd"][0]], "certified_kd_max": [r["certified_kd"][1]],
            "sampled_polygons": [json.dumps(r["sampled_polygons"])],
            "certified_polygons": [json.dumps(r["certified_polygons"])]}


def _mc_rows(study: Study, task: Task) -> dict[str, Any]:
    spec = study.spec
    assert isinstance(spec, MonteCarloSpec)
    sc = study.scenario
    kp, kd = spec.gains[task.group]
    n = task.stop - task.start
    # draws of chunk k come from the k-th child of the study's seed; the 8 box corners
    # (box_draws puts them first) are kept in the first chunk only
    seq = np.random.SeedSequence([spec.seed, task.group, task.start])
    seed = int(seq.generate_state(1)[0])
    if task.start == 0:
        draws = box_draws(sc.tau1, sc.tau2, sc.zeta, max(n, 8), seed)[:n]
    else:
        draws = box_draws(sc.tau1, sc.tau2, sc.zeta, n + 8, seed)[8:]
    t0, t1 = spec.t_span or sc.simulation_span
    sc.vehicle.check_window((t0, t1), "monte_carlo.t_span")
    sim = simulate_batch(kp, kd, draws[:, 0], draws[:, 1], draws[:, 2], vehicle=sc.vehicle,
                         t0=t0, t_final=t1, dt=spec.dt)
    dmax = np.abs(sim.x[:, 4, :]).max(axis=1)
    w = int(np.argmax(dmax))
    limit = sc.vehicle.delta_limit
    return {"gain": [task.group], "kp": [kp], "kd": [kd], "start": [task.start],
            "n_runs": [n], "n_within_limit": [int(np.sum(dmax <= limit))],
            "delta_abs_max": [float(dmax[w])], "delta_limit": [limit],
            "worst_tau1": [float(draws[w, 0])], "worst_tau2": [float(draws[w, 1])],
            "worst_zeta": [float(draws[w, 2])],
            "psi_abs_final_max": [float(np.abs(sim.x[:, 2, -1]).max())],
            "delta_abs_max_per_run": [dmax.tolist()]}


_RUNNERS = {StudyKind.TOLERANCE_MAP: _tolerance_rows, StudyKind.SCENARIOS: _scenario_rows,
            StudyKind.MONTE_CARLO: _mc_rows}


def run_task(study_data: dict[str, Any], task: Task) -> tuple[dict[str, Any], dict[str, Any]]:
    """Compute one task from the study's plain data; returns ``(columns, provenance)``.

    ``columns`` is deterministic (a function of the inputs only); ``provenance`` holds
    the wall and CPU time and the worker (host:pid).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    study = Study.from_dict(study_data)
    cols = _RUNNERS[study.kind](study, task)
    prov = {"task_seconds": time.perf_counter() - t0,
            "task_cpu_seconds": time.process_time() - c0,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}
    return cols, prov

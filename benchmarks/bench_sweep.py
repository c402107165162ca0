"""Benchmark: the tolerance map (largest certified actuator-box scaling per gain cell),
serial vs a 2-worker Dask LocalCluster, on the paper's gain window at 32 x 32 cells.

Prints, ready to paste into the README: serial wall time, LocalCluster start-up, the
cluster's wall time for the same study (start-up excluded and included), the
speed-up, whether both tables are bit-identical, and the map's headline numbers; then
the same for a non-paper scenario (another actuator box and burn window).

Usage::

    python benchmarks/bench_sweep.py                 # 32 x 32, paper + vendor B
    python benchmarks/bench_sweep.py --grid 16 16    # quicker

Absolute times drift with load (the machine may be shared): quote the ratios.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from robustyaw.model.scenario import Scenario
from robustyaw.sweep import Study, run_sweep
from robustyaw.sweep.execute import warm_up
from robustyaw.sweep.study import StudyKind, ToleranceMapSpec

VENDOR_B = Scenario(tau1=(0.002, 0.006), tau2=(0.015, 0.025), zeta=(0.2, 0.5), t=(0.5, 0.7),
                    name="vendor B actuator, late burn")


def identical(a, b) -> bool:
    """Bitwise equality of two result tables (NaN == NaN)."""
    if a.schema != b.schema or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x, y = a.column(name).to_numpy(), b.column(name).to_numpy()
        if x.dtype.kind == "f":
            x, y = x.view(np.uint64), y.view(np.uint64)
        if not np.array_equal(x, y):
            return False
    return True


def per_task(result, column: str) -> dict[str, float]:
    """One value of a per-task provenance column per task."""
    return dict(zip(result.col("task"), result.col(column), strict=True))


def schedule_bound(durations, workers: int) -> float:
    """Speed-up of list scheduling (tasks in order, to the first free worker) of the
    serial task times on ``workers`` dedicated cores: the ceiling on an idle machine."""
    free = [0.0] * workers
    for d in durations:
        i = free.index(min(free))
        free[i] += d
    return float(sum(durations) / max(free))


def bench(scenario: Scenario, grid: tuple[int, int], cells_per_task: int, workers: int,
          tmp: Path) -> None:
    """Time one tolerance map serially and on a LocalCluster; print the figures."""
    import logging

    from distributed import Client, LocalCluster

    study = Study(StudyKind.TOLERANCE_MAP, scenario,
                  ToleranceMapSpec(grid=grid, cells_per_task=cells_per_task))
    n_tasks = -(-grid[0] * grid[1] // cells_per_task)
    t0, c0 = time.perf_counter(), time.process_time()
    serial = run_sweep(study, tmp / "serial", scheduler="none", quiet=True)
    t_serial, c_serial = time.perf_counter() - t0, time.process_time() - c0
    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        client.run(warm_up)          # as run_sweep does for the clusters it starts
        t_start = time.perf_counter() - t0
        t1 = time.perf_counter()
        dask = run_sweep(study, tmp / "dask", scheduler=cluster.scheduler_address, quiet=True)
        t_dask = time.perf_counter() - t1
    task_s = np.array(list(per_task(serial, "task_seconds").values()))
    print(f"\n{scenario.name}: {grid[0]} x {grid[1]} cells over Kp {list(scenario.kp_range)}, "
          f"Kd {list(scenario.kd_range)}; {n_tasks} tasks of {cells_per_task} cells "
          f"(serial task time median {np.median(task_s):.2f} s, max {task_s.max():.2f} s)")
    print(f"  serial (--scheduler none)           {t_serial:7.2f} s   (CPU {c_serial:.2f} s: "
          f"{c_serial / t_serial:.2f} of a core)")
    print(f"  LocalCluster start-up ({workers} workers, warmed) {t_start:5.2f} s")
    print(f"  LocalCluster run (start-up excluded) {t_dask:7.2f} s   speed-up "
          f"{t_serial / t_dask:.2f}x")
    cpu = float(sum(per_task(dask, "task_cpu_seconds").values()))
    print(f"  LocalCluster task CPU {cpu:.2f} s: {cpu / t_dask:.2f} cores busy on average "
          f"(ideal {workers})")
    print(f"  LocalCluster incl. start-up          {t_start + t_dask:7.2f} s   speed-up "
          f"{t_serial / (t_start + t_dask):.2f}x")
    print(f"  schedule bound from the serial task times on {workers} idle cores: "
          f"{schedule_bound(list(per_task(serial, 'task_seconds').values()), workers):.2f}x")
    print(f"  the cluster's task CPU is {cpu / c_serial:.2f}x the serial task CPU (the same "
          "tasks: the workers slow each other down, beyond the scheduler's overhead)")
    print(f"  tables bit-identical: {identical(serial.results, dask.results)}; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print("  " + serial.summary().replace("\n", "\n  "))


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, nargs=2, default=(32, 32))
    ap.add_argument("--cells-per-task", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-other", action="store_true", help="paper scenario only")
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    try:
        for i, sc in enumerate([Scenario.paper()] + ([] if args.skip_other else [VENDOR_B])):
            d = tmp / str(i)
            d.mkdir()
            bench(sc, tuple(args.grid), args.cells_per_task, args.workers, d)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Wall and CPU time of ``python -m robustyaw report`` with and without ``--jobs 2``.

Runs the default report (paper scenario) in subprocesses, alternating the two settings
(1, 2, 2, 1 by default, so that a drifting machine load affects both alike), and prints
wall time, CPU time (user + system of the process and its worker processes) and the
ratio of the mean wall times. On a machine shared with other jobs, wall time depends on
their load; CPU time much less. With ``--jobs 2`` the CPU is the report process's own plus
each task's CPU in its worker (from the manifest; the workers' start-up is not counted).

Usage::

    python benchmarks/bench_report_jobs.py [--repeat 1] [--fast]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(jobs: int, fast: bool) -> dict[str, float]:
    """One report run; wall and CPU seconds and the size of results.json."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rep"
        cmd = [sys.executable, "-m", "robustyaw", "report", "--quiet", "--jobs", str(jobs),
               "--out", str(out)] + (["--fast"] if fast else [])
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        size = (out / "results.json").stat().st_size
        man = json.loads((out / "results.json").read_text())["manifest"]
        steps = man["step_times_s"]
    if jobs > 1:
        # the workers are children of the forkserver, which the report process does not
        # wait for: their CPU is not in RUSAGE_CHILDREN. Add each task's CPU as measured in
        # its worker (the manifest); the workers' start-up (imports) is not counted.
        cpu += sum(man["step_cpu_times_s"].values())
    return {"wall_s": wall, "cpu_s": cpu, "results_kb": size / 1000, "steps": steps,
            "load": os.getloadavg()[0]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=1, help="pairs of (1, 2) runs (ABBA order)")
    ap.add_argument("--fast", action="store_true", help="fast mode (smoke test)")
    args = ap.parse_args()
    order = [1, 2, 2, 1] * args.repeat
    res: dict[int, list[dict]] = {1: [], 2: []}
    for jobs in order:
        r = run(jobs, args.fast)
        res[jobs].append(r)
        print(f"--jobs {jobs}: wall {r['wall_s']:6.1f} s  CPU {r['cpu_s']:5.1f} s  "
              f"results.json {r['results_kb']:.0f} KB  (load average {r['load']:.1f})",
              flush=True)
    mean = {j: sum(r["wall_s"] for r in v) / len(v) for j, v in res.items()}
    cpu = {j: sum(r["cpu_s"] for r in v) / len(v) for j, v in res.items()}
    print(f"mean wall: --jobs 1 {mean[1]:.1f} s, --jobs 2 {mean[2]:.1f} s: "
          f"speed-up {mean[1] / mean[2]:.2f}x; mean CPU {cpu[1]:.1f} s vs {cpu[2]:.1f} s")


if __name__ == "__main__":
    main()

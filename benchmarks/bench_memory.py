"""Benchmark: peak memory of the region on a nearly undamped actuator box.

zeta in [1e-5, 2e-5] (a lightly damped resonance that once drove the certified search
to 23.7 GB) with a small gain window. Prints the peak resident memory of the process,
the tightness stop and the time, against a limit of 1 GB; the baseline in the same run
is the paper's scenario (same process, measured first).

Usage::

    python benchmarks/bench_memory.py
"""

from __future__ import annotations

import resource
import time

from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import robust_gain_region


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> int:
    """Run both scenarios and print the table."""
    rows = []
    for name, sc in (
        ("paper", Scenario.paper()),
        ("zeta in [1e-5, 2e-5]", Scenario(tau1=(0.001, 0.01), tau2=(0.01, 0.03),
                                         zeta=(1e-5, 2e-5), t=(0.3, 0.7),
                                         kp_range=(0.0, 0.5), kd_range=(0.0, 0.5))),
    ):
        t = time.perf_counter()
        g = robust_gain_region(sc)
        rows.append((name, g.conservatism, g.certified.tightness.value,
                     time.perf_counter() - t, _rss_mb()))
    print("| scenario | certified / sampled | stop | wall s | peak RSS so far |")
    print("|---|---|---|---|---|")
    for name, ratio, stop, wall, rss in rows:
        print(f"| {name} | {100 * ratio:.1f} % | {stop} | {wall:.1f} | {rss:.0f} MB |")
    ok = rows[-1][-1] < 1024
    print(f"peak below 1 GB: {ok} ({rows[-1][-1] / rows[0][-1]:.2f}x the paper run's peak)")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())

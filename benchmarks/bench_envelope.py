"""Benchmark: tightness and cost of the certified finite-burn envelope beside the worst-case search.

For each (scenario, gains): the envelope (bounds, sub-boxes evaluated, CPU time), the
package's global search (:func:`robustyaw.sim.worst.worst_case_search`: corners and
compass searches, as in the report) and a brute-force grid of the box (``--grid``
points per axis; vectorised, sampled evidence). Tightness = certified bound / worst
member found by either (>= 1 when sound; the grid and the search are lower bounds of the
true worst case). CPU times are inflated on a loaded machine; compare the ratios within
one run (envelope CPU / search CPU).

    PYTHONPATH=. python benchmarks/bench_envelope.py [--boxes 160] [--grid 13] [--quick]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # CPU time, not spinning BLAS threads

import numpy as np

from robustyaw.model.scenario import Scenario
from robustyaw.sim.worst import FIGURES, grid_worst, worst_case_search
from robustyaw.timevarying import burn_envelope

PAPER_GAINS = (0.5805691177424953, 0.432176864775)   # the report's recommendation (README)
OTHER_GAINS = (1.375943359375, 0.489501953125)       # its recommendation on other_vehicle.toml


def cases(quick: bool):
    paper = Scenario.paper()
    other = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
    out = [("paper [0.3, 0.7] s", paper, PAPER_GAINS),
           ("other_vehicle [1, 3] s", other, OTHER_GAINS)]
    if not quick:
        out += [("paper", paper, (0.9428, 0.2253)), ("paper", paper, (1.33, 0.2)),
                ("paper [0.4, 0.6] s", Scenario.from_dict({**paper.to_dict(), "t": [0.4, 0.6]}),
                 PAPER_GAINS),
                ("other_vehicle", other, (1.645, 0.2623)),
                ("other, box B, [1.5, 2.5] s", Scenario.from_dict(
                    {**other.to_dict(), "tau1": [0.004, 0.01], "tau2": [0.02, 0.035],
                     "zeta": [0.4, 0.6], "t": [1.5, 2.5]}), OTHER_GAINS)]
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--boxes", type=int, default=160)
    ap.add_argument("--grid", type=int, default=13)
    ap.add_argument("--quick", action="store_true", help="the two recommended pairs only")
    args = ap.parse_args(argv)
    print(f"{'case':28s} {'gains':18s} {'bound/worst (delta, rate, psi)':30s} {'boxes':>5s} "
          f"{'env s':>6s} {'verify s':>8s} {'search s':>8s} {'grid s':>6s}")
    for name, sc, gains in cases(args.quick):
        t = time.process_time()
        env = burn_envelope(sc, gains, max_boxes=args.boxes)
        t_env = time.process_time() - t
        t = time.process_time()
        ok = bool(env.verify(rigorous=True))
        t_ver = time.process_time() - t
        t = time.process_time()
        s = worst_case_search(*gains, sc)
        t_search = time.process_time() - t
        t = time.process_time()
        grid = grid_worst(*gains, sc, args.grid, span=sc.t)
        t_grid = time.process_time() - t
        searched = np.array([s.value(f) for f in FIGURES])
        worst = np.maximum(searched, grid)
        b = np.array([env.delta_peak_rad, env.delta_rate_peak_rad_s, env.psi_t1_rad])
        ratio = b / worst
        assert ok and np.all(ratio >= 1.0 - 1e-4), "envelope not verified or below a member"
        print(f"{name:28s} {str(tuple(round(g, 4) for g in gains)):18s} "
              f"{'  '.join(f'{r:6.3f}' for r in ratio):30s} {env.work['evaluated']:5d} "
              f"{t_env:6.2f} {t_ver:8.2f} {t_search:8.2f} {t_grid:6.2f}")
        print(f"{'':28s} bounds {np.round(b, 5).tolist()}, search {np.round(searched, 5).tolist()}"
              f", grid {np.round(grid, 5).tolist()}", flush=True)


if __name__ == "__main__":
    main()

"""Benchmark: batched Monte Carlo of the time-varying model vs one Radau solve per run.

Run: python benchmarks/bench_sim.py [n_runs]
Prints the batched time for n_runs (default 1000), the per-run time of the baseline
(scipy Radau, one run at a time, measured on 20 runs and scaled) and the ratio, plus the
accuracy of the batched integrator against Radau on the paper's case.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from robustyaw import Scenario
from robustyaw.sim.integrate import simulate, simulate_batch
from robustyaw.sim.montecarlo import box_draws, monte_carlo


def main(n: int = 1000) -> None:
    sc = Scenario.paper()
    box = sc.actuator_box
    span = {"t0": sc.simulation_span[0], "t_final": sc.simulation_span[1]}  # the burn window
    t0 = time.perf_counter()
    mc = monte_carlo(1.33, 0.2, sc, n=n, seed=0)
    t_batch = time.perf_counter() - t0
    draws = box_draws(*box, 20, seed=0)
    t0 = time.perf_counter()
    for t1, t2, z in draws:
        simulate(1.33, 0.2, t1, t2, z, n_out=401, **span)
    t_radau = (time.perf_counter() - t0) / len(draws)
    ref = simulate(1.33, 0.2, 0.001, 0.02, 0.4, n_out=401, **span)
    b = simulate_batch(1.33, 0.2, 0.001, 0.02, 0.4, **span)
    err = float(np.abs(b.x[0, 4] - ref.delta).max())
    print(f"batched Monte Carlo, {n} runs over t in {list(sc.simulation_span)} s (trapezoidal, "
          f"dt = 1e-4 s): {t_batch:.2f} s "
          f"({1e3 * t_batch / n:.2f} ms/run)")
    print(f"baseline scipy Radau, one run at a time: {1e3 * t_radau:.1f} ms/run "
          f"-> {n * t_radau:.1f} s for {n} runs")
    print(f"speed-up: {n * t_radau / t_batch:.1f}x")
    print(f"max |delta_batch - delta_radau| on the paper's case: {err:.2e} rad")
    print(f"max |delta| over the box for (1.33, 0.2): {mc.delta_abs_max:.4f} rad")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)

"""Benchmark: certified (tau1, zeta) map at fixed gains against brute-force eigenvalues.

Which steering machines does a gain pair tolerate? The plane tau1 in [0.001, 0.2] s,
zeta in [0.005, 0.9] (tau2 and a_psidelta over the paper's ranges) is mapped by
:func:`robustyaw.region.parameter_map.parameter_map` (proof per cell) and by brute
force: a grid of (tau1, zeta) points, each tested by the eigenvalues of its members at
3 x 3 values of (tau2, a_psidelta) (evidence only). Printed: certified share, brute-force
share, times and the ratio; for the paper's gains and for another gain pair.

Usage::

    python benchmarks/bench_parameter_map.py
"""

from __future__ import annotations

import time

import numpy as np

from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.family.yaw import YawFamily
from robustyaw.model.published import PAPER_GAINS
from robustyaw.model.scenario import Scenario
from robustyaw.region.parameter_map import parameter_map
from robustyaw.region.yaw_oracle import YawOracle

TAU1, ZETA = (0.001, 0.2), (0.005, 0.9)


def brute(gains, sc, n: int):
    """Share of an n x n grid whose 9 members are all stable (eigenvalues); seconds."""
    t0 = time.perf_counter()
    T1, Z = np.meshgrid(np.linspace(*TAU1, n), np.linspace(*ZETA, n))
    T2, B = np.meshgrid(np.linspace(*sc.tau2, 3), np.linspace(*sc.b_range, 3))
    ev = np.linalg.eigvals(closed_loop_matrix(T1[..., None, None], T2, Z[..., None, None],
                                              -B, *gains)).real.max(axis=(-1, -2, -3))
    return float(np.mean(ev < 0)), time.perf_counter() - t0, (T1, Z, ev)


def main() -> int:
    """Run the benchmark."""
    sc = Scenario.paper()
    fam = YawFamily(TAU1, sc.tau2, ZETA, sc.b_range)
    for gains in (PAPER_GAINS, (5.0, 0.6)):
        share, t_brute, (T1, Z, ev) = brute(gains, sc, 300)
        print(f"\ngains Kp = {gains[0]}, Kd = {gains[1]} s; brute force 300 x 300 x 9 members: "
              f"{100 * share:.1f} % stable in {t_brute:.2f} s (evidence)")
        for depth in (2, 4):
            t0 = time.perf_counter()
            m = parameter_map(fam, "tau1", "zeta", gains, grid=(8, 8), max_depth=depth,
                              oracle=YawOracle(fam))
            t_map = time.perf_counter() - t0
            t0 = time.perf_counter()
            ok = bool(m.verify(rigorous=True))
            t_ver = time.perf_counter() - t0
            bad = int(np.sum(m.contains(T1, Z) & (ev >= 0)))
            print(f"  certified map, depth {depth}: {100 * m.fraction:.1f} % in "
                  f"{m.cells.shape[0]} cells ({100 * m.fraction / share:.1f} % of brute force), "
                  f"{t_map:.2f} s (brute / map time {t_brute / t_map:.2f}); ball re-check "
                  f"{'passed' if ok else 'FAILED'} in {t_ver:.2f} s; brute-force points "
                  f"unstable inside certified cells: {bad}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

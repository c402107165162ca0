"""Benchmark: D-partition against brute-force gridding on the paper's member.

Member: t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4 (source paper Fig. 14;
``shared/ANCHORS.md``: stable area about 4,840, Kp up to about 336.9, Kd up to about
21.6), window Kp in [0, 400], Kd in [0, 25].

Baseline: a vectorised 400 x 400 cell-centred grid, every point tested by the roots of
its characteristic polynomial (companion eigenvalues, ``robustyaw.analyses.polynomials.roots``).
Accuracy is tracked as well as time: the D-partition area is compared with the grid
area and with the exact area from Green's theorem, ``A = |integral Kp dKd|`` along the
boundary curve (scipy quad), which needs neither method.

Run: ``python benchmarks/bench_dpartition.py [--repeat N] [--grid N]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import quad

from robustyaw.analyses.dpartition import stability_region
from robustyaw.analyses.polynomials import roots
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.vehicle import Vehicle

WINDOW = ((0.0, 400.0), (0.0, 25.0))
TAU1, TAU2, ZETA, T = 0.001, 0.02, 0.4, 0.6


def exact_area(a: float) -> float:
    """Area enclosed by Kp(w), Kd(w) (w from 0 to the Kp = 0 crossing) and Kp = 0."""
    c2 = 2 * ZETA * TAU1 * TAU2 + TAU2**2
    c1 = TAU1 + 2 * ZETA * TAU2
    c3 = TAU1 * TAU2**2
    kp = lambda w: w**2 * (1 - c2 * w**2) / -a  # noqa: E731
    dkd = lambda w: (2 * w * c1 - 4 * c3 * w**3) / -a  # noqa: E731
    val, _ = quad(lambda w: kp(w) * dkd(w), 0.0, 1.0 / np.sqrt(c2), limit=200)
    return abs(val)


def grid_area(p0, p1, p2, n: int) -> tuple[float, float, float]:
    (a, b), (c, d) = WINDOW
    kp = a + (np.arange(n) + 0.5) * (b - a) / n
    kd = c + (np.arange(n) + 0.5) * (d - c) / n
    KP, KD = np.meshgrid(kp, kd, indexing="ij")
    coeffs = p0 + KP[..., None] * p1 + KD[..., None] * p2
    stable = np.all(roots(coeffs).real < 0.0, axis=-1)
    area = stable.mean() * (b - a) * (d - c)
    return float(area), float(KP[stable].max()), float(KD[stable].max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--grid", type=int, default=400)
    args = ap.parse_args()
    a = Vehicle.paper().a_psidelta(T)
    p0, p1, p2 = characteristic_coefficients(TAU1, TAU2, ZETA, a)

    stability_region(p0, p1, p2, WINDOW)  # warm-up (imports, caches)
    t0 = time.perf_counter()
    for _ in range(args.repeat):
        region = stability_region(p0, p1, p2, WINDOW)
    t_dp = (time.perf_counter() - t0) / args.repeat

    t0 = time.perf_counter()
    g_area, g_kp, g_kd = grid_area(p0, p1, p2, args.grid)
    t_grid = time.perf_counter() - t0

    exact = exact_area(a)
    print(f"member: t = {T} s, a_psidelta = {a:.6f}, tau1 = {TAU1}, tau2 = {TAU2}, zeta = {ZETA}")
    print(f"D-partition : area {region.area:10.3f}  Kp max {region.max_k1:8.3f}  "
          f"Kd max {region.max_k2:7.4f}  time {t_dp * 1e3:8.2f} ms (mean of {args.repeat})")
    print(f"grid {args.grid}x{args.grid}: area {g_area:10.3f}  Kp max {g_kp:8.3f}  "
          f"Kd max {g_kd:7.4f}  time {t_grid * 1e3:8.2f} ms")
    print(f"exact (Green's theorem, quad): area {exact:.3f}")
    print(f"time ratio grid / D-partition: {t_grid / t_dp:.1f}")
    print(f"area difference D-partition - grid : {region.area - g_area:+.3f} "
          f"({(region.area - g_area) / g_area:+.3%})")
    print(f"area difference D-partition - exact: {region.area - exact:+.2e} "
          f"({(region.area - exact) / exact:+.2e} relative)")


if __name__ == "__main__":
    main()

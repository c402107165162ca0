"""Benchmark: the robust gain region on Scenario.paper() vs brute-force gridding.

Prints, ready to paste into the README:

- wall and CPU time of the sampled region (D-partition intersection) and of the
  certified region (value-set quadtree), their areas and certified / sampled;
- the time brute-force gridding takes for the same sampled region at the same
  member resolution (gain grid x actuator samples x instants, Routh-Hurwitz in
  numpy, vectorised in chunks), its area, and the time ratio;
- a re-verification of every certified cell from its stored certificate.

Usage::

    python benchmarks/bench_region.py              # 201 x 201 brute-force grid (ANCHORS.md)
    python benchmarks/bench_region.py --grid 101   # quicker brute force

Absolute times drift between machines (and with load): quote the ratios.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import RegionResolution, robust_gain_region


def brute_force(scenario: Scenario, members: np.ndarray, n_grid: int, chunk: int = 2_000_000):
    """Stable fraction of an ``n_grid x n_grid`` gain grid for every member (Routh)."""
    (p0, p1), (d0, d1) = scenario.kp_range, scenario.kd_range
    kp, kd = np.meshgrid(np.linspace(p0, p1, n_grid), np.linspace(d0, d1, n_grid))
    kp, kd = kp.ravel(), kd.ravel()
    a = -members[:, 4]
    c0, c1, c2 = characteristic_coefficients(members[:, 1], members[:, 2], members[:, 3], a)
    stable = np.ones(kp.size, dtype=bool)
    step = max(1, chunk // members.shape[0])
    for i in range(0, kp.size, step):
        sl = slice(i, i + step)
        polys = c0[None] + kp[sl, None, None] * c1[None] + kd[sl, None, None] * c2[None]
        stable[sl] = np.all(hurwitz_stable(polys), axis=1)
    cell = (p1 - p0) / (n_grid - 1) * (d1 - d0) / (n_grid - 1)
    return {
        "area": float(stable.sum() * cell),
        "max_kp": float(kp[stable].max()) if stable.any() else None,
        "max_kd": float(kd[stable].max()) if stable.any() else None,
        "points": int(kp.size),
        "polynomials": int(kp.size * members.shape[0]),
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=201, help="brute-force gain grid per axis")
    ap.add_argument("--skip-brute", action="store_true", help="skip the brute force")
    args = ap.parse_args(argv)

    sc = Scenario.paper()
    res = RegionResolution()
    c0, w0 = time.process_time(), time.perf_counter()
    g = robust_gain_region(sc, resolution=res)
    cpu_total = time.process_time() - c0
    wall_total = time.perf_counter() - w0
    w1 = time.perf_counter()
    ok = g.certified.verify_all()
    t_verify = time.perf_counter() - w1
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    finest = (70.0 / (res.grid[0] * 2**res.max_depth), 3.0 / (res.grid[1] * 2**res.max_depth))
    print("## robust gain region, Scenario.paper() (Kp [0, 70], Kd [0, 3])")
    print()
    print(f"members sampled: {g.sampled.members.shape[0]} "
          f"({g.sampled.details['n_actuator_samples']} actuator samples x "
          f"{len(g.sampled.details['instants'])} instants); certified cells: coarse "
          f"{res.grid[0]}x{res.grid[1]}, depth {res.max_depth} (finest cell "
          f"{finest[0]:.4g} x {finest[1]:.4g})")
    print()
    print("| quantity | value |")
    print("|---|---|")
    print(f"| sampled region time | {g.timings['sampled']:.2f} s wall, "
          f"{g.timings['sampled_cpu']:.2f} s CPU |")
    print(f"| certified region time | {g.timings['certified']:.2f} s wall, "
          f"{g.timings['certified_cpu']:.2f} s CPU |")
    print(f"| both, CPU time | {cpu_total:.2f} s (wall {wall_total:.2f} s) |")
    print(f"| sampled area (evidence) | {g.sampled.area:.3f} "
          f"(Kp up to {g.sampled.max_kp:.2f}, Kd up to {g.sampled.max_kd:.3f}) |")
    print(f"| certified area (proof) | {g.certified.area:.3f} "
          f"({g.certified.cells.shape[0]} cells, "
          f"{g.certified.certificates.n_intervals} frequency intervals) |")
    print(f"| certified / sampled | {100 * g.conservatism:.2f} % |")
    print(f"| re-verify all certificates | {t_verify:.2f} s, all valid: {bool(ok.all())} |")
    print(f"| peak RSS | {rss_mb:.0f} MB |")
    if not args.skip_brute:
        w2, c2 = time.perf_counter(), time.process_time()
        bf = brute_force(sc, g.sampled.members, args.grid)
        t_bf = time.perf_counter() - w2
        cpu_bf = time.process_time() - c2
        print(f"| brute force {args.grid}x{args.grid} x {g.sampled.members.shape[0]} members "
              f"(Routh, numpy) | {t_bf:.1f} s wall ({cpu_bf:.1f} s CPU), area "
              f"{bf['area']:.3f}, Kp up to "
              f"{bf['max_kp']:.2f}, Kd up to {bf['max_kd']:.3f} |")
        both = g.timings["sampled_cpu"] + g.timings["certified_cpu"]
        print(f"| brute force / sampled region time | {t_bf / g.timings['sampled']:.0f} x "
              f"wall, {cpu_bf / g.timings['sampled_cpu']:.0f} x CPU |")
        print(f"| brute force / (sampled + certified) time | "
              f"{t_bf / (g.timings['sampled'] + g.timings['certified']):.0f} x wall, "
              f"{cpu_bf / both:.0f} x CPU |")
    print()
    print("Reference (shared/ANCHORS.md): brute-force area ~64.1, Kp ~50.4, Kd ~2.36; "
          "glob_stab certified 58.3 / 61.4 / 62.9 at 64^2 / 128^2 / 256^2 cells "
          "(45 / 128 / 411 s).")
    print()
    print(g.summary())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Benchmark: the certified robust gain region on several scenarios vs brute force.

For each scenario (the paper's box and window; the paper's box with a wide gain
window; a wide actuator box with the default and a wide gain window) it prints the
sampled region (D-partition intersection) and the certified region (adaptive
branch and bound) with their times, the certified / sampled ratio and the tightness
stop, the rigorous re-verification time, the peak memory of the run (each scenario in
its own process), and brute-force gridding over the *same members* (Routh-Hurwitz
in numpy on an ``n x n`` grid over the sampled region's bounding box) with the time
ratio.

Usage::

    python benchmarks/bench_region.py                  # all scenarios, 201 x 201 brute force
    python benchmarks/bench_region.py --only paper --grid 101
    python benchmarks/bench_region.py --skip-brute --no-rigorous

Absolute times drift between machines and with load: quote the ratios (and CPU time).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import time

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import robust_gain_region

PAPER = Scenario.paper()
WIDE = {"tau1": (0.002, 0.05), "tau2": (0.005, 0.06), "zeta": (0.05, 0.9)}
SCENARIOS = {
    "paper": dict(tau1=PAPER.tau1, tau2=PAPER.tau2, zeta=PAPER.zeta),
    "paper-wide-window": dict(tau1=PAPER.tau1, tau2=PAPER.tau2, zeta=PAPER.zeta,
                              kp_range=(0.0, 1000.0), kd_range=(0.0, 50.0)),
    "wide-box": dict(**WIDE),
    "wide-box-wide-window": dict(**WIDE, kp_range=(0.0, 400.0), kd_range=(0.0, 25.0)),
}


def brute_force(members: np.ndarray, bounds, n_grid: int, chunk: int = 2_000_000):
    """Stable area of an ``n_grid x n_grid`` gain grid over ``bounds``, every member."""
    (p0, p1), (d0, d1) = bounds
    kp, kd = np.meshgrid(np.linspace(p0, p1, n_grid), np.linspace(d0, d1, n_grid))
    kp, kd = kp.ravel(), kd.ravel()
    c0, c1, c2 = characteristic_coefficients(members[:, 1], members[:, 2], members[:, 3],
                                             -members[:, 4])
    stable = np.ones(kp.size, dtype=bool)
    step = max(1, chunk // members.shape[0])
    for i in range(0, kp.size, step):
        sl = slice(i, i + step)
        polys = c0[None] + kp[sl, None, None] * c1[None] + kd[sl, None, None] * c2[None]
        stable[sl] = np.all(hurwitz_stable(polys), axis=1)
    cell = (p1 - p0) / (n_grid - 1) * (d1 - d0) / (n_grid - 1)
    return float(stable.sum() * cell)


def run_one(name: str, n_grid: int, brute: bool, rigorous: bool, out) -> None:
    sc = Scenario(t=(0.3, 0.7), name=name, **SCENARIOS[name])
    c0 = time.process_time()
    g = robust_gain_region(sc)
    cpu = time.process_time() - c0
    row = {"name": name, "sampled": g.sampled.area, "certified": g.certified.area,
           "ratio": g.conservatism, "t_sampled": g.timings["sampled"],
           "t_certified": g.timings["certified"], "cpu": cpu,
           "tightness": g.certified.tightness.value,
           "undecided": g.certified.undecided_share, "cells": g.certified.cells.shape[0],
           "boxes": g.certified.certificates.n_boxes,
           "paper_gains": bool(g.certified.contains(1.33, 0.2)),
           "window": (sc.kp_range, sc.kd_range)}
    t = time.perf_counter()
    row["verify_ok"] = bool(g.certified.verify_all().all())
    row["t_verify"] = time.perf_counter() - t
    if rigorous:
        t = time.perf_counter()
        row["rigorous_ok"] = float(g.certified.verify_all(rigorous=True, jobs=2).mean())
        row["t_rigorous"] = time.perf_counter() - t
    row["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if brute:
        x0, y0, x1, y1 = g.sampled.geometry.bounds
        bounds = ((max(sc.kp_range[0], x0 - 0.05 * (x1 - x0)), x1 + 0.05 * (x1 - x0)),
                  (max(sc.kd_range[0], y0 - 0.05 * (y1 - y0)), y1 + 0.05 * (y1 - y0)))
        t = time.perf_counter()
        row["brute"] = brute_force(g.sampled.members, bounds, n_grid)
        row["t_brute"] = time.perf_counter() - t
    out.put(row)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=201, help="brute-force gain grid per axis")
    ap.add_argument("--only", choices=sorted(SCENARIOS), action="append")
    ap.add_argument("--skip-brute", action="store_true")
    ap.add_argument("--no-rigorous", action="store_true")
    args = ap.parse_args(argv)
    ctx = mp.get_context("spawn")
    rows = []
    for name in args.only or list(SCENARIOS):
        q = ctx.Queue()
        p = ctx.Process(target=run_one, args=(name, args.grid, not args.skip_brute,
                                              not args.no_rigorous, q))
        p.start()
        rows.append(q.get())
        p.join()
    print("| scenario | gain window | sampled area | certified area | certified / sampled | "
          "stop | sampled s | certified s | CPU s | peak RSS | verify s | rigorous verify | "
          "paper gains certified | brute force (same members) | brute / (sampled + "
          "certified) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        rig = (f"{100 * r['rigorous_ok']:.2f} % of cells in {r['t_rigorous']:.1f} s"
               if "rigorous_ok" in r else "-")
        bf = (f"{r['brute']:.4g} in {r['t_brute']:.1f} s" if "brute" in r else "-")
        ratio = (f"{r['t_brute'] / (r['t_sampled'] + r['t_certified']):.0f} x"
                 if "brute" in r else "-")
        (a, b), (c, d) = r["window"]
        print(f"| {r['name']} | Kp {a:g}-{b:g}, Kd {c:g}-{d:g} | {r['sampled']:.4g} | "
              f"{r['certified']:.4g} ({r['cells']} cells, {r['boxes']} boxes) | "
              f"{100 * r['ratio']:.2f} % | {r['tightness']} (undecided "
              f"{100 * r['undecided']:.2f} %) | {r['t_sampled']:.2f} | {r['t_certified']:.2f} | "
              f"{r['cpu']:.2f} | {r['rss_mb']:.0f} MB | {r['t_verify']:.2f} (ok "
              f"{r['verify_ok']}) | {rig} | {r['paper_gains']} | {bf} | {ratio} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

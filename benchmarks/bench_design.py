"""Benchmark: the design trade-off (Pareto front, recommendation) and margins over the box.

Run: python benchmarks/bench_design.py [--quick]

Prints, in one run:

1. the adaptive Pareto front (coarse grid + refinement around the front) against a
   brute-force grid at the front's final step over the same window: times, ratio, and
   how far the adaptive front falls short of the brute-force one (worst ratio gap at
   equal peak);
2. the recommendation (criterion, figures, Monte Carlo confirmation) and the zeta
   specification that would make the paper's gains meet the engine limit;
3. margins over the box (vectorised) against python-control looping over the members
   (``stability_margins`` + ``disk_margins`` per member, timed on 40 members and scaled);
4. the global worst-case search against the Monte Carlo worst (1,000 runs) and a
   brute-force 15^3 grid of the box: worst values and times, at the recommended and the
   paper's gains;
5. the same design on a non-paper scenario (tau1 in [0.002, 0.02] s, tau2 in
   [0.01, 0.04] s, zeta in [0.2, 0.6], burn window [0.35, 0.65] s) and on
   examples/scenarios/other_vehicle.toml (burn 1-3 s, 7 deg limit).

Every figure is over the scenario's simulation span (its burn window), from the vehicle's
initial state at the span's start.

Seeded; every figure is sampled evidence except region membership.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from robustyaw import Scenario, robust_gain_region
from robustyaw.design.damping import screening_damping
from robustyaw.design.margins import box_margins, loop_transfer_function
from robustyaw.design.pareto import nondominated, pareto_front
from robustyaw.design.performance import worst_case_performance
from robustyaw.design.spec import zeta_spec
from robustyaw.design.tradeoff import pareto_design


def front_vs_brute(sc, region, n_grid, levels):
    t0 = time.perf_counter()
    f = pareto_front(region, sc, n_grid=n_grid, levels=levels)
    t_front = time.perf_counter() - t0
    (kp0, _), (kd0, _) = sc.kp_range, sc.kd_range
    kp1, kd1 = f.candidates.kp.max(), f.candidates.kd.max()
    sp, sd = f.step
    t0 = time.perf_counter()
    KP, KD = np.meshgrid(np.arange(kp0, kp1 + sp / 2, sp), np.arange(kd0, kd1 + sd / 2, sd))
    kp, kd = KP.ravel(), KD.ravel()
    v = sc.vehicle
    keep = np.abs(kp * v.psi0 + kd * v.psi_rate0) <= 3.0 * v.delta_limit
    kp, kd = kp[keep], kd[keep]
    ok = region.certified.contains(kp, kd)
    kp, kd = kp[ok], kd[ok]
    w = worst_case_performance(kp, kd, f.design_set, vehicle=v, dt=f.dt,
                               t_span=sc.simulation_span)
    damp = screening_damping(sc, kp, kd)
    t_brute = time.perf_counter() - t0
    gaps, best = [], []
    limit = v.delta_limit
    for mask_a, mask_b in ((np.ones(len(f.candidates), bool), np.ones(kp.size, bool)),
                           (f.damping >= f.min_damping, damp >= f.min_damping)):
        idx = np.flatnonzero(mask_b)[nondominated(w.peak[mask_b], w.ratio[mask_b])]
        ca = f.candidates.take(np.flatnonzero(mask_a))
        idx = idx[w.peak[idx] >= ca.peak.min()]      # the peak range both fronts cover
        g = [float(ca.ratio[ca.peak <= w.peak[i]].min() - w.ratio[i]) for i in idx]
        gaps.append((max(g), float(w.peak[idx[int(np.argmax(g))]])))
        best.append((float(ca.ratio[ca.peak <= limit].min(initial=np.inf)),
                     float(w.ratio[mask_b & (w.peak <= limit)].min(initial=np.inf))))
    print(f"  adaptive front (grid {n_grid}, {levels} levels): {len(f.candidates)} pairs "
          f"evaluated in {t_front:.2f} s; final step ({sp:.4g}, {sd:.4g})")
    print(f"  brute-force grid at that step: {kp.size} pairs in {t_brute:.2f} s")
    print(f"  speed-up {t_brute / t_front:.1f}x; worst ratio gap of the adaptive front at "
          f"equal peak: {gaps[0][0]:+.2e} at peak {gaps[0][1]:.3f} rad (all certified), "
          f"{gaps[1][0]:+.2e} at {gaps[1][1]:.3f} rad (damping >= "
          f"{f.min_damping:g}); negative = adaptive better (refined off-grid)")
    print(f"  best worst ratio within the engine limit, adaptive / brute force: "
          f"{best[0][0]:.4f} / {best[0][1]:.4f} (all certified), {best[1][0]:.4f} / "
          f"{best[1][1]:.4f} (damping >= {f.min_damping:g})")
    return w, kp, kd, damp


def design_report(sc, region, label):
    t0 = time.perf_counter()
    d = pareto_design(region, sc, paper_gains=(1.33, 0.2) if label == "paper" else None,
                      extra_marks={"previous recommendation (0.9428, 0.2253)":
                                   (0.9428, 0.2253)} if label == "paper" else None)
    t_design = time.perf_counter() - t0
    print(f"  pareto_design in {t_design:.1f} s")
    print("  " + d.summary().replace("\n", "\n  "))
    for c in d.costs():
        print(f"  cost of {c['label']}: best ratio {c['best_ratio_with']} with, "
              f"{c['best_ratio_without']} without")
    for r in d.margin_front():
        print(f"  phase margin >= {r['pm_min_deg']:g} deg: best ratio {r['best_ratio']} at "
              f"({r['kp']}, {r['kd_s']}), peak {r['peak_delta_rad']}")
    if label == "paper":
        t0 = time.perf_counter()
        z = zeta_spec(sc)
        print(f"  zeta spec in {time.perf_counter() - t0:.1f} s: {z.summary()}")
    return d


def search_vs_monte_carlo(sc, kp, kd, n_grid=15):
    """Global search against the Monte Carlo worst and a brute-force grid of the box."""
    from robustyaw.sim.integrate import simulate_extremes
    from robustyaw.sim.montecarlo import monte_carlo
    from robustyaw.sim.worst import worst_case_search

    t0 = time.process_time()
    mc = monte_carlo(kp, kd, sc, n=1000)
    t_mc = time.process_time() - t0
    t0 = time.process_time()
    s = worst_case_search(kp, kd, sc, seeds=mc.samples)
    t_s = time.process_time() - t0
    g = [np.linspace(lo, hi, n_grid) for lo, hi in sc.actuator_box]
    T1, T2, Z = (x.ravel() for x in np.meshgrid(*g, indexing="ij"))
    t0 = time.process_time()
    e = simulate_extremes(kp, kd, T1, T2, Z, vehicle=sc.vehicle, t0=sc.simulation_span[0],
                          t_final=sc.simulation_span[1], dt=1e-4)
    t_g = time.process_time() - t0
    print(f"  ({kp:.4g}, {kd:.4g}) over t in {list(sc.simulation_span)} s:")
    print(f"    peak |delta|: search {s.value('peak_delta'):.6f} rad ({s.n_evaluations} runs, "
          f"{t_s:.2f} s CPU), Monte Carlo {mc.delta_abs_max:.6f} (1000 runs, {t_mc:.2f} s), "
          f"grid {n_grid}^3 {e.delta_abs_max.max():.6f} ({t_g:.2f} s)")
    print(f"    peak |delta'|: search {s.value('peak_delta_rate'):.4f} rad/s, Monte Carlo "
          f"{mc.delta_rate_abs_max_per_run.max():.4f}, grid {e.delta_rate_abs_max.max():.4f}")
    print(f"    |psi(t1)|: search {s.value('psi_t1'):.6f} rad, Monte Carlo "
          f"{mc.psi_abs_final_per_run.max():.6f}, grid {np.abs(e.psi_final).max():.6f}")
    for w in s.worst.values():
        print(f"    worst {w.figure}: {w.member} ({'corner' if w.at_corner else 'interior'})")


def margins_vs_control(sc, kp, kd):
    import control

    t0 = time.perf_counter()
    m = box_margins(sc, kp, kd)
    t_vec = time.perf_counter() - t0
    sample = m.members[np.linspace(0, len(m.members) - 1, 40).astype(int)]
    t0 = time.perf_counter()
    dms = []
    for t1, t2, z, _, a in sample:
        L = loop_transfer_function(t1, t2, z, a, kp, kd)
        control.stability_margins(L, returnall=True)
        dms.append(control.disk_margins(L, m.omega)[0])
    t_loop = (time.perf_counter() - t0) / len(sample) * len(m.members)
    print(f"  box_margins: {len(m.members)} members x {m.omega.size} frequencies in "
          f"{t_vec:.2f} s; python-control loop (scaled from 40 members): {t_loop:.1f} s; "
          f"speed-up {t_loop / t_vec:.1f}x")
    print("  " + m.summary().replace("\n", "\n  "))


def main(quick: bool = False) -> None:
    sc = Scenario.paper()
    t0 = time.perf_counter()
    region = robust_gain_region(sc)
    print(f"paper scenario: certified region {region.certified.area:.2f} in "
          f"{time.perf_counter() - t0:.1f} s")
    print("1. Pareto front vs brute force")
    for levels in ((2,) if quick else (3, 4)):
        front_vs_brute(sc, region, 13, levels)
    print("2. Recommendation")
    d = design_report(sc, region, "paper")
    print("3. Margins")
    margins_vs_control(sc, *d.recommended)
    margins_vs_control(sc, 1.33, 0.2)
    print("4. Global worst-case search against the Monte Carlo and a grid")
    for g in (d.recommended, (1.33, 0.2), (0.9428, 0.2253)):
        search_vs_monte_carlo(sc, *g)
    if quick:
        return
    print("5. Non-paper scenarios")
    wide = Scenario(tau1=(0.002, 0.02), tau2=(0.01, 0.04), zeta=(0.2, 0.6), t=(0.35, 0.65),
                    name="tau1 [0.002, 0.02], tau2 [0.01, 0.04], zeta [0.2, 0.6], t [0.35, 0.65]")
    region_w = robust_gain_region(wide)
    print(f"  certified region {region_w.certified.area:.2f}")
    front_vs_brute(wide, region_w, 13, 3)
    dw = design_report(wide, region_w, "wide")
    margins_vs_control(wide, *dw.recommended)
    from pathlib import Path
    other = Scenario.from_toml(Path(__file__).resolve().parents[1] / "examples" / "scenarios"
                               / "other_vehicle.toml")
    region_o = robust_gain_region(other)
    do = design_report(other, region_o, "other vehicle")
    search_vs_monte_carlo(other, *do.recommended)


if __name__ == "__main__":
    main("--quick" in sys.argv)

"""Benchmark of the proven time-varying gain region (union of LMI-certified gain cells).

Per scenario (the paper's and one that is not): the frozen-time certified region
(value-set quadtree, :func:`robustyaw.region.gain_region.robust_gain_region`), the
time-varying region within a CPU budget (its area, the ratio to the frozen-time area,
cells and area per CPU second, the number of LMI solves) against the baseline in the
same run: the previous refinement (breadth-first flood fill over 1.0 x 0.5 cells,
quadrants down to depth 3; the module as of git revision ``--baseline-rev``, run from
``git show``) at the same budget, and at the report's budget (8 s CPU). Then the
measured hit rate of certificate reuse (each certified cell's Lyapunov function
carried over to its four neighbours of the same size, checked by their own verify()),
the cost of one gain-pair test (a single-point LMI of
:mod:`robustyaw.timevarying.gain_cell` and the sub-box test
:func:`robustyaw.timevarying.certify.time_varying_certificate`), and the finite-burn
bounds for the recommended gains. Deterministic (no randomness); CPU time is what the
budgets count, wall times are printed but depend on the machine's load.

Usage::

    python benchmarks/bench_tvregion.py                  # 45 s CPU budget per scenario
    python benchmarks/bench_tvregion.py --budget 120 --no-baseline
    python benchmarks/bench_tvregion.py --ladder         # conservatism steps, measured
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robustyaw.model.scenario import Scenario  # noqa: E402
from robustyaw.region.gain_region import robust_gain_region  # noqa: E402
from robustyaw.timevarying.cell_geometry import Coordinates  # noqa: E402
from robustyaw.timevarying.cell_region import (  # noqa: E402
    RegionSettings,
    time_varying_gain_region,
)
from robustyaw.timevarying.certify import time_varying_certificate  # noqa: E402
from robustyaw.timevarying.finite_burn import finite_burn_certificate  # noqa: E402
from robustyaw.timevarying.gain_cell import certify_cell, transfer_certificate  # noqa: E402

PAIR = (2.0, 1.0)
OTHER = Scenario(tau1=(0.002, 0.005), tau2=(0.015, 0.025), zeta=(0.2, 0.4), t=(0.4, 0.6),
                 kp_range=(0.0, 30.0), kd_range=(0.0, 3.0), name="other box (not the paper's)")
RECOMMENDED = (0.2975, 0.825)


def timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


LADDER = (
    ("cascade coordinates, P(theta, a) affine", Coordinates.CASCADE, 1),
    ("tracking coordinates, P affine", Coordinates.TRACKING, 1),
    ("natural coordinates, quadratic (one P)", Coordinates.NATURAL, 0),
    ("natural coordinates, P affine in a", Coordinates.NATURAL, 1),
    ("natural coordinates, P piecewise in a (2)", Coordinates.NATURAL, 2),
    ("natural coordinates, P piecewise in a (3)", Coordinates.NATURAL, 3),
)


def ladder(sc: Scenario) -> None:
    """Conservatism steps on a fixed set of 1.0 x 0.5 gain cells: certified area, CPU."""
    cells = [((kp, kp + 1.0), (kd, kd + 0.5)) for kp in (0.5, 1.5, 2.5, 3.5)
             for kd in (0.5, 1.0, 1.5)]
    print(f"conservatism ladder: {len(cells)} cells of 1.0 x 0.5 in Kp [0.5, 4.5], "
          f"Kd [0.5, 2.0] (area {0.5 * len(cells):g})")
    for label, coords, pieces in LADDER:
        c0 = time.process_time()
        ok = sum(certify_cell(kp, kd, sc.actuator_box, sc.a_range, sc.a_rate_bound,
                              n_pieces=pieces, coordinates=coords).certified
                 for kp, kd in cells)
        print(f"  {label:45s}: {ok:2d} cells certified (area {0.5 * ok:g}), "
              f"{time.process_time() - c0:.1f} s CPU")


def baseline_module(rev: str):
    """The region module as of git revision ``rev`` (None when git cannot show it)."""
    root = Path(__file__).resolve().parents[1]
    try:
        src = subprocess.run(["git", "show", f"{rev}:robustyaw/timevarying/cell_region.py"],
                             cwd=root, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    path = Path(tempfile.mkdtemp()) / f"cell_region_{rev}.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = mod                  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def region_line(label: str, reg, cpu: float) -> str:
    """Area, ratio to the frozen-time area, cells and area per CPU second."""
    n = len(reg.certificates)
    return (f"  {label:34s} area {reg.area:6.3f} = {100 * reg.area_ratio:5.1f} % of frozen; "
            f"{n:3d} cells, {reg.n_solves:3d} LMI solves in {cpu:5.1f} s CPU: "
            f"{n / cpu:.2f} cells/s, {reg.area / cpu:.3f} area/s")


def reuse_study(reg) -> str:
    """Each certified cell's certificate carried to its 4 same-size neighbours."""
    tried = passed = 0
    c0 = time.process_time()
    for c in reg.certificates:
        wk, wd = c.kp[1] - c.kp[0], c.kd[1] - c.kd[0]
        for sk, sd in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            kp = (c.kp[0] + sk * wk, c.kp[1] + sk * wk)
            kd = (c.kd[0] + sd * wd, c.kd[1] + sd * wd)
            if min(kp[0], kd[0]) < 0:
                continue
            tried += 1
            passed += bool(transfer_certificate(c, kp, kd).verify())
    ms = 1e3 * (time.process_time() - c0) / max(tried, 1)
    return (f"  reuse: certificates carried to same-size neighbours pass on {passed} of "
            f"{tried} ({ms:.1f} ms CPU per check, against one solve of "
            f"{reg.cpu_time / max(reg.n_solves, 1):.2f} s CPU)")


def compare(sc, frozen, budget: float, base) -> None:
    """New refinement against the baseline at the same CPU budget."""
    # the region's budget is LMI solves (work): about 1.5 solves per CPU second on a
    # quiet machine (0.5-0.9 s a solve), so the two refinements get about the same CPU
    solves = max(1, round(1.5 * budget))
    new, _, c_new = timed(lambda: time_varying_gain_region(
        sc, RegionSettings(max_solves=solves), frozen=frozen))
    print(f" budget {budget:g} s CPU (this version: {solves} LMI solves):")
    print(region_line("best first (this version)", new, c_new))
    if base is not None:
        old, _, c_old = timed(lambda: base.time_varying_gain_region(
            sc, base.RegionSettings(time_budget=budget), frozen=frozen))
        print(region_line("breadth first (baseline)", old, c_old))
        print(f"  ratio new / baseline: area {new.area / max(old.area, 1e-12):.2f}x, "
              f"area per CPU s {(new.area / c_new) / max(old.area / c_old, 1e-12):.2f}x")
    ok, _, c_v = timed(new.verify_all)
    print(f"  verify_all (every cell re-checked from its numbers): {bool(ok)} in "
          f"{c_v:.2f} s CPU")
    return new


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=45.0, help="CPU-time budget (s)")
    ap.add_argument("--report-budget", type=float, default=8.0,
                    help="second budget, the report's (0: skip)")
    ap.add_argument("--baseline-rev", default="00241c3",
                    help="git revision of the baseline refinement")
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument("--no-burn", action="store_true", help="skip the finite-burn bounds")
    ap.add_argument("--ladder", action="store_true",
                    help="only the conservatism ladder on the paper scenario")
    args = ap.parse_args(argv)
    if args.ladder:
        ladder(Scenario.paper())
        return 0
    base = None if args.no_baseline else baseline_module(args.baseline_rev)
    if base is None and not args.no_baseline:
        print(f"baseline {args.baseline_rev} not available (git show failed): skipped")
    for sc in (Scenario.paper(), OTHER):
        print(f"== {sc.name}")
        frozen, w_f, c_f = timed(lambda sc=sc: robust_gain_region(sc))
        cert = frozen.certified
        print(f"frozen-time certified area {cert.area:.4g} ({cert.cells.shape[0]} cells) in "
              f"{w_f:.1f} s wall, {c_f:.1f} s CPU")
        kp, kd = PAIR
        pt, w_p, c_p = timed(lambda sc=sc: certify_cell(
            (PAIR[0],) * 2, (PAIR[1],) * 2, sc.actuator_box, sc.a_range, sc.a_rate_bound,
            n_pieces=1))
        old, w_o, c_o = timed(lambda sc=sc: time_varying_certificate(*PAIR, scenario=sc))
        print(f"baseline, one gain pair ({kp}, {kd}): single-point LMI {w_p:.2f} s wall "
              f"{c_p:.2f} s CPU (certified {pt.certified}); sub-box test {w_o:.2f} s wall "
              f"{c_o:.2f} s CPU ({old.verdict.value}, {len(old.sub_boxes)} sub-boxes)")
        reg = compare(sc, frozen, args.budget, base)
        print(reuse_study(reg))
        if args.report_budget:
            compare(sc, frozen, args.report_budget, base)
        if not args.no_burn:
            fb, w_b, c_b = timed(lambda sc=sc: finite_burn_certificate(*RECOMMENDED, sc))
            print(fb.summary())
            print(f"finite-burn bounds: {w_b:.1f} s wall, {c_b:.1f} s CPU; verify "
                  f"{bool(fb.verify())}; "
                  f"delta bound {fb.delta_bound:.4f} rad vs limit "
                  f"{sc.vehicle.delta_limit:.4f} rad"
                  + ("" if math.isnan(fb.delta_bound) else
                     f" ({'within' if fb.delta_bound <= sc.vehicle.delta_limit else 'above'})"))
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

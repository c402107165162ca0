"""Benchmark of the proven time-varying gain region (union of LMI-certified gain cells).

Per scenario (the paper's and one that is not): the frozen-time certified region
(value-set quadtree, :func:`robustyaw.region.gain_region.robust_gain_region`), the
time-varying region within a time budget (its area, the ratio to the frozen-time area,
wall and CPU time, the number of LMI solves), and the baseline cost of one gain-pair
test: a single-point LMI of :mod:`robustyaw.timevarying.gain_cell` and the sub-box
test :func:`robustyaw.timevarying.certify.time_varying_certificate`. Then the finite-burn
bounds for the recommended gains. Deterministic (no randomness).

Usage::

    python benchmarks/bench_tvregion.py                  # 45 s CPU budget per scenario
    python benchmarks/bench_tvregion.py --budget 120 --pieces 1
    python benchmarks/bench_tvregion.py --ladder         # conservatism steps, measured
"""

from __future__ import annotations

import argparse
import math
import sys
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
from robustyaw.timevarying.gain_cell import certify_cell  # noqa: E402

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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=45.0, help="CPU-time budget (s)")
    ap.add_argument("--pieces", type=int, default=1, help="pieces of P in a")
    ap.add_argument("--cell", type=float, nargs=2, default=(1.0, 0.5), help="base cell")
    ap.add_argument("--depth", type=int, default=3)
    ap.add_argument("--no-burn", action="store_true", help="skip the finite-burn bounds")
    ap.add_argument("--ladder", action="store_true",
                    help="only the conservatism ladder on the paper scenario")
    args = ap.parse_args(argv)
    if args.ladder:
        ladder(Scenario.paper())
        return 0
    for sc in (Scenario.paper(), OTHER):
        print(f"== {sc.name}")
        frozen, w_f, c_f = timed(lambda sc=sc: robust_gain_region(sc))
        cert = frozen.certified
        print(f"frozen-time certified area {cert.area:.4g} ({cert.cells.shape[0]} cells) in "
              f"{w_f:.1f} s wall, {c_f:.1f} s CPU")
        kp, kd = PAIR
        pt, w_p, c_p = timed(lambda sc=sc: certify_cell(
            (PAIR[0],) * 2, (PAIR[1],) * 2, sc.actuator_box, sc.a_range, sc.a_rate_bound,
            n_pieces=max(1, args.pieces)))
        old, w_o, c_o = timed(lambda sc=sc: time_varying_certificate(*PAIR, scenario=sc))
        print(f"baseline, one gain pair ({kp}, {kd}): single-point LMI {w_p:.2f} s wall "
              f"{c_p:.2f} s CPU (certified {pt.certified}); sub-box test {w_o:.2f} s wall "
              f"{c_o:.2f} s CPU ({old.verdict.value}, {len(old.sub_boxes)} sub-boxes)")
        settings = RegionSettings(cell=tuple(args.cell), max_depth=args.depth,
                                  time_budget=args.budget, n_pieces=args.pieces)
        reg, w_r, c_r = timed(lambda sc=sc, s=settings, f=frozen:
                              time_varying_gain_region(sc, s, frozen=f))
        print(reg.summary())
        ok, w_v, _ = timed(reg.verify_all)
        print(f"time-varying area {reg.area:.4g} / frozen-time area {cert.area:.4g} = "
              f"{100 * reg.area_ratio:.2f} %; {w_r:.1f} s wall, {c_r:.1f} s CPU, "
              f"{reg.n_solves} cell LMIs ({c_r / max(reg.n_solves, 1):.2f} s CPU each, "
              f"{c_r / max(reg.n_solves, 1) / max(c_p, 1e-9):.1f} x one point test); "
              f"verify_all {bool(ok)} in {w_v:.2f} s")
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

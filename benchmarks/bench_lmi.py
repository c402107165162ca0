"""Benchmark of the LMI certificates on the yaw loop (cvxpy + Clarabel).

Prints, per gain pair: the wall time of the quadratic test and of the rate-bounded
PDLF on the whole scenario box's embedding, of the full time-varying guarantee, and
the time of the baseline (numpy eigenvalues of the same 16 vertex matrices) with the
ratio. Then the time-varying gain region by ray bisection. Deterministic (no
randomness); times are the best of ``--repeat`` runs.

Usage::

    python benchmarks/bench_lmi.py                 # paper actuator region, 24 rays
    python benchmarks/bench_lmi.py --box full      # whole scenario box (minutes)
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _timing import best  # noqa: E402

from robustyaw.analyses.lmi import pdlf_stability, quadratic_stability  # noqa: E402
from robustyaw.model.scenario import Scenario  # noqa: E402
from robustyaw.model.vehicle import Vehicle  # noqa: E402
from robustyaw.region.gain_region import RegionResolution, sampled_region  # noqa: E402
from robustyaw.timevarying.certify import time_varying_certificate  # noqa: E402
from robustyaw.timevarying.embedding import YawEmbedding  # noqa: E402
from robustyaw.timevarying.ray_region import time_varying_region  # noqa: E402

BOXES = {
    "full": ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4)),
    "paper": ((0.001, 0.001), (0.02, 0.02), (0.4, 0.4)),
}
PAIRS = [(1.33, 0.2), (5.0, 1.0), (2.0, 1.0), (10.0, 2.0)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--box", choices=sorted(BOXES), default="paper",
                    help="actuator box of the region run")
    ap.add_argument("--rays", type=int, default=24)
    ap.add_argument("--bisect", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    veh = Vehicle.paper()
    a_range = veh.coefficient_range("a_psidelta", (0.3, 0.7))
    a_rate = veh.coefficient_rate_bound("a_psidelta", (0.3, 0.7))
    box = BOXES["full"]
    print(f"a_psidelta in [{a_range[0]:.4f}, {a_range[1]:.4f}], |a'| <= {a_rate:.3f}")
    print(f"{'Kp':>6} {'Kd':>5} | {'eig [ms]':>9} | {'quad [ms]':>9} {'x eig':>7} {'cert':>5} | "
          f"{'pdlf [ms]':>9} {'x eig':>7} {'cert':>5} | {'TV full box [s]':>15} verdict")
    for kp, kd in PAIRS:
        emb = YawEmbedding(kp, kd, *box, a_range, a_rate)
        verts = np.array(emb.vertices())
        t_eig, _ = best(lambda v=verts: np.linalg.eigvals(v).real.max(), max(args.repeat, 20))
        t_q, q = best(lambda e=emb: quadratic_stability(e.vertices(), scaling=e.scaling),
                      args.repeat)
        A0, terms = emb.scaled_terms()
        t_p, p = best(lambda e=emb, A0=A0, terms=terms: pdlf_stability(
            A0, terms, e.theta_box, e.rate_box, scaling=e.scaling), args.repeat)
        t_tv, tv = best(lambda kp=kp, kd=kd: time_varying_certificate(kp, kd, *box), 1)
        print(f"{kp:6.2f} {kd:5.2f} | {1e3 * t_eig:9.3f} | {1e3 * t_q:9.1f} {t_q / t_eig:7.0f} "
              f"{str(q.certified):>5} | {1e3 * t_p:9.1f} {t_p / t_eig:7.0f} {str(p.certified):>5} |"
              f" {t_tv:15.2f} {tv.verdict.value} ({len(tv.sub_boxes)} boxes)")

    rbox = BOXES[args.box]
    centre = (5.0, 1.0) if args.box == "paper" else (2.0, 1.0)
    print(f"\ntime-varying region, box={args.box}, centre={centre}, rays={args.rays}, "
          f"bisection steps={args.bisect}")
    t0 = time.perf_counter()
    frozen = sampled_region(Scenario(tau1=rbox[0], tau2=rbox[1], zeta=rbox[2], t=(0.3, 0.7)),
                            RegionResolution(n_actuator=3 if args.box == "full" else 2))
    t_frozen = time.perf_counter() - t0
    print(f"frozen-time sampled region (D-partition): area {frozen.area:.4g} "
          f"in {t_frozen:.2f} s")
    t0 = time.perf_counter()
    reg = time_varying_region(*rbox, centre=centre, n_rays=args.rays, n_bisect=args.bisect,
                              frozen_region=frozen)
    elapsed = time.perf_counter() - t0
    n_tests = len(reg.certified_points) + len(reg.rejected_points)
    emb = YawEmbedding(*centre, *rbox, a_range, a_rate)
    verts = np.array(emb.vertices())
    t_eig, _ = best(lambda: np.linalg.eigvals(verts).real.max(), 20)
    print(reg.summary())
    print(f"region: {elapsed:.2f} s for {n_tests} gain tests ({elapsed / n_tests:.3f} s each); "
          f"baseline eigenvalue check of the same vertices x {n_tests}: "
          f"{n_tests * t_eig * 1e3:.2f} ms (ratio {elapsed / (n_tests * t_eig):.0f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

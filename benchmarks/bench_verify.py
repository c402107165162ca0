"""Benchmark of certificate re-verification: floating point vs ball arithmetic (python-flint).

For the README's LMI certificates (time-varying burn over the paper's whole actuator
box: recommended gains (0.2975, 0.825) with the certified decay rate, and (2, 1)), and a
box that is not the paper's, prints the time of ``LyapunovCertificate.verify`` in
floating point (the baseline, numpy eigenvalues) and rigorously (float pre-check plus
an LDL' proof of every LMI in ball arithmetic), their ratio, and the time of the full
``TimeVaryingResult.verify`` (tiling, certificates, exact theta box). Deterministic (no
randomness); times are the best of ``--repeat`` runs.

Then, over a grid of gain pairs (``--grid``), the fraction of the LMI certificates that
pass the float check which the ball-arithmetic proof confirms.

Usage::

    python benchmarks/bench_verify.py            # README certificates + 4 x 3 gain grid
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _timing import best  # noqa: E402

from robustyaw.analyses.lmi import pdlf_stability, quadratic_stability  # noqa: E402
from robustyaw.model.scenario import Scenario  # noqa: E402
from robustyaw.timevarying.certify import time_varying_certificate  # noqa: E402
from robustyaw.timevarying.embedding import YawEmbedding  # noqa: E402

CASES = [
    ("recommended (0.2975, 0.825), paper box, decay_tol 0.01",
     dict(kp=0.2975, kd=0.825, decay_tol=0.01)),
    ("(2, 1), paper box", dict(kp=2.0, kd=1.0)),
    ("(2, 1), decay_tol 0.01, paper box", dict(kp=2.0, kd=1.0, decay_tol=0.01)),
    ("(2, 1), box tau1 [2, 4] ms, tau2 [15, 20] ms, zeta [0.3, 0.5], t [0.4, 0.6] s",
     dict(kp=2.0, kd=1.0, tau1=(0.002, 0.004), tau2=(0.015, 0.02), zeta=(0.3, 0.5),
          t=(0.4, 0.6))),
]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--grid", type=int, default=4, help="number of Kp values (x 3 Kd)")
    args = parser.parse_args(argv)
    print(f"{'case':78s} {'LMIs':>5s} {'float':>8s} {'rigorous':>9s} {'ratio':>6s} "
          f"{'result':>8s}  outcome")
    for label, kwargs in CASES:
        res = time_varying_certificate(**kwargs)
        certs = [s.certificate for s in res.sub_boxes if s.certificate.P]
        n = sum(len(c.verify(rigorous=False).checks) for c in certs)
        t_float, _ = best(lambda certs=certs: [c.verify(rigorous=False) for c in certs],
                          args.repeat)
        t_rig, reps = best(lambda certs=certs: [c.verify() for c in certs], args.repeat)
        t_res, rep = best(res.verify, args.repeat)
        proven = sum(bool(r) and r.rigorous for r in reps)
        print(f"{label:78s} {n:5d} {1e3 * t_float:6.1f}ms {1e3 * t_rig:7.1f}ms "
              f"{t_rig / t_float:5.1f}x {1e3 * t_res:6.1f}ms  {res.verdict.value}; "
              f"{proven}/{len(certs)} certificates proven; result verify "
              f"{'passed' if rep else 'FAILED'} ({'rigorous' if rep.rigorous else 'float'})")
    grid_fraction(args.grid)
    return 0


def grid_fraction(n_kp: int) -> None:
    """Float-pass vs rigorous-pass of the quadratic and PDLF certificates on a gain grid."""
    boxes = {"paper actuator": ((0.001, 0.001), (0.02, 0.02), (0.4, 0.4)),
             "whole box": ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))}
    sc = Scenario.paper()
    a_range, a_rate = sc.a_range, sc.a_rate_bound
    gains = list(itertools.product(np.linspace(0.5, 8.0, n_kp), (0.5, 1.0, 2.0)))
    n_float = n_rig = 0
    t_float = t_rig = 0.0
    for (kp, kd), box in itertools.product(gains, boxes.values()):
        emb = YawEmbedding(kp, kd, *box, a_range, a_rate)
        A0, terms = emb.scaled_terms()
        for cert in (quadratic_stability(emb.vertices(), scaling=emb.scaling),
                     pdlf_stability(A0, terms, emb.theta_box, emb.rate_box,
                                    scaling=emb.scaling)):
            if not cert.P:
                continue
            t0 = time.perf_counter()
            fl = cert.verify(rigorous=False)
            t1 = time.perf_counter()
            rig = cert.verify() if fl else fl
            t2 = time.perf_counter()
            if fl:
                n_float += 1
                n_rig += bool(rig)
                t_float += t1 - t0
                t_rig += t2 - t1
    print(f"\ngain grid ({len(gains)} pairs x {len(boxes)} boxes, quadratic + PDLF): "
          f"{n_float} certificates pass in floating point, {n_rig} of them proven in ball "
          f"arithmetic ({100 * n_rig / max(n_float, 1):.1f} %); mean verify "
          f"{1e3 * t_float / max(n_float, 1):.2f} ms float, "
          f"{1e3 * t_rig / max(n_float, 1):.2f} ms rigorous "
          f"({t_rig / max(t_float, 1e-12):.1f}x)")


if __name__ == "__main__":
    raise SystemExit(main())

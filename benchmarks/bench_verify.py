"""Benchmark of certificate re-verification: floating point vs ball arithmetic (python-flint).

For the README's LMI certificates (time-varying burn over the paper's whole actuator
box: recommended gains (0.2975, 0.825) with the certified decay rate, and (2, 1)), and a
box that is not the paper's, prints the time of ``LyapunovCertificate.verify`` in
floating point (the baseline, numpy eigenvalues) and rigorously (float pre-check plus
an LDL' proof of every LMI in ball arithmetic), their ratio, and the time of the full
``TimeVaryingResult.verify`` (tiling, certificates, exact theta box). Deterministic (no
randomness); times are the best of ``--repeat`` runs.

Usage::

    python benchmarks/bench_verify.py
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robustyaw.timevarying.certify import time_varying_certificate  # noqa: E402

CASES = [
    ("recommended (0.2975, 0.825), paper box, decay_tol 0.01",
     dict(kp=0.2975, kd=0.825, decay_tol=0.01)),
    ("(2, 1), paper box", dict(kp=2.0, kd=1.0)),
    ("(2, 1), decay_tol 0.01, paper box", dict(kp=2.0, kd=1.0, decay_tol=0.01)),
    ("(2, 1), box tau1 [2, 4] ms, tau2 [15, 20] ms, zeta [0.3, 0.5], t [0.4, 0.6] s",
     dict(kp=2.0, kd=1.0, tau1=(0.002, 0.004), tau2=(0.015, 0.02), zeta=(0.3, 0.5),
          t=(0.4, 0.6))),
]


def best(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

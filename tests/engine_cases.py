"""Cases shared by the engine tests (test_engine.py, test_engine_mutants*.py).

- :data:`YBOX`: a yaw family box wider than the paper's (every parameter varies);
- :func:`yaw_p`: ``p(jw)`` written from eq. 18 directly, independent of the family code;
- :func:`brute_support_min`: the brute-force minimum of ``Re(conj(d) p(jw))`` over a gain
  cell and the box;
- :func:`codes_certificate`: a cover of prefix codes, for the tiling checks.
"""

from __future__ import annotations

import numpy as np

import robustyaw.region.engine as E
from robustyaw.family.yaw import YawFamily

YBOX = YawFamily((0.002, 0.012), (0.01, 0.04), (0.05, 0.6), (1.0, 3.0))


def yaw_p(w, kp, kd, t1, t2, z, b):
    """p(jw) written from eq. 18 directly: (jw)^2 D(jw) + b (Kp + Kd jw)."""
    s = 1j * w
    return s**2 * (1 + t1 * s) * (1 + 2 * z * t2 * s + (t2 * s) ** 2) + b * (kp + kd * s)


def brute_support_min(d: complex, w: float, cell, t2: np.ndarray) -> float:
    """Minimum of ``Re(conj(d) p(jw))`` over ``tau2`` on the grid ``t2`` and the ends of
    the other parameters and of the gain cell ``(kp_lo, kp_hi, kd_lo, kd_hi)`` of
    :data:`YBOX` (where a linear-fractional minimum sits)."""
    best = np.inf
    for t1 in YBOX.box[0]:
        for z in YBOX.box[2]:
            for b in YBOX.box[3]:
                for kp in cell[:2]:
                    for kd in cell[2:]:
                        f = (np.conj(d) * yaw_p(w, kp, kd, t1, t2, z, b)).real
                        best = min(best, f.min())
    return best


def codes_certificate(*codes) -> E.CellCertificates:
    """Certificates of one cell whose boxes are the given prefix codes (all else dummy)."""
    code = np.zeros((len(codes), E.MAX_CODE), np.uint8)
    for i, c in enumerate(codes):
        code[i, :len(c)] = c
    n = len(codes)
    return E.CellCertificates(np.zeros((1, 4)), np.ones(1), np.zeros(n, int), code,
                              np.array([len(c) for c in codes], np.uint8),
                              np.ones(n, complex), np.ones(n))

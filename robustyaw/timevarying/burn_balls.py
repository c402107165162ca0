"""Rigorous re-check of a finite-burn certificate in ball arithmetic (python-flint ``arb``).

:meth:`FiniteBurnCertificate.verify <robustyaw.timevarying.finite_burn.
FiniteBurnCertificate.verify>` re-derives the growth factor and the peak deflection
with numpy; :func:`verify_burn_rigorous` proves the same statements:

- the Lyapunov function of each bound (two a nodes, affine in the varying actuator
  coordinates) is re-expressed over the **exact** actuator box (ball enclosures of
  ``1/tau1``, ``1/tau2`` at the float bounds) and its derivative LMIs,
  ``A'P + PA + slack - 2 lambda P + (a'/w) dP`` (bordered by ``PB`` and ``-mu`` for
  the peak bound) plus the proven curvature allowance, are proven ``<= -eps/2`` by
  the LDL' test of :func:`robustyaw.analyses.balls.proven_definite`
  (:class:`~robustyaw.timevarying.cell_balls.BallTerms` builds the terms, as for a
  gain cell);
- ``P > 0`` is proven at every vertex and both nodes;
- growth: ``kappa`` is enclosed from a proven upper bound of the largest and a proven
  lower bound of the smallest eigenvalue of ``T^-1 P T^-1`` over the vertices, and
  ``sqrt(kappa) exp(lambda T)`` must not exceed the stated bound;
- peak: ``c P^-1 c'`` is enclosed by a ball solve at every vertex, ``beta = z0'P z0``
  from the initial state in balls, and ``sqrt(r V_max)`` must not exceed the stated
  bound.

The a nodes, the rate bound, ``w_max`` and the window are taken as stored (they
define what is proven; the claim they must cover is checked by ``verify(claim)``).

References
----------
S. M. Rump, "Verification methods: rigorous results using floating-point
arithmetic", Acta Numerica 19, 287-449, 2010, section 10.8.
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in
System and Control Theory*, SIAM, 1994, sections 6.1.1 and 6.2.2.
"""

from __future__ import annotations

import math
from typing import Any

import flint
import numpy as np

from robustyaw.analyses.balls import identity, precision, proven_definite, symmetrised
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.timevarying.cell_balls import BallTerms, prove_at_most, upper_lmax
from robustyaw.timevarying.cell_geometry import Coordinates

__all__ = ["verify_burn_rigorous"]

_N = 5
_SLACKS = (2.0**-50, 2.0**-40, 2.0**-30, 2.0**-20, 2.0**-12)


def _a(x) -> flint.arb:
    return x if isinstance(x, flint.arb) else flint.arb(float(x))


def _mid(m: flint.arb_mat) -> np.ndarray:
    n = m.nrows()
    return np.array([[float(m[i, j].mid()) for j in range(n)] for i in range(n)])


class _Cell:
    """A bound part seen as a one-piece gain cell (the fields :class:`BallTerms` reads)."""

    def __init__(self, cert: Any, part: Any, dep: list[int]) -> None:
        self.kp, self.kd = (cert.kp, cert.kp), (cert.kd, cert.kd)
        self.box, self.coordinates = cert.box, Coordinates.NATURAL
        self.depends = tuple(dep)
        self.a_nodes = np.array(cert.a_range, dtype=float)
        self.Q0, self.Q, self.M = part.Q0, part.Q, np.asarray(part.M)[None]
        self.scaling = cert.scaling
        self._geo = cert._geometry()

    def geometry(self):
        return self._geo


def _lower_lmin(m: flint.arb_mat) -> float:
    """A proven lower bound of ``lambda_min(sym m)`` (``-inf`` when none is proven)."""
    s = symmetrised(m)
    est = float(np.linalg.eigvalsh(_mid(s))[0])
    scale = abs(est) + max(float(s[i, j].abs_upper()) for i in range(s.nrows())
                           for j in range(s.nrows()))
    if not math.isfinite(scale):
        return -math.inf
    eye = identity(s.nrows())
    for rel in _SLACKS:
        trial = est - rel * scale
        if proven_definite(s - eye * trial):
            return trial
    return -math.inf


def _flag(name: str, value: float, bound: float, ok: bool) -> Check:
    value = float(value)
    if not ok or not value <= bound:
        return Check(name, value if math.isfinite(value) and value > bound else math.inf,
                     float(bound), False)
    return Check(name, value, float(bound), True)


def _part_checks(cert: Any, part: Any) -> list[Check]:
    geo = cert._geometry()
    dep = [i for i in (2, 3, 4) if i in geo.grads]
    terms = BallTerms(_Cell(cert, part, dep), quad=False)
    tol = -0.5 * float(cert.eps)
    w, dP, extra, slack = terms.piece(0)
    lam2 = _a(2.0) * _a(part.lam)
    t = [_a(x) for x in cert.scaling]
    B = flint.arb_mat(_N, 1)
    B[1, 0] = 1 / t[1]
    B[4, 0] = -_a(cert.kd) / t[4]
    checks: list[Check] = []
    peak = part.kind == "peak"
    label = f"{part.kind}: dV/dt <= 2 lambda V" + (" + mu w^2" if peak else "")
    worst_ok = True
    worst_val = -math.inf
    Ps = []
    for node in (0, 1):
        for v in range(terms.nv):
            P = terms.P_at(node, v)
            Ps.append(P)
            A = terms.A[node][v]
            F = A.transpose() * P + P * A + slack - P * lam2
            for nu in (-cert.a_rate, cert.a_rate):
                X = F + dP[v] * (_a(nu) / w)
                if peak:
                    PB = P * B
                    blk = flint.arb_mat(_N + 1, _N + 1)
                    for i in range(_N):
                        for j in range(_N):
                            blk[i, j] = X[i, j]
                        blk[i, _N] = PB[i, 0]
                        blk[_N, i] = PB[i, 0]
                    blk[_N, _N] = -_a(part.mu)
                    X = blk
                c = prove_at_most(label, X, extra, tol)
                worst_ok &= c.passed
                worst_val = max(worst_val, c.value)
    checks.append(_flag(label + " (ball arithmetic)", worst_val, tol, worst_ok))
    lmins = [_lower_lmin(P) for P in Ps]
    pos = all(x > 0 for x in lmins)
    checks.append(_flag(f"{part.kind}: P > 0 at the vertices (proven)", -min(lmins), 0.0, pos))
    if not pos:
        return checks
    T = _a(cert.window[1]) - _a(cert.window[0])
    if part.kind == "growth":
        hi, lo = [], []
        for P in Ps:
            Pz = flint.arb_mat(_N, _N)
            for i in range(_N):
                for j in range(_N):
                    Pz[i, j] = P[i, j] / (t[i] * t[j])
            hi.append(upper_lmax(Pz))
            lo.append(_lower_lmin(Pz))
        if not (min(lo) > 0 and math.isfinite(max(hi))):
            checks.append(_flag("growth: eigenvalue bounds of T^-1 P T^-1 proven", math.inf,
                                0.0, False))
            return checks
        kappa = _a(max(hi)) / _a(min(lo))
        bound = kappa.sqrt() * (_a(part.lam) * T).exp()
    else:
        c = flint.arb_mat(_N, 1)
        c[2, 0] = t[2]                          # delta = C_DELTA z, scaled: c = C_DELTA T
        z = [_a(x) for x in cert.x0]
        z[4] = z[4] - (_a(cert.kp) * z[0] + _a(cert.kd) * z[1])
        z0 = flint.arb_mat([[zi / ti] for zi, ti in zip(z, t, strict=True)])
        r = flint.arb(0)
        beta = flint.arb(0)
        for P in Ps:
            try:
                x = P.solve(c)
            except ZeroDivisionError:
                checks.append(_flag("peak: c P^-1 c' enclosed", math.inf, 0.0, False))
                return checks
            rv = (c.transpose() * x)[0, 0]
            bv = (z0.transpose() * P * z0)[0, 0]
            r = r.max(rv)                       # balls enclosing the maxima
            beta = beta.max(bv)
        grow = (lam2 * T).exp()
        g = T if part.lam == 0.0 else (grow - 1) / lam2
        vmax = beta.max(grow * beta + _a(part.mu) * _a(cert.w_max) ** 2 * g)
        bound = (r * vmax).sqrt()
    # the decision is the ball comparison (true only when certain); the value shown is
    # the ball's upper end rounded up to a float
    proven = bool(bound <= _a(part.value))
    upper = float(bound.upper())
    shown = math.nextafter(upper, math.inf) if math.isfinite(upper) else math.inf
    checks.append(_flag(f"{part.kind}: bound proven in ball arithmetic <= stated bound",
                        min(shown, float(part.value)) if proven else shown,
                        float(part.value), proven))
    return checks


def verify_burn_rigorous(cert: Any) -> VerificationReport:
    """Prove the certificate's bounds in ball arithmetic (module doc); a
    :class:`VerificationReport` with ``rigorous=True``, falsy when a proof fails."""
    checks: list[Check] = []
    with precision():
        for part in (cert.growth, cert.peak):
            if part is not None:
                checks += _part_checks(cert, part)
    if not checks:
        return VerificationReport.failure("no bound to check", rigorous=True)
    return VerificationReport.from_checks(tuple(checks), rigorous=True)

"""The LMIs of a Lyapunov certificate, built once and evaluated in two arithmetics.

:func:`lmi_checks` writes every inequality of a
:class:`~robustyaw.analyses.certificate.LyapunovCertificate` as
``lambda_max(M) <= bound`` from the certificate's stored numbers (never re-derived)
and evaluates it either in floating point (:class:`FloatOps`: numpy eigenvalues, the
fast pre-check) or in outward-rounded ball arithmetic (:class:`BallOps`: a proof,
see :mod:`robustyaw.analyses.balls`). :func:`verify_certificate` runs the float
pre-check and, when it passes and a rigorous answer is asked for, the ball check.

With ``tol = eps / 2`` the checks are (``sym`` = symmetric part, exact in balls):

* ``"quadratic"``: ``lambda_max(-P) <= -tol``; ``lambda_max(A_i'P + PA_i + 2 alpha P)
  <= -tol`` for each stored A_i.
* ``"d-stability"``: the same with ``AX + XA'``, plus the cone LMI with
  ``sin t = sqrt(1 - zeta_min^2)``, ``cos t = zeta_min`` (exact: ``t = acos zeta_min``).
* ``"pdlf-multiconvex"``: ``lambda_max(-(A_i'P_i + P_iA_i)) <= tol`` (value ``c_i``,
  the curvature violation); at every parameter vertex v, ``lambda_max(-P(v)) <= -tol``
  and, at every rate vertex nu, ``lambda_max(D(v, nu) + a I) <= -tol`` with
  ``D = A(v)'P(v) + P(v)A(v) + sum_i nu_i P_i + 2 alpha P(v)`` and the curvature
  allowance ``a = sum_i max(0, c_i) w_i^2 / 4``. Soundness: along axis i,
  ``x'D x`` has second derivative ``2 x'(A_i'P_i + P_iA_i)x >= -2 c_i |x|^2``, so
  ``x'Dx + sum_i c_i |x|^2 (theta_i - m_i)^2`` is convex along every axis and its
  maximum over the box is at a vertex, where the added term is ``a |x|^2``.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import flint
import numpy as np

from robustyaw.analyses.balls import ball_matrix, identity, max_eig_check, precision
from robustyaw.analyses.verification import Check, VerificationReport

__all__ = ["FloatOps", "BallOps", "lmi_checks", "verify_certificate", "box_vertices"]


def box_vertices(box) -> list[tuple[float, ...]]:
    """Vertices of a box of (lo, hi) intervals (a zero-width interval gives one value)."""
    return list(itertools.product(*[sorted({lo, hi}) for lo, hi in box]))


class FloatOps:
    """numpy arithmetic; a check's value is the float eigenvalue (fast, not a proof)."""

    rigorous = False

    def mat(self, a: np.ndarray) -> np.ndarray:
        return np.asarray(a, dtype=float)

    def t(self, m):
        return m.T

    def mm(self, a, b):
        return a @ b

    def num(self, x: float) -> float:
        return float(x)

    def eye(self, n: int) -> np.ndarray:
        return np.eye(n)

    def block(self, rows):
        return np.block(rows)

    def cone(self, zeta: float):
        return math.sqrt(1.0 - zeta * zeta), float(zeta)

    def check(self, name: str, m: np.ndarray, bound: float) -> Check:
        value = float(np.linalg.eigvalsh(0.5 * (m + m.T))[-1])
        return Check.at_most(name, value, bound)


class BallOps:
    """python-flint ball arithmetic; a check passes only when proven.

    ``estimates`` are the float values of the same checks, in the same order (hints
    for the reported upper bounds; they never decide).
    """

    rigorous = True

    def __init__(self, estimates) -> None:
        self._estimates = iter(estimates)

    def mat(self, a: np.ndarray) -> flint.arb_mat:
        return ball_matrix(a)

    def t(self, m):
        return m.transpose()

    def mm(self, a, b):
        return a * b

    def num(self, x) -> flint.arb:
        return x if isinstance(x, flint.arb) else flint.arb(float(x))

    def eye(self, n: int) -> flint.arb_mat:
        return identity(n)

    def block(self, rows) -> flint.arb_mat:
        n = rows[0][0].nrows()
        out = flint.arb_mat(n * len(rows), n * len(rows[0]))
        for bi, row in enumerate(rows):
            for bj, blk in enumerate(row):
                for i in range(n):
                    for j in range(n):
                        out[bi * n + i, bj * n + j] = blk[i, j]
        return out

    def cone(self, zeta: float):
        z = flint.arb(float(zeta))
        return (1 - z * z).sqrt(), z

    def check(self, name: str, m: flint.arb_mat, bound: float) -> Check:
        return max_eig_check(name, m, bound, next(self._estimates, math.nan))


def _fmt(v) -> str:
    return "(" + ", ".join(f"{float(x.mid()) if isinstance(x, flint.arb) else x:.4g}"
                           for x in v) + ")"


def _affine(ops, terms, theta):
    out = terms[0]
    for t, m in zip(theta, terms[1:], strict=True):
        out = out + ops.num(t) * m
    return out


def _constant_checks(cert: Any, ops, tol: float, vertices=None) -> list[Check]:
    """Quadratic and d-stability: one P (or X) for every stored vertex (or ``vertices``)."""
    P = ops.mat(cert.P[0])
    P = (P + ops.t(P)) * 0.5
    two_alpha = 2 * ops.num(cert.decay)
    sym = "X" if cert.method == "d-stability" else "P"
    checks = [ops.check(f"{sym} > 0", -P, -tol)]
    mats = [ops.mat(a) for a in cert.matrices] if vertices is None else list(vertices)
    for i, A in enumerate(mats):
        if cert.method == "quadratic":
            m = ops.mm(ops.t(A), P) + ops.mm(P, A) + two_alpha * P
            checks.append(ops.check(f"vertex {i}: A'P + PA + 2 alpha P < 0", m, -tol))
            continue
        ax = ops.mm(A, P)
        h = ax + ops.t(ax)
        checks.append(ops.check(f"vertex {i}: AX + XA' + 2 alpha X < 0", h + two_alpha * P, -tol))
        if cert.zeta_min is not None:
            s_, c_ = ops.cone(cert.zeta_min)
            k = ax - ops.t(ax)
            big = ops.block([[s_ * h, c_ * k], [-(c_ * k), s_ * h]])
            checks.append(ops.check(f"vertex {i}: sector zeta >= {cert.zeta_min:g}", big, -tol))
    return checks


def _pdlf_checks(cert: Any, ops, tol: float, param_values=None) -> list[Check]:
    """Multi-convex parameter-dependent Lyapunov function with the curvature allowance.

    ``param_values``: per parameter, the values at the ends of its interval (one
    value for a constant), in ``ops`` numbers; default the stored ``param_box``.
    """
    if param_values is None:
        param_values = [sorted({lo, hi}) for lo, hi in cert.param_box]
    n = cert.matrices[0].shape[0]
    eye = ops.eye(n)
    Ps = [ops.mat(p) for p in cert.P]
    Ps = [(p + ops.t(p)) * 0.5 for p in Ps]
    As = [ops.mat(a) for a in cert.matrices]
    two_alpha = 2 * ops.num(cert.decay)
    checks: list[Check] = []
    allowance = ops.num(0.0)
    for i, (A_i, P_i) in enumerate(zip(As[1:], Ps[1:], strict=True), start=1):
        curv = ops.check(f"multi-convexity {i}: A{i}'P{i} + P{i}A{i} >= 0",
                         -(ops.mm(ops.t(A_i), P_i) + ops.mm(P_i, A_i)), tol)
        checks.append(curv)
        ends = param_values[i - 1]
        width = ops.num(ends[-1]) - ops.num(ends[0])
        allowance = allowance + max(0.0, curv.value) * width * width / 4
    finite = all(math.isfinite(c.value) for c in checks)
    for v in itertools.product(*param_values):
        Pv = _affine(ops, Ps, v)
        Av = _affine(ops, As, v)
        checks.append(ops.check(f"P(theta) > 0 at theta={_fmt(v)}", -Pv, -tol))
        base = ops.mm(ops.t(Av), Pv) + ops.mm(Pv, Av) + two_alpha * Pv
        for nu in box_vertices(cert.rate_box):
            name = f"Lyapunov derivative < 0 at theta={_fmt(v)}, rate={_fmt(nu)}"
            if not finite:  # no curvature bound proven: the allowance is unbounded
                checks.append(Check(name, math.inf, -tol, False))
                continue
            m = base + allowance * eye
            for r, p in zip(nu, Ps[1:], strict=True):
                m = m + ops.num(r) * p
            checks.append(ops.check(name, m, -tol))
    return checks


def lmi_checks(cert: Any, ops, *, vertices=None, param_values=None) -> list[Check]:
    """Every LMI of ``cert`` (a LyapunovCertificate with P) evaluated with ``ops``.

    ``vertices`` (constant methods) or ``param_values`` (PDLF) replace the stored
    vertex matrices or parameter box by ``ops`` values, e.g. ball enclosures of exact
    ones (:mod:`robustyaw.timevarying.verify`); the stored P are always the ones
    checked.
    """
    tol = 0.5 * cert.eps
    if cert.method == "pdlf-multiconvex":
        return _pdlf_checks(cert, ops, tol, param_values)
    return _constant_checks(cert, ops, tol, vertices)


def verify_certificate(cert: Any, rigorous: bool = True) -> VerificationReport:
    """Float pre-check of every LMI, then (``rigorous``) a proof of each in ball arithmetic.

    A float failure is returned at once (a failed check needs no proof); a float pass
    with ``rigorous=False`` is reported as non-rigorous.
    """
    if not cert.P:
        return VerificationReport.failure("no decision variables stored (the solve returned none)")
    fast = VerificationReport.from_checks(lmi_checks(cert, FloatOps()))
    if not (rigorous and fast.passed):
        return fast
    with precision():
        checks = lmi_checks(cert, BallOps([c.value for c in fast.checks]))
    report = VerificationReport.from_checks(checks, rigorous=True)
    if not report.passed:
        return VerificationReport.failure(
            f"passes in floating point but not proven in ball arithmetic: {report.reason}",
            rigorous=True, checks=checks)
    return report

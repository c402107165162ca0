"""Rigorous re-check of a gain-cell certificate in ball arithmetic (python-flint ``arb``).

:meth:`CellCertificate.verify <robustyaw.timevarying.gain_cell.CellCertificate.verify>`
re-checks the LMIs of :mod:`robustyaw.timevarying.gain_cell` with numpy eigenvalues
against a margin eps/2; :func:`verify_cell_rigorous` proves the same inequalities:

- the cell parameters' box is taken **exactly**: its ends (``1/tau1``, ``1/tau2``,
  ``1/tau2^2``, ``2 zeta/tau2`` of the float actuator bounds, the float gain bounds) are
  enclosed in balls, not rounded;
- the Lyapunov function of the certificate, ``P(q) = Q0 + sum_k (q_k - c_k)/r_k Q_k``
  with the float centre ``c`` and half-width ``r`` the solve used, is re-expressed in
  the coordinates of that exact box (as :func:`~robustyaw.timevarying.gain_cell.
  transfer_certificate` does between cells; the curvature slacks scale with the squared
  ratio of widths), so the multi-convexity argument applies to the exact box;
- every vertex matrix, derivative and LMI is formed in ball arithmetic, every
  eigenvalue bound of the float check (the curvature allowances and the LMIs
  themselves) is replaced by a proof: a symmetric ball matrix ``X`` satisfies
  ``lambda_max(X) < u`` when ``u I - X`` passes the LDL' test of
  :func:`robustyaw.analyses.balls.proven_definite`.

The a nodes and the rate bound are taken as stored (they define what is proven).
"""

from __future__ import annotations

import math
from typing import Any

import flint
import numpy as np

from robustyaw.analyses.balls import identity, precision, proven_definite, symmetrised
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.timevarying.cell_geometry import N_STATES, Coordinates, q_box

__all__ = ["verify_cell_rigorous", "ball_cell_matrix", "BallTerms", "upper_lmax", "prove_at_most"]

#: Relative slacks tried above a float estimate when proving an eigenvalue bound.
_SLACKS = (2.0**-50, 2.0**-40, 2.0**-30, 2.0**-20, 2.0**-12)


def _a(x) -> flint.arb:
    return x if isinstance(x, flint.arb) else flint.arb(float(x))


def _amat(a) -> flint.arb_mat:
    return flint.arb_mat(np.asarray(a, dtype=float).tolist())


def _mid(m: flint.arb_mat) -> np.ndarray:
    n = m.nrows()
    return np.array([[float(m[i, j].mid()) for j in range(n)] for i in range(n)])


def _max_abs(m: flint.arb_mat) -> float:
    n = m.nrows()
    return max(float(m[i, j].abs_upper()) for i in range(n) for j in range(n))


def _upper_lmax(m: flint.arb_mat) -> float:
    """A proven upper bound of ``lambda_max(sym(m))`` (``inf`` when none is proven)."""
    s = symmetrised(m)
    est = float(np.linalg.eigvalsh(_mid(s))[-1])
    scale = abs(est) + _max_abs(s)
    if not math.isfinite(scale):
        return math.inf
    eye = identity(s.nrows())
    for rel in _SLACKS:
        trial = est + rel * scale
        if proven_definite(eye * trial - s):
            return trial
    return math.inf


def upper_lmax(m: flint.arb_mat) -> float:
    """A proven upper bound of ``lambda_max(sym(m))`` (``inf`` when none is proven)."""
    return _upper_lmax(m)


def prove_at_most(name: str, m: flint.arb_mat, extra: flint.arb, tol: float) -> Check:
    """Prove ``lambda_max(sym m) + extra <= tol`` (a :class:`Check`, passed only with a
    proof)."""
    return _check(name, m, extra, tol)


def ball_cell_matrix(q, a, coords: Coordinates) -> flint.arb_mat:
    """``cell_matrix(q, a, coords)`` in ball arithmetic (``q``, ``a``: balls or floats).

    Examples
    --------
    >>> from robustyaw.timevarying.cell_geometry import cell_matrix
    >>> q = (1.33, 0.2, 1000.0, 50.0, 0.4)
    >>> for c in Coordinates:
    ...     m = ball_cell_matrix(q, -1.4, c)
    ...     assert np.allclose(_mid(m), cell_matrix(q, -1.4, c), rtol=1e-15, atol=1e-12)
    """
    kp, kd, t1, p2, p3 = (_a(x) for x in q)
    a = _a(a)
    A = flint.arb_mat(N_STATES, N_STATES)
    if coords is Coordinates.NATURAL:
        A[0, 1] = 1
        A[1, 2] = a
        A[2, 3] = p2
        for j, v in enumerate((p2 * kp, p2 * kd, -p2, -2 * p3 * p2, p2)):
            A[3, j] = v
        for j, v in enumerate((0, -kp, -kd * a, 0, -t1)):
            A[4, j] = v
        return A
    # A0 + t1 A1 + p2 A2 + p3 A3 + a A4 (embedding.cascade_terms)
    A[0, 1] = 1
    A[2, 3] = 1
    A[4, 0], A[4, 1], A[4, 4] = t1 * kp, t1 * kd, -t1
    A[3, 4], A[3, 2] = p2, -p2
    A[3, 3] = -p3
    A[1, 2] = a
    if coords is Coordinates.TRACKING:
        T, Ti = identity(N_STATES), identity(N_STATES)
        T[4, 0], T[4, 1] = -kp, -kd
        Ti[4, 0], Ti[4, 1] = kp, kd          # the exact inverse of T
        A = T * A * Ti
    return A


def _exact_box(cert) -> list[tuple[flint.arb, flint.arb]]:
    """Balls enclosing the exact ends of each cell-parameter interval."""
    (t1a, t1b), (t2a, t2b), (za, zb) = (tuple(_a(x) for x in iv) for iv in cert.box)
    kp = tuple(_a(x) for x in cert.kp)
    kd = tuple(_a(x) for x in cert.kd)
    if cert.coordinates is Coordinates.NATURAL:
        act = [(1 / t1b, 1 / t1a), (1 / t2b, 1 / t2a), (za, zb)]
    else:
        act = [(1 / t1b, 1 / t1a), (1 / (t2b * t2b), 1 / (t2a * t2a)),
               (2 * za / t2b, 2 * zb / t2a)]
    return [kp, kd, *act]


def _scaled(cert, q, a) -> flint.arb_mat:
    m = ball_cell_matrix(q, a, cert.coordinates)
    t = [_a(x) for x in cert.scaling]
    out = flint.arb_mat(N_STATES, N_STATES)
    for i in range(N_STATES):
        for j in range(N_STATES):
            out[i, j] = m[i, j] / t[i] * t[j]
    return out


def _check(name: str, m: flint.arb_mat, extra: flint.arb, tol: float) -> Check:
    """Prove ``lambda_max(sym m) + extra <= tol``."""
    s = symmetrised(m)
    shift = _a(tol) - extra
    passed = proven_definite(identity(s.nrows()) * shift - s)
    upper = _upper_lmax(s) + float(extra.upper())
    if passed:
        return Check(name, min(upper, float(tol)), float(tol), True)
    return Check(name, upper if math.isfinite(upper) else math.inf, float(tol), False)


def verify_cell_rigorous(cert: Any) -> VerificationReport:
    """Prove the cell certificate's inequalities in ball arithmetic (module doc).

    The float check (``cert.verify()``) runs first; a certificate it rejects is
    rejected here too. Returns a :class:`VerificationReport` with ``rigorous=True``
    whose truth value is ``passed``.
    """
    pre = cert.verify()
    if not pre:
        return VerificationReport.failure(f"the floating-point check failed: {pre.reason}",
                                          rigorous=True)
    from robustyaw.timevarying.gain_cell import CellMethod

    with precision():
        return _rigorous(cert, cert.method is CellMethod.QUADRATIC)


def _rigorous(cert, quad: bool) -> VerificationReport:
    tol = -0.5 * float(cert.eps)
    terms = BallTerms(cert, quad)
    checks = [_check(f"P > 0 at the exact box's centre, a={cert.a_nodes[0]:.4g}",
                     -terms.Q0[0], flint.arb(0), tol)]
    rates = (0.0,) if quad else (-cert.a_rate, cert.a_rate)
    for j in range(len(cert.a_nodes) - 1):
        w, dP, extra, slack = terms.piece(j)
        for node in (j, j + 1):
            for v in range(terms.nv):
                P = terms.P_at(node, v)
                F = terms.A[node][v].transpose() * P + P * terms.A[node][v] + slack
                for nu in rates:
                    X = F + dP[v] * (_a(nu) / w)
                    checks.append(_check(f"piece {j}, a={cert.a_nodes[node]:.4g}, vertex {v}, "
                                         f"a'={nu:+.4g}: dV/dt < 0", X, extra, tol))
    return VerificationReport.from_checks(tuple(checks), rigorous=True)


class BallTerms:
    """The ball matrices of a cell Lyapunov function over the exact parameter box.

    ``cert`` has the fields of :class:`~robustyaw.timevarying.gain_cell.CellCertificate`
    (``kp``, ``kd``, ``box``, ``coordinates``, ``depends``, ``a_nodes``, ``Q0``, ``Q``,
    ``M`` per piece, ``scaling``, ``geometry()``). The function is re-expressed in the
    coordinates of the exact box (module doc); :meth:`P_at` gives ``P`` at a node and
    a vertex, :attr:`A` the scaled vertex matrices, :meth:`piece` the slope of P, the
    proven curvature allowance and the slack of one piece. Call inside
    :func:`robustyaw.analyses.balls.precision`.
    """

    def __init__(self, cert, quad: bool) -> None:
        self.cert, self.quad = cert, quad
        geo = cert.geometry()
        self.signs = signs = geo.signs                 # the float check's vertices
        qf = np.array(q_box(cert.kp, cert.kd, cert.box, cert.coordinates))
        cf, rf = 0.5 * (qf[:, 0] + qf[:, 1]), 0.5 * (qf[:, 1] - qf[:, 0])
        ex = _exact_box(cert)
        self.dep = dep = list(cert.depends)
        # P in the exact box's coordinates: Q0' = Q0 + sum shift_k Q_k, Q_k' = ratio_k Q_k
        shift = [((ex[i][0] + ex[i][1]) / 2 - _a(cf[i])) / _a(rf[i]) for i in dep]
        self.ratio = ratio = [((ex[i][1] - ex[i][0]) / 2) / _a(rf[i]) for i in dep]
        n_nodes = len(cert.a_nodes)
        self.Q0, self.Qk = [], []
        for n in range(n_nodes):
            base = _amat(cert.Q0[n])
            for k in range(len(dep)):
                base = base + _amat(cert.Q[n, k]) * shift[k]
            self.Q0.append(base)
            self.Qk.append([_amat(cert.Q[n, k]) * ratio[k] for k in range(len(dep))])

        def q_of(v: int, i_free: int | None = None, end: int = 0) -> list[flint.arb]:
            q = []
            for i in range(5):
                lo, hi = ex[i]
                s = signs[v, i]
                if i == i_free:
                    q.append(hi if end else lo)
                elif s == 0:
                    q.append(lo.union(hi))
                else:
                    q.append(hi if s > 0 else lo)
            return q

        self.nv = nv = signs.shape[0]
        self.a = a = [_a(x) for x in cert.a_nodes]
        self.A = [[_scaled(cert, q_of(v), a[n]) for v in range(nv)] for n in range(n_nodes)]
        self.Aa = [_scaled(cert, q_of(v), 1) - _scaled(cert, q_of(v), 0) for v in range(nv)]
        self.grads = {i: [[(_scaled(cert, q_of(v, i, 1), a[n])
                            - _scaled(cert, q_of(v, i, 0), a[n])) * 0.5 for v in range(nv)]
                          for n in range(n_nodes)]
                      for i in dep if float(rf[i]) > 0}

    def P_at(self, node: int, v: int) -> flint.arb_mat:
        """``P`` at a node of a and vertex ``v`` of the exact box (symmetrised balls)."""
        p = self.Q0[node]
        for k, i in enumerate(self.dep):
            if self.signs[v, i] != 0:
                p = p + self.Qk[node][k] * int(self.signs[v, i])
        return symmetrised(p)

    def piece(self, j: int):
        """``(w, dP per vertex, extra, slack)`` of piece ``j``: its width, the change of P
        across it, the proven curvature allowance (a ball) and the slack matrix."""
        cert = self.cert
        w = self.a[j + 1] - self.a[j]
        dP = [self.P_at(j + 1, v) - self.P_at(j, v) for v in range(self.nv)]
        extra = flint.arb(0)
        slack = flint.arb_mat(N_STATES, N_STATES)
        if self.quad:
            return w, dP, extra, slack
        for k, i in enumerate(self.dep):
            Mi = symmetrised(_amat(cert.M[j, k]) * (self.ratio[k] * self.ratio[k]))
            worst = -math.inf
            for node in (j, j + 1):
                for v in range(self.nv):
                    G = self.grads[i][node][v]
                    C = Mi + symmetrised(G.transpose() * self.Qk[node][k]
                                         + self.Qk[node][k] * G)
                    worst = max(worst, _upper_lmax(-C))     # >= -lambda_min(C)
            extra += _a(max(0.0, worst))            # sums in balls: no rounding down
            extra += _a(max(0.0, _upper_lmax(-Mi)))
            slack = slack + Mi
        Ma = symmetrised(_amat(cert.M[j, -1]))
        worst = -math.inf
        for v in range(self.nv):
            C = Ma * w + symmetrised(self.Aa[v].transpose() * dP[v] + dP[v] * self.Aa[v])
            worst = max(worst, _upper_lmax(-C))
        quarter = w * w / 4
        # max(0, -curv) with -curv = max_v lambda_max(-C_v) / w (w > 0)
        curv_term = _a(worst) / w if worst > 0 else flint.arb(0)
        extra += quarter * (curv_term + _a(max(0.0, _upper_lmax(-Ma))))
        slack = slack + Ma * quarter
        return w, dP, extra, slack

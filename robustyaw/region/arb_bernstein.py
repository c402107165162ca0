"""Bernstein coefficients in outward-rounded ball arithmetic, as ``arb_mat`` products.

The rigorous re-check of the generic oracle (:mod:`robustyaw.region.oracles`) needs,
per box of ``z = (w, k1, k2, q...)`` and direction ``d``, every Bernstein coefficient
of ``f_d(z) = Re(conj(d) p(jw; k, q))`` over the box, enclosed in balls, and asks
whether all of them are positive. ``f_d = d_r R + d_i I`` with fixed polynomials
``R``, ``I`` (the real and imaginary parts of ``p(jw)`` with the powers of ``j``
folded in). Written as a matrix ``F`` with one row per monomial of the variables
other than ``w`` (C order over their axes) and one column per power of ``w``, the
tensor-product Bernstein transform over a box is

    B = (M_a1 (x) M_a2 (x) ...)^T  F  M_w,

with ``M_a`` the ``(n_a + 1) x (n_a + 1)`` Bernstein matrix of axis ``a`` over the
box's interval (the same matrices as :func:`robustyaw.analyses.bernstein.bernstein_matrices`,
here in balls; a point interval gives the column of its powers: substitution). The
products run in flint's C code; only the small per-axis matrices are built in Python,
and those of the non-frequency axes are shared by every box with the same interval
(within one call).

References
----------
J. Garloff, "The Bernstein algorithm", Interval Computations 2 (1993) 154-168.
F. Johansson, "Arb: efficient arbitrary-precision midpoint-radius interval
arithmetic", IEEE Trans. Computers 66 (2017) 1281-1292.
"""

from __future__ import annotations

from math import comb

import numpy as np

__all__ = ["BallBernstein", "axis_matrix", "ball_power_ranges"]

_BC: dict[int, object] = {}


def _conversion(n: int):
    """``C(i, l) / C(n, l)`` (power basis in ``[0, 1]`` -> Bernstein), exact, as arb_mat."""
    import flint

    if n not in _BC:
        _BC[n] = flint.arb_mat([[flint.fmpq(comb(i, l), comb(n, l)) if l <= i else 0
                                 for i in range(n + 1)] for l in range(n + 1)])
    return _BC[n]


def axis_matrix(lo: float, hi: float, n: int):
    """Ball matrix ``M`` of one variable of degree ``n`` over ``[lo, hi]``: the
    Bernstein coefficients of ``sum_k c_k x^k`` are ``c M``; ``(n+1) x 1`` (the powers
    of ``lo``) when ``lo == hi``.

    ``M = P(lo) H(hi - lo) C`` with the Taylor shift ``P[k, l] = C(k, l) lo^(k-l)``, the
    scaling ``H = diag((hi - lo)^l)`` and the exact conversion ``C``.
    """
    import flint

    a = flint.arb(lo)
    apow = [flint.arb(1)]
    for _ in range(n):
        apow.append(apow[-1] * a)
    if lo == hi:
        return flint.arb_mat([[x] for x in apow])
    h = flint.arb(hi) - a
    P = flint.arb_mat(n + 1, n + 1)
    H = flint.arb_mat(n + 1, n + 1)
    x = flint.arb(1)
    for k in range(n + 1):
        H[k, k] = x
        x = x * h
        row = _BINOM[k] if k < len(_BINOM) else [comb(k, l) for l in range(k + 1)]
        for l in range(k + 1):
            P[k, l] = row[l] * apow[k - l]
    return P * H * _conversion(n)


_BINOM = [[comb(k, l) for l in range(k + 1)] for k in range(33)]


def _kron_t(mats: list) -> list[list]:
    """``(M_1 (x) M_2 (x) ...)^T`` as nested lists of balls."""
    import flint

    out = [[flint.arb(1)]]
    for M in mats:
        Mt = M.transpose().tolist()
        out = [[x * y for x in row for y in mrow] for row in out for mrow in Mt]
    return out


class BallBernstein:
    """Ball Bernstein coefficients of ``d_r R + d_i I`` over boxes, for one family.

    Parameters
    ----------
    entries : list of (index, Fraction)
        The family's exact coefficient-tensor entries (index 0: the power of ``s``;
        then the tensor's other axes, which are the columns ``1, 2, ...`` of a box
        ``z``).
    shape : tuple of int
        The tensor's shape.
    """

    def __init__(self, entries, shape):
        import flint

        dep = [ax for ax in range(len(shape)) if any(idx[ax] for idx, _ in entries)]
        self.w = 0 in dep
        self.axes = tuple(ax for ax in dep if ax != 0)
        self.degrees = tuple(shape[ax] - 1 for ax in self.axes)
        self.n = shape[0] - 1 if self.w else 0
        rows = int(np.prod([d + 1 for d in self.degrees], dtype=int))
        strides = np.cumprod((1,) + tuple(d + 1 for d in self.degrees[::-1]))[::-1][1:]
        re = (1, 0, -1, 0)
        im = (0, 1, 0, -1)
        R = [[flint.arb(0)] * (self.n + 1) for _ in range(rows)]
        I = [[flint.arb(0)] * (self.n + 1) for _ in range(rows)]
        for idx, c in entries:
            r = int(sum(int(s) * idx[ax] for s, ax in zip(strides, self.axes, strict=True)))
            col = idx[0] if self.w else 0
            v = flint.arb(flint.fmpq(c.numerator, c.denominator))
            if re[idx[0] % 4]:
                R[r][col] += re[idx[0] % 4] * v
            if im[idx[0] % 4]:
                I[r][col] += im[idx[0] % 4] * v
        self.R = flint.arb_mat(R)
        self.I = flint.arb_mat(I)

    def positive(self, d: np.ndarray, zlo: np.ndarray, zhi: np.ndarray) -> np.ndarray:
        """Bool per box ``r``: every ball Bernstein coefficient of ``f_{d[r]}`` over
        ``[zlo[r], zhi[r]]`` is positive."""
        import flint

        K = zlo.shape[0]
        out = np.zeros(K, dtype=bool)
        if K == 0:
            return out
        ax = list(self.axes)
        lo_rows, hi_rows = zlo[:, ax].tolist(), zhi[:, ax].tolist()
        wlo, whi = zlo[:, 0].tolist(), zhi[:, 0].tolist()
        dre, dim = d.real.tolist(), d.imag.tolist()
        left: dict = {}
        for r in range(K):
            key = (tuple(lo_rows[r]), tuple(hi_rows[r]))
            L = left.get(key)
            if L is None:
                L = flint.arb_mat(_kron_t([axis_matrix(a, b, n) for a, b, n in
                                           zip(lo_rows[r], hi_rows[r], self.degrees,
                                               strict=True)]))
                left[key] = L
            F = self.R * flint.arb(dre[r]) + self.I * flint.arb(dim[r])
            B = L * F
            if self.w:
                B = B * axis_matrix(wlo[r], whi[r], self.n)
            out[r] = all(x > 0 for x in B.entries())
        return out


def ball_power_ranges(entries, shape, n, zlo_row, zhi_row):
    """Ball lower and upper ends of each power's coefficient over one box.

    ``entries``: the family's exact tensor entries (index 0 the power of ``s``, then
    the tensor axes ``1, 2, ...``, which are the columns of the box ``zlo_row``,
    ``zhi_row``). Power ``j``'s coefficient is enclosed by its Bernstein coefficients
    over the box, column ``j`` of ``(M_1 (x) M_2 (x) ...)^T C`` with ``C`` the
    coefficients (one row per monomial of the variables it depends on); returns the
    lists of the exact lower and upper ends (arb points), ascending powers.
    """
    import flint

    axes = [ax for ax in range(1, len(shape)) if any(idx[ax] for idx, _ in entries)]
    degs = [shape[ax] - 1 for ax in axes]
    rows = int(np.prod([d + 1 for d in degs], dtype=int))
    strides = np.cumprod((1,) + tuple(d + 1 for d in degs[::-1]))[::-1][1:]
    C = [[flint.arb(0)] * (n + 1) for _ in range(rows)]
    for idx, c in entries:
        r = int(sum(int(s) * idx[ax] for s, ax in zip(strides, axes, strict=True)))
        C[r][idx[0]] += flint.arb(flint.fmpq(c.numerator, c.denominator))
    L = flint.arb_mat(_kron_t([axis_matrix(float(zlo_row[ax]), float(zhi_row[ax]), d)
                               for ax, d in zip(axes, degs, strict=True)]))
    B = (L * flint.arb_mat(C)).tolist()
    lo_b = [min(row[j].lower() for row in B) for j in range(n + 1)]
    hi_b = [max(row[j].upper() for row in B) for j in range(n + 1)]
    return lo_b, hi_b

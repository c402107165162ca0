"""Bernstein enclosures of multivariate polynomials over boxes, vectorised over boxes.

A polynomial ``f(x) = sum_e c_e x^e`` of degree ``n_i`` in ``x_i`` is written in the
tensor-product Bernstein basis of a box ``[lo, hi]``; its Bernstein coefficients
``b_i`` enclose the range: ``min b <= f(x) <= max b`` for every ``x`` in the box
(range-enclosing property), with equality at the vertices for multilinear ``f`` and
an over-estimation that shrinks quadratically with the box width. This is the
bound behind verified parameter-space tools (Garloff 1993; Zettler and Garloff
1998) and the generic oracle of :mod:`robustyaw.region.oracles`.

Per variable, with ``x = lo + (hi - lo) u``: the monomial coefficients in ``u`` are
``c'_l = sum_{k >= l} C(k, l) lo^(k-l) (hi-lo)^l c_k`` and the Bernstein
coefficients ``b_i = sum_{l <= i} C(i, l) / C(n, l) c'_l``; both steps are one
``(n+1) x (n+1)`` matrix per box, applied along that variable's axis.

References
----------
J. Garloff, "The Bernstein algorithm", Interval Computations 2 (1993) 154-168.
M. Zettler, J. Garloff, "Robustness analysis of polynomials with polynomial
parameter dependency using Bernstein expansion", IEEE TAC 43 (1998) 425-431.
"""

from __future__ import annotations

from math import comb

import numpy as np

__all__ = ["bernstein_matrices", "bernstein_transform", "bernstein_bounds",
           "grid_point"]


def _conversion(n: int) -> np.ndarray:
    """``Bc[l, i] = C(i, l) / C(n, l)`` for ``l <= i`` (power basis -> Bernstein)."""
    out = np.zeros((n + 1, n + 1))
    for i in range(n + 1):
        for l in range(i + 1):
            out[l, i] = comb(i, l) / comb(n, l)
    return out


_BC: dict[int, np.ndarray] = {}


def bernstein_matrices(lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """Per-box matrices ``M (K, n+1, n+1)``: Bernstein coefficients are ``c @ M``.

    ``c`` holds the power-basis coefficients in ascending order.
    """
    lo = np.asarray(lo, dtype=float).reshape(-1)
    h = np.asarray(hi, dtype=float).reshape(-1) - lo
    if n not in _BC:
        _BC[n] = _conversion(n)
    k = np.arange(n + 1)
    binom = np.array([[comb(a, b) if b <= a else 0 for b in range(n + 1)]
                      for a in range(n + 1)], dtype=float)
    e = k[:, None] - k[None, :]                      # k - l
    pos = e >= 0
    lo_pow = np.where(pos, lo[:, None, None] ** np.where(pos, e, 0), 0.0)
    t = binom * lo_pow * (h[:, None, None] ** k[None, None, :])
    return t @ _BC[n]


def bernstein_transform(coef: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                        absolute: bool = False) -> np.ndarray:
    """Bernstein coefficients of per-box polynomials.

    Parameters
    ----------
    coef : array (K, n_0+1, ..., n_{m-1}+1)
        Power-basis coefficients (ascending powers) of one polynomial per box.
    lo, hi : arrays (K, m)
        The boxes.
    absolute : bool
        Apply ``|M|`` to ``|coef|`` instead: a bound on the sum of the magnitudes of
        the terms (used for rounding guards).
    """
    out = np.abs(coef) if absolute else np.asarray(coef, dtype=float)
    K = out.shape[0]
    for ax in range(1, out.ndim):
        n = out.shape[ax] - 1
        if n == 0:
            continue
        M = bernstein_matrices(lo[:, ax - 1], hi[:, ax - 1], n)
        if absolute:
            M = np.abs(M)
        moved = np.moveaxis(out, ax, -1)
        shp = moved.shape
        res = np.matmul(moved.reshape(K, -1, n + 1), M).reshape(shp)
        out = np.moveaxis(res, -1, ax)
    return out


def bernstein_bounds(coef: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """``(lower, upper, argmin)`` of the Bernstein enclosure per box.

    ``argmin`` is the flat index of the smallest Bernstein coefficient (see
    :func:`grid_point`).

    Examples
    --------
    ``f = 1 + 2 y + 3 x - 4 x y`` on the unit square is multilinear: the bounds are
    its smallest and largest vertex values, 1 and 4.

    >>> c = np.array([[[1.0, 2.0], [3.0, -4.0]]])
    >>> lb, ub, _ = bernstein_bounds(c, np.zeros((1, 2)), np.ones((1, 2)))
    >>> float(lb[0]), float(ub[0])
    (1.0, 4.0)
    """
    b = bernstein_transform(coef, lo, hi).reshape(coef.shape[0], -1)
    i = np.argmin(b, axis=1)
    return b[np.arange(b.shape[0]), i], b.max(axis=1), i


def grid_point(index: np.ndarray, shape: tuple[int, ...], lo: np.ndarray,
               hi: np.ndarray) -> np.ndarray:
    """The Bernstein grid point ``lo + (i / n) (hi - lo)`` of a flat coefficient index."""
    idx = np.stack(np.unravel_index(index, shape), axis=1).astype(float)
    n = np.maximum(np.array(shape, dtype=float) - 1.0, 1.0)
    return lo + idx / n * (hi - lo)

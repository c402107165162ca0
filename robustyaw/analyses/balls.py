"""Outward-rounded ball arithmetic for matrix inequalities (python-flint ``arb``).

Every float64 number converts exactly to a ball of radius zero; every operation on
balls (``arb`` / ``arb_mat``) returns a ball that contains the exact result, whatever
the rounding. :func:`proven_definite` runs an LDL' factorisation on balls and
succeeds only when every pivot ball is strictly positive: then every symmetric
matrix whose lower triangle lies in the balls (in particular the exact one) is
positive definite (Sylvester's criterion: the pivots are ratios of leading
principal minors). :func:`max_eig_check` uses it to prove
``lambda_max(M) <= bound`` for a symmetric ball matrix ``M``.

The working precision is set by :func:`precision` (a context manager; python-flint's
precision is process-global, so this is not thread-safe).

References
----------
F. Johansson, "Arb: efficient arbitrary-precision midpoint-radius interval
arithmetic", IEEE Trans. Computers 66(8), 1281-1292, 2017.
S. M. Rump, "Verification methods: rigorous results using floating-point
arithmetic", Acta Numerica 19, 287-449, 2010, section 10.8 (positive definiteness).

Examples
--------
>>> import numpy as np
>>> with precision():
...     M = ball_matrix(np.array([[2.0, 1.0], [1.0, 2.0]]))   # eigenvalues 1 and 3
...     max_eig_check("M <= 3.0001", M, 3.0001, 3.0).passed, proven_definite(M)
(True, True)
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

import flint
import numpy as np

from robustyaw.analyses.verification import Check

__all__ = [
    "PRECISION",
    "precision",
    "ball_matrix",
    "identity",
    "symmetrised",
    "proven_definite",
    "max_eig_check",
]

PRECISION = 128
"""Working precision (bits) of the rigorous checks: radii stay ~1e-38 relative."""


@contextlib.contextmanager
def precision(bits: int = PRECISION) -> Iterator[None]:
    """Set python-flint's working precision for the block, then restore it."""
    old = flint.ctx.prec
    flint.ctx.prec = int(bits)
    try:
        yield
    finally:
        flint.ctx.prec = old


def ball_matrix(a: np.ndarray) -> flint.arb_mat:
    """The float64 matrix ``a`` as exact balls (radius 0)."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim != 2 or not np.all(np.isfinite(arr)):
        raise ValueError(f"`a` must be a finite 2-D array, got shape {arr.shape}")
    return flint.arb_mat(arr.tolist())


def identity(n: int) -> flint.arb_mat:
    """The exact identity matrix of order ``n``."""
    eye = flint.arb_mat(n, n)
    for i in range(n):
        eye[i, i] = 1
    return eye


def symmetrised(m: flint.arb_mat) -> flint.arb_mat:
    """``(m + m') / 2`` (the division by 2 is exact)."""
    return (m + m.transpose()) * 0.5


def proven_definite(m: flint.arb_mat) -> bool:
    """True only if ``m`` (read from its lower triangle) is proven positive definite.

    LDL' without pivoting in ball arithmetic; fails (returns False) as soon as a
    pivot ball is not strictly positive, which includes the undecided case of a
    pivot ball that contains 0.
    """
    n = m.nrows()
    if n != m.ncols() or n == 0:
        return False
    a = [[m[i, j] for j in range(i + 1)] for i in range(n)]
    ld: list[list[flint.arb]] = [[] for _ in range(n)]  # ld[i][k] = L[i][k] * d[k]
    low: list[list[flint.arb]] = [[] for _ in range(n)]  # L[i][k]
    for j in range(n):
        pivot = a[j][j]
        for k in range(j):
            pivot -= low[j][k] * ld[j][k]
        if not pivot > 0:
            return False
        for i in range(j + 1, n):
            t = a[i][j]
            for k in range(j):
                t -= low[i][k] * ld[j][k]
            ld[i].append(t)
            low[i].append(t / pivot)
    return True


def _all_zero(m: flint.arb_mat) -> bool:
    n = m.nrows()
    return all(m[i, j].is_zero() and m[i, j].is_exact() for i in range(n) for j in range(n))


def _max_abs(m: flint.arb_mat) -> float:
    n = m.nrows()
    return max(float(m[i, j].abs_upper()) for i in range(n) for j in range(n))


def _below(m: flint.arb_mat, shift: float) -> bool:
    """True if ``lambda_max(m) < shift`` is proven (``shift I - m`` positive definite)."""
    return proven_definite(identity(m.nrows()) * shift - m)


def max_eig_check(name: str, m: flint.arb_mat, bound: float, estimate: float) -> Check:
    """Prove ``lambda_max(sym(m)) <= bound`` in ball arithmetic.

    Parameters
    ----------
    name : str
        Name of the check.
    m : flint.arb_mat
        Square ball matrix, symmetric in exact arithmetic (it is symmetrised).
    bound : float
        The bound; the check passes only when ``lambda_max < bound`` is proven.
    estimate : float
        A floating-point estimate of ``lambda_max`` (only a hint: it sets the
        reported value, never the decision).

    Returns
    -------
    Check
        ``value`` is a proven upper bound of ``lambda_max`` (the estimate plus a
        relative slack of 2^-50 to 2^-20 when that can be proven, else ``bound`` itself when only
        the bound can be proven, else ``inf``); ``passed`` is true only with a proof.
    """
    s = symmetrised(m)
    bound = float(bound)
    if _all_zero(s):  # lambda_max of the zero matrix is exactly 0
        return Check(name, 0.0, bound, bool(0.0 <= bound))
    scale = abs(float(estimate)) + _max_abs(s) if math.isfinite(estimate) else math.inf
    upper = math.inf
    if math.isfinite(scale):
        for rel in (2.0**-50, 2.0**-40, 2.0**-30, 2.0**-20):
            trial = float(estimate) + rel * scale
            if _below(s, trial):
                upper = trial
                break
    if upper <= bound:
        return Check(name, upper, bound, True)
    if _below(s, bound):
        return Check(name, bound, bound, True)
    return Check(name, upper, bound, False)

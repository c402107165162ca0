"""Vectorised polynomial stability tools (coefficients highest power first).

Every function here takes arrays of shape ``(..., n + 1)`` and works on all leading
("batch") dimensions at once: no Python loop over members.

References
----------
E. J. Routh, *A Treatise on the Stability of a Given State of Motion*, 1877.
A. Hurwitz, "Ueber die Bedingungen, unter welchen eine Gleichung nur Wurzeln mit
negativen reellen Theilen besitzt", Math. Ann. 46, 1895.
"""

from __future__ import annotations

import numpy as np

from robustyaw.validation import coefficients as _coefficients

__all__ = [
    "routh_first_column",
    "hurwitz_stable",
    "roots",
    "count_rhp_roots",
    "spectral_abscissa",
    "min_damping",
    "shift_polynomial",
    "polymul",
]


def routh_first_column(coeffs: np.ndarray) -> np.ndarray:
    """First column of the Routh array, batched.

    Parameters
    ----------
    coeffs : array_like, shape (..., n + 1)
        Real coefficients, highest power first, leading coefficient non-zero.

    Returns
    -------
    numpy.ndarray, shape (..., n + 1)
        The first-column entries ``r_0 ... r_n``. A zero entry (a singular Routh
        array) is returned as 0 and later entries as NaN.

    Examples
    --------
    >>> routh_first_column([1.0, 3.0, 3.0, 1.0])   # (s + 1)^3
    array([1.        , 3.        , 2.66666667, 1.        ])
    """
    c = np.asarray(coeffs, dtype=float)
    n = c.shape[-1] - 1
    batch = c.shape[:-1]
    width = n // 2 + 1
    r_prev = np.zeros(batch + (width + 1,))
    r_cur = np.zeros(batch + (width + 1,))
    even = c[..., 0::2]
    odd = c[..., 1::2]
    r_prev[..., : even.shape[-1]] = even
    r_cur[..., : odd.shape[-1]] = odd
    out = np.empty(batch + (n + 1,))
    out[..., 0] = r_prev[..., 0]
    if n == 0:
        return out
    out[..., 1] = r_cur[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in range(2, n + 1):
            lead = r_cur[..., :1]
            nxt = np.zeros_like(r_cur)
            nxt[..., :-1] = (lead * r_prev[..., 1:] - r_prev[..., :1] * r_cur[..., 1:]) / lead
            r_prev, r_cur = r_cur, nxt
            out[..., k] = r_cur[..., 0]
    return out


def hurwitz_stable(coeffs: np.ndarray) -> np.ndarray:
    """True where every root has a strictly negative real part (Routh-Hurwitz test).

    Parameters
    ----------
    coeffs : array_like, shape (..., n + 1)
        Real coefficients, highest power first. Members whose leading coefficient is
        zero are reported unstable (their degree dropped).

    Returns
    -------
    numpy.ndarray of bool, shape (...)

    Examples
    --------
    >>> hurwitz_stable([[1, 3, 3, 1], [1, 0, 1, 1]])
    array([ True, False])
    """
    col = routh_first_column(coeffs)
    lead = col[..., :1]
    with np.errstate(invalid="ignore"):
        ok = np.all(col * np.sign(lead) > 0.0, axis=-1)
    return ok & (lead[..., 0] != 0.0)


def roots(coeffs: np.ndarray) -> np.ndarray:
    """Roots of a batch of polynomials of one degree, via companion eigenvalues.

    Parameters
    ----------
    coeffs : array_like, shape (..., n + 1)
        Highest power first, leading coefficient non-zero.

    Returns
    -------
    numpy.ndarray of complex, shape (..., n)

    Examples
    --------
    >>> np.sort_complex(roots([1.0, -3.0, 2.0]))
    array([1.+0.j, 2.+0.j])
    """
    c = np.asarray(coeffs, dtype=float)
    n = c.shape[-1] - 1
    if n == 0:
        return np.zeros(c.shape[:-1] + (0,), dtype=complex)
    comp = np.zeros(c.shape[:-1] + (n, n))
    comp[..., 0, :] = -c[..., 1:] / c[..., :1]
    if n > 1:
        idx = np.arange(n - 1)
        comp[..., idx + 1, idx] = 1.0
    return np.linalg.eigvals(comp).astype(complex)


def count_rhp_roots(coeffs: np.ndarray, shift: float = 0.0) -> np.ndarray:
    """Number of roots with real part >= ``-shift`` (closed right of the line Re s = -shift).

    Examples
    --------
    >>> int(count_rhp_roots([1.0, 0.0, -1.0]))   # s^2 - 1
    1
    """
    r = roots(coeffs)
    return np.sum(r.real >= -shift, axis=-1)


def spectral_abscissa(coeffs: np.ndarray) -> np.ndarray:
    """Largest real part of the roots, batched.

    Examples
    --------
    >>> float(spectral_abscissa([1.0, 3.0, 2.0]))
    -1.0
    """
    return np.max(roots(coeffs).real, axis=-1)


def min_damping(coeffs: np.ndarray) -> np.ndarray:
    """Smallest damping ratio ``-Re(s)/|s|`` over the roots (1 for real stable roots).

    Examples
    --------
    >>> round(float(min_damping([1.0, 0.2, 1.0])), 6)   # s^2 + 2*0.1*s + 1
    0.1
    """
    r = roots(coeffs)
    mag = np.abs(r)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(mag > 0, -r.real / np.where(mag > 0, mag, 1.0), 1.0)
    return np.min(z, axis=-1)


def shift_polynomial(coeffs: np.ndarray, sigma: float) -> np.ndarray:
    """Coefficients of ``q(s) = p(s - sigma)``, batched.

    ``q`` is Hurwitz exactly when every root of ``p`` has real part < ``-sigma``.

    Examples
    --------
    >>> shift_polynomial([1.0, 2.0], 1.0)   # p(s) = s + 2 -> q(s) = s + 1
    array([1., 1.])
    """
    c = np.asarray(coeffs, dtype=float)
    n = c.shape[-1] - 1
    out = np.zeros_like(c)
    # p(s - sigma) = sum_k c_k (s - sigma)^(n-k); expand with the binomial theorem.
    from math import comb

    for k in range(n + 1):
        deg = n - k
        for j in range(deg + 1):
            out[..., n - j] += c[..., k] * comb(deg, j) * (-sigma) ** (deg - j)
    return out


def polymul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of two polynomials given highest power first (validated, 1-D).

    Examples
    --------
    >>> polymul([1.0, 1.0], [1.0, -1.0])
    array([ 1.,  0., -1.])
    """
    return np.polymul(_coefficients(a, "a"), _coefficients(b, "b"))

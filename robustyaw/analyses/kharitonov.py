"""Kharitonov's theorem for real interval polynomials.

An interval polynomial is the family

    p(s) = a_n s^n + ... + a_1 s + a_0,   a_k in [lower_k, upper_k]  (independently),

given here by its bound polynomials ``lower`` and ``upper`` (highest power first, as
everywhere in robustyaw). Kharitonov's theorem: if the degree is invariant over the
family (the interval of ``a_n`` excludes 0), every member is Hurwitz if and only if the
four Kharitonov polynomials are Hurwitz. With ascending powers and the bound pattern
repeating with period 4,

    K1 = (lo, lo, up, up, ...),   K2 = (up, up, lo, lo, ...),
    K3 = (up, lo, lo, up, ...),   K4 = (lo, up, up, lo, ...)

(entry k is the bound used for a_k). Each Kharitonov polynomial is itself a member, so
an unstable one is a genuine counter-example.

For degree <= 5 fewer polynomials suffice (Anderson, Jury & Mansour 1987: one for
n = 3, two for n = 4, three for n = 5); the full four-polynomial test used here is
correct for every degree.

References
----------
V. L. Kharitonov, "Asymptotic stability of an equilibrium position of a family of systems
of linear differential equations", Differentsial'nye Uravneniya 14, 2086-2088, 1978.
B. D. O. Anderson, E. I. Jury, M. Mansour, "On robust Hurwitz polynomials",
IEEE Trans. Automat. Control 32(10), 909-913, 1987.
B. R. Barmish, *New Tools for Robustness of Linear Systems*, Macmillan, 1994, ch. 5.
S. P. Bhattacharyya, H. Chapellat, L. H. Keel, *Robust Control: The Parametric
Approach*, Prentice Hall, 1995, ch. 5.
"""

from __future__ import annotations

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.errors import PolynomialError
from robustyaw.validation import coefficients as _coefficients

__all__ = [
    "THEOREM",
    "kharitonov_polynomials",
    "kharitonov",
    "kharitonov_batch",
    "coefficient_dict",
    "trimmed_roots",
]

THEOREM = "Kharitonov (1978)"

#: For ascending power k, the bound used by K1..K4 is _PATTERN[i][k % 4] (True = upper).
_PATTERN = np.array(
    [
        [False, False, True, True],
        [True, True, False, False],
        [True, False, False, True],
        [False, True, True, False],
    ]
)


def _bounds(lower, upper, *, allow_batch: bool) -> tuple[np.ndarray, np.ndarray]:
    lo = _coefficients(lower, "lower", allow_batch=allow_batch)
    up = _coefficients(upper, "upper", allow_batch=allow_batch)
    if lo.shape != up.shape:
        raise PolynomialError(
            f"`lower` and `upper` must have the same shape, got {lo.shape} and {up.shape}"
        )
    bad = np.argwhere(lo > up)
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        key = idx[0] if len(idx) == 1 else idx
        raise PolynomialError(
            f"`lower` exceeds `upper` at index {key}: {float(lo[idx])!r} > {float(up[idx])!r}"
        )
    return lo, up


def kharitonov_polynomials(lower, upper) -> np.ndarray:
    """The four Kharitonov polynomials of an interval polynomial, batched.

    Parameters
    ----------
    lower, upper : array_like, shape (..., n + 1)
        Coefficient bounds, highest power first, ``lower <= upper`` elementwise.

    Returns
    -------
    numpy.ndarray, shape (..., 4, n + 1)
        K1..K4, highest power first.

    Examples
    --------
    >>> kharitonov_polynomials([1, 1, 1, 1], [2, 2, 2, 2])   # a3 s^3 + ... + a0
    array([[2., 2., 1., 1.],
           [1., 1., 2., 2.],
           [2., 1., 1., 2.],
           [1., 2., 2., 1.]])
    """
    lo, up = _bounds(lower, upper, allow_batch=True)
    n = lo.shape[-1] - 1
    k = n - np.arange(n + 1)  # ascending power of each column
    use_up = _PATTERN[:, k % 4]  # (4, n + 1)
    return np.where(use_up, up[..., None, :], lo[..., None, :])


def trimmed_roots(coeffs) -> np.ndarray:
    """Roots of one polynomial after dropping leading zeros (degree-drop safe).

    Examples
    --------
    >>> trimmed_roots([0.0, 1.0, 2.0])
    array([-2.+0.j])
    """
    c = np.trim_zeros(np.asarray(coeffs, dtype=float), "f")
    if c.size <= 1:
        return np.zeros(0, dtype=complex)
    return np.roots(c).astype(complex)


def coefficient_dict(coeffs) -> dict[str, float]:
    """``{"a_n": ..., ..., "a_0": ...}`` for a polynomial given highest power first.

    Examples
    --------
    >>> coefficient_dict([1.0, 2.0, 3.0])
    {'a2': 1.0, 'a1': 2.0, 'a0': 3.0}
    """
    c = np.asarray(coeffs, dtype=float)
    n = c.size - 1
    return {f"a{n - j}": float(c[j]) for j in range(n + 1)}


def _abscissa(coeffs) -> float:
    r = trimmed_roots(coeffs)
    return float(np.max(r.real)) if r.size else -np.inf


def kharitonov(lower, upper) -> RobustnessResult:
    """Kharitonov's test of an interval polynomial.

    Parameters
    ----------
    lower, upper : array_like, shape (n + 1,)
        Coefficient bounds, highest power first. Finite, ``lower <= upper``.

    Returns
    -------
    RobustnessResult
        ``theorem = "Kharitonov (1978)"``; assumptions ``bounds finite``,
        ``lower <= upper``, ``degree invariance`` (the leading interval excludes 0).
        Verdict ``CERTIFIED_STABLE`` when the degree is invariant and K1..K4 are
        Hurwitz; ``UNSTABLE_MEMBER`` when a Kharitonov polynomial of full degree is not
        Hurwitz (it is a member: ``witness`` holds its index ``K`` and coefficients
        ``a_k``); otherwise ``NOT_CERTIFIED`` (``details["reason"]`` says why, e.g.
        "degree invariance failed"). ``worst_member`` is the Kharitonov polynomial with
        the largest spectral abscissa (worst among the four, not over the family).

    Raises
    ------
    PolynomialError
        Non-finite bounds, mismatched shapes, or ``lower > upper`` at some index.

    References
    ----------
    Kharitonov (1978); Barmish (1994), ch. 5; Bhattacharyya, Chapellat & Keel
    (1995), ch. 5.

    Examples
    --------
    >>> res = kharitonov([1, 2, 3, 1], [1, 3, 4, 2])    # s^3 + [2,3]s^2 + [3,4]s + [1,2]
    >>> res.verdict
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    >>> kharitonov([1, 1, 1, 1], [1, 1, 1, 3]).verdict   # K3 = s^3 + s^2 + s + 3 unstable
    <Verdict.UNSTABLE_MEMBER: 'unstable member found'>
    >>> kharitonov([0, 1, 1], [1, 2, 2]).details["reason"]
    'degree invariance failed: the leading interval [0.0, 1.0] contains 0'
    """
    lo, up = _bounds(lower, upper, allow_batch=False)
    degree_ok = bool(lo[0] > 0 or up[0] < 0)
    assumptions = {"bounds finite": True, "lower <= upper": True, "degree invariance": degree_ok}
    K = kharitonov_polynomials(lo, up)
    stable = hurwitz_stable(K)
    full_degree = K[:, 0] != 0.0
    absc = np.array([_abscissa(k) for k in K])
    i_worst = int(np.argmax(np.where(full_degree, absc, -np.inf))) if full_degree.any() else 0
    details = {
        "kharitonov_polynomials": K,
        "stable": stable,
        "spectral_abscissae": absc,
        "degree": int(lo.size - 1),
    }
    unstable = (~stable) & full_degree
    witness = None
    if unstable.any():
        i = int(np.argmax(np.where(unstable, absc, -np.inf)))
        verdict = Verdict.UNSTABLE_MEMBER
        witness = {"K": float(i + 1), **coefficient_dict(K[i])}
        details["reason"] = f"Kharitonov polynomial K{i + 1} is not Hurwitz"
    elif not degree_ok:
        verdict = Verdict.NOT_CERTIFIED
        details["reason"] = (
            f"degree invariance failed: the leading interval [{float(lo[0])!r}, {float(up[0])!r}]"
            " contains 0"
        )
    else:
        verdict = Verdict.CERTIFIED_STABLE
        details["reason"] = "K1..K4 are Hurwitz and the degree is invariant"
    return RobustnessResult(
        theorem=THEOREM,
        assumptions=assumptions,
        verdict=verdict,
        worst_member={"K": float(i_worst + 1), **coefficient_dict(K[i_worst])},
        worst_roots=trimmed_roots(K[i_worst]),
        witness=witness,
        details=details,
    )


def kharitonov_batch(lower, upper) -> np.ndarray:
    """Kharitonov certificate for many interval polynomials at once.

    Parameters
    ----------
    lower, upper : array_like, shape (..., n + 1)
        Bounds, highest power first.

    Returns
    -------
    numpy.ndarray of bool, shape (...)
        True where the degree is invariant and K1..K4 are Hurwitz (certified stable).

    Examples
    --------
    >>> kharitonov_batch([[1, 2, 3, 1], [1, 1, 1, 1]], [[1, 3, 4, 2], [1, 1, 1, 3]])
    array([ True, False])
    """
    lo, up = _bounds(lower, upper, allow_batch=True)
    degree_ok = (lo[..., 0] > 0) | (up[..., 0] < 0)
    return degree_ok & np.all(hurwitz_stable(kharitonov_polynomials(lo, up)), axis=-1)

"""Exact-arithmetic parts of the rigorous re-verification (no rounding at all).

- :func:`exact_bernstein_bounds`: Bernstein bounds of a polynomial with rational
  coefficients over a box with float (hence rational) bounds, in flint ``fmpq``;
  used for degree invariance (the leading coefficient keeps its sign).
- :func:`exact_routh`: the Routh-Hurwitz test in exact rationals.
- :func:`exact_centre_and_degree`: both, per cell, for the engine's re-check.
- :func:`exact_member`: the exact coefficients of one member of a family.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

__all__ = ["exact_bernstein_bounds", "exact_routh", "exact_centre_and_degree", "exact_member"]


def exact_bernstein_bounds(poly_terms, lo, hi):
    """Exact Bernstein bounds (flint ``fmpq``) of ``sum c_e x^e`` over a box.

    Variables in which the polynomial is constant are skipped (their Bernstein
    coefficients repeat the same values).
    """
    from math import comb

    import flint

    q = flint.fmpq
    coef = {e: q(c.numerator, c.denominator) for e, c in poly_terms}
    if not coef:
        return q(0), q(0)
    m = len(lo)
    total = 1
    for ax in range(m):
        n = max(e[ax] for e in coef)
        if n == 0:
            continue
        total *= n + 1
        a = q(*Fraction(lo[ax]).as_integer_ratio())
        h = q(*Fraction(hi[ax]).as_integer_ratio()) - a
        new: dict = {}
        for e, c in coef.items():
            k = e[ax]
            for i in range(n + 1):
                s = q(0)
                for l in range(min(k, i) + 1):
                    s += comb(k, l) * a ** (k - l) * h ** l * q(comb(i, l), comb(n, l))
                if s != 0:
                    e2 = e[:ax] + (i,) + e[ax + 1:]
                    new[e2] = new.get(e2, q(0)) + c * s
        coef = new
    vals = list(coef.values())
    if len(coef) < total:  # positions with no term hold a zero Bernstein coefficient
        vals.append(q(0))
    return min(vals), max(vals)


def exact_routh(c: list[Fraction]) -> bool:
    """Routh-Hurwitz test in exact rationals (coefficients highest power first; Python
    ``Fraction`` or ``flint.fmpq``)."""
    while c and c[0] == 0:
        return False
    if c[0] < 0:
        c = [-x for x in c]
    if any(x <= 0 for x in c):
        return False
    zero = c[0] - c[0]          # Fraction or flint.fmpq: the same exact arithmetic
    r0, r1 = c[0::2], c[1::2]
    rows = [r0, r1 + [zero] * (len(r0) - len(r1))]
    for _ in range(len(c) - 2):
        a, b = rows[-2], rows[-1]
        if b[0] <= 0:
            return False
        new = [(b[0] * a[i + 1] - a[0] * b[i + 1]) / b[0] if i + 1 < len(a) else zero
               for i in range(len(a) - 1)] + [zero]
        rows.append(new)
    return all(r[0] > 0 for r in rows[:len(c)])


def exact_centre_and_degree(fam, vlo, vhi, *, centre: bool = True) -> np.ndarray:
    """Per box: the leading coefficient keeps its sign (exact Bernstein bounds) and, with
    ``centre``, the centre member passes the exact Routh test."""
    entries = fam.exact_tensor_entries()
    n = fam.degree
    out = np.zeros(vlo.shape[0], dtype=bool)
    lead = [(idx[1:], c) for idx, c in entries if idx[0] == n]
    for r in range(vlo.shape[0]):
        mn, mx = exact_bernstein_bounds(lead, [float(x) for x in vlo[r]],
                                          [float(x) for x in vhi[r]])
        if not (mn > 0 or mx < 0):
            continue
        if not centre:
            out[r] = True
            continue
        zc = [Fraction(float(x)) for x in 0.5 * (vlo[r] + vhi[r])]
        out[r] = exact_routh(exact_member(entries, zc, n)[::-1])
    return out


def exact_member(entries, z, degree: int, zero=Fraction(0)) -> list:
    """Ascending exact coefficients of the member at the point ``z``.

    Parameters
    ----------
    entries : list of (index, value)
        A family's exact tensor entries (``ParametricFamily.exact_tensor_entries``):
        ``index`` is ``(power of s, exponents of z...)``.
    z : sequence
        The point (gains, then parameters) as exact numbers of the type of ``zero``.
    degree : int
        Degree in ``s``.
    zero : Fraction or flint.fmpq
        The zero of the number type (``Fraction`` by default, ``flint.fmpq(0)`` for flint).
    """
    c = [zero] * (degree + 1)
    for idx, val in entries:
        v = val
        for k, e in enumerate(idx[1:]):
            if e:
                v *= z[k] ** e
        c[idx[0]] += v
    return c

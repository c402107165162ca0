"""Outer bounds of a polynomial's range on a time window, rounded outward to floats.

The vehicle's coefficients are polynomials in t with decimal coefficients (paper eq. 15,
a scenario file); their ranges and rate bounds over the burn window enter every proof
(the family's b interval, the LMIs' a range and rate). A float evaluation at the
critical points can miss the exact range by a few ulps, so the range here is an
**outer** bound: every coefficient and window end is a ball (python-flint ``arb``)
holding both its float value and the decimal it was written as (its shortest
``repr``), the polynomial is evaluated on subintervals of the window (monotone pieces
by their ends, pieces around a critical point by the mean-value form once narrow),
and the result is rounded outward to floats.

References
----------
R. E. Moore, R. B. Kearfott, M. J. Cloud, *Introduction to Interval Analysis*, SIAM,
2009, sections 5.1 (range enclosure, mean-value form) and 6.1 (subdivision).

Examples
--------
>>> lo, hi = polynomial_range((-33.285, 299.319, -1003.0, 1437.0, -751.562), (0.6, 0.7))
>>> from fractions import Fraction
>>> Fraction(hi) >= Fraction("-1.7840352")     # the exact value at t = 0.6
True
"""

from __future__ import annotations

import functools
import math
from fractions import Fraction

import flint

from robustyaw.analyses.balls import precision

__all__ = ["polynomial_range", "derivative_bound", "widened", "scaled_up", "down", "up"]

#: Relative width under which a piece holding a critical point is bounded by the
#: mean-value form (its overestimate is then about ``|p''| w^2``, far below an ulp).
_NARROW = 2.0**-34


def _ball(x: float) -> flint.arb:
    """A ball holding the float ``x`` and the decimal of its shortest repr."""
    f = Fraction(repr(float(x)))
    dec = flint.arb(flint.fmpq(f.numerator, f.denominator))
    return dec.union(flint.arb(float(x)))


def up(x: flint.arb) -> float:
    """The smallest float found >= every point of the ball ``x``."""
    if not x.is_finite():
        return math.inf
    f = float(x.mid()) + float(x.rad())
    if not x <= flint.arb(f):  # the float sum lost the upper end (cancellation): start there
        f = float(x.upper())   # (within an ulp; stepping ulp by ulp took minutes once)
    while not x <= flint.arb(f):
        f = math.nextafter(f, math.inf)
    return f


def down(x: flint.arb) -> float:
    """The largest float found <= every point of the ball ``x``."""
    return -up(-x)


def _horner(coef: list[flint.arb], t: flint.arb) -> flint.arb:
    out = flint.arb(0)
    for c in reversed(coef):
        out = out * t + c
    return out


def _range(coef: list[flint.arb], t0: flint.arb, t1: flint.arb) -> tuple[float, float]:
    """Floats ``(lo, hi)`` with ``lo <= min p`` and ``hi >= max p`` on the window (ends
    given as balls). Branch and bound: a piece whose natural enclosure lies inside the
    bounds found so far is dropped, a monotone piece gives its ends' values, a narrow
    one its mean-value form; the rest is halved. Every enclosure kept is narrow, so
    rounding it outward costs an ulp, not the radius precision of a wide ball."""
    dcoef = [c * k for k, c in enumerate(coef)][1:] or [flint.arb(0)]
    vals = [_horner(coef, t0), _horner(coef, t1)]          # the range holds the ends' values
    lo, hi = min(down(v) for v in vals), max(up(v) for v in vals)
    stack = [(t0, t1, 0)]
    scale = max(1.0, float(abs(t0).upper()), float(abs(t1).upper()))
    while stack:
        a, b, depth = stack.pop()
        piece = a.union(b)
        whole = _horner(coef, piece)        # natural enclosure: can the piece widen (lo, hi)?
        if whole.is_finite() and down(whole) >= lo and up(whole) <= hi:
            continue
        d = _horner(dcoef, piece)
        if d > 0 or d < 0:                  # monotone: the extremes are the ends' values
            vals = [_horner(coef, a), _horner(coef, b)]
        elif float(piece.rad()) * 2 <= _NARROW * scale or depth > 200:
            m = piece.mid()
            vals = [_horner(coef, m) + d * (piece - m)]     # mean-value form
        else:
            mid = piece.mid()
            stack.append((a, mid, depth + 1))
            stack.append((mid, b, depth + 1))
            continue
        lo = min(lo, *(down(v) for v in vals))
        hi = max(hi, *(up(v) for v in vals))
    return lo, hi


@functools.lru_cache(maxsize=256)
def polynomial_range(coefficients: tuple[float, ...], window: tuple[float, float]
                     ) -> tuple[float, float]:
    """Outer bounds ``(lo, hi)`` of ``p(t) = sum c_i t^i`` for ``t`` in ``window``.

    Every coefficient and window end is taken as a ball holding its float value and
    its decimal reading, so ``lo`` is at most and ``hi`` at least the exact minimum and
    maximum for either reading; both are floats rounded outward.
    """
    with precision():
        coef = [_ball(c) for c in coefficients]
        return _range(coef, _ball(window[0]), _ball(window[1]))


@functools.lru_cache(maxsize=256)
def derivative_bound(coefficients: tuple[float, ...], window: tuple[float, float]) -> float:
    """An outer bound (rounded up) of ``max |p'(t)|`` on ``window``."""
    with precision():
        coef = [_ball(c) for c in coefficients]
        dcoef = [c * k for k, c in enumerate(coef)][1:] or [flint.arb(0)]
        lo, hi = _range(dcoef, _ball(window[0]), _ball(window[1]))
        return max(-lo, hi)


def widened(lo: float, hi: float, rel: float) -> tuple[float, float]:
    """``(lo - rel |lo|, hi + rel |hi|)`` rounded outward (an interval widened by a
    relative error ``rel``)."""
    with precision():
        r = flint.arb(float(rel))
        a, b = flint.arb(float(lo)), flint.arb(float(hi))
        return down(a - r * abs(a)), up(b + r * abs(b))


def scaled_up(x: float, factor: float) -> float:
    """``x * factor`` rounded up."""
    with precision():
        return up(flint.arb(float(x)) * flint.arb(float(factor)))

"""Outer bounds of the burn's ranges against exact rational values (issue 16).

The exact values are those of the paper's eq. 15 (decimal coefficients) at decimal
window ends, computed here with ``fractions.Fraction``; the range ends of a_psidelta
on a window that holds no critical point are its end values, its rate bound the
largest ``|a'|`` at the ends or at the exact critical point of ``a'`` (a rational
root of the quadratic ``a''``, bracketed by bisection in rationals). Every bound
must hold *exactly* (compared as rationals), for several windows, and stay within
1e-12 of the exact value.
"""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction as F

import flint
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from robustyaw.model.enclosure import (
    down,
    polynomial_range,
    precision,
    scaled_up,
    up,
    widened,
)
from robustyaw.model.scenario import Scenario
from robustyaw.model.vehicle import PAPER_COEFFICIENTS

A = [F(repr(c)) for c in PAPER_COEFFICIENTS["a_psidelta"]]


def _p(c, t):
    return sum(ci * t**i for i, ci in enumerate(c))


def _d(c):
    return [i * ci for i, ci in enumerate(c)][1:]


def _extrema(c, t0, t1, n=4000):
    """Exact min and max of the polynomial ``c`` on [t0, t1] up to 1e-15: the ends and the
    critical points, each bracketed in rationals by bisection of the derivative's sign."""
    d = _d(c)
    pts = [t0, t1]
    grid = [t0 + (t1 - t0) * F(k, n) for k in range(n + 1)]
    for a, b in zip(grid, grid[1:], strict=False):
        if _p(d, a) == 0:
            pts.append(a)
        elif _p(d, a) * _p(d, b) < 0:
            for _ in range(60):
                m = (a + b) / 2
                a, b = (m, b) if _p(d, a) * _p(d, m) > 0 else (a, m)
            pts.append((a + b) / 2)
    vals = [_p(c, t) for t in pts]
    return min(vals), max(vals)


@pytest.mark.parametrize("window", [("0.6", "0.7"), ("0.3", "0.7"), ("0.3", "0.4"),
                                    ("0.45", "0.55"), ("0.5", "0.5")])
def test_b_range_and_rate_are_outer_bounds_of_the_exact_values(window):
    t0, t1 = (F(w) for w in window)
    sc = dataclasses.replace(Scenario.paper(), t=(float(t0), float(t1)))
    lo, hi = _extrema(A, t0, t1)
    b0, b1 = sc.b_range
    assert F(b0) <= -hi and -lo <= F(b1)                         # b = -a
    assert float(-hi - F(b0)) < 1e-12 and float(F(b1) + lo) < 1e-12
    dlo, dhi = _extrema(_d(A), t0, t1)
    rate = max(-dlo, dhi)
    assert F(sc.a_rate_bound) >= rate and float(F(sc.a_rate_bound) - rate) < 1e-11


def test_issue_16_numbers_on_0_6_to_0_7():
    """Issue 16: b_range started at 1.7840352000000124 > exact 1.7840352, and the rate
    bound was 23.63406399999991 < exact 23.634064."""
    sc = dataclasses.replace(Scenario.paper(), t=(0.6, 0.7))
    assert F(sc.b_range[0]) <= F("1.7840352")
    assert F(sc.a_rate_bound) >= F("23.634064")


def test_other_vehicle_ranges_are_outer_bounds():
    sc = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
    c = [F(repr(x)) for x in sc.vehicle.coefficients["a_psidelta"]]
    t0, t1 = (F(repr(x)) for x in sc.t)
    lo, hi = _extrema(c, t0, t1)
    a0, a1 = sc.a_range
    e = F(repr(sc.a_rel_error))
    assert F(a0) <= lo - e * abs(lo) and hi + e * abs(hi) <= F(a1)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-100, 100), min_size=1, max_size=5),
       st.floats(0.0, 1.0), st.floats(0.0, 0.5))
# found by this test: a piece's enclosure [-37.01, 1.7e-7] whose upper end the float sum
# mid + rad missed by ~1e8 ulps (rounding it up took 30 s, one ulp at a time)
@example([0.0, 88.47920060333325], 0.0, 0.418335744845857)
def test_range_holds_every_sampled_value_exactly(coefs, t0, w):
    """Hypothesis: every exact value p(t) at rational t in the window lies in the bounds."""
    lo, hi = polynomial_range(tuple(coefs), (t0, t0 + w))
    c = [F(x) for x in coefs]
    for k in range(11):
        t = F(t0) + F(t0 + w) * 0 + (F(t0 + w) - F(t0)) * F(k, 10)
        assert F(lo) <= _p(c, t) <= F(hi)


def test_up_and_down_are_the_nearest_outer_floats_after_cancellation():
    """A ball whose float mid + rad cancels (mid -18.5 with bits beyond a float's, rad
    18.5 + 2e-7): the float sum is ~5e7 ulps below the upper end; up/down still give the
    nearest float outside the ball."""
    with precision():
        mid = F(-18.50700614388071) + F(2, 5) * F(2) ** -48   # 0.4 ulp off the float
        x = flint.arb(flint.fmpq(mid.numerator, mid.denominator)) + flint.arb(0, 18.507006317)
        assert not x <= flint.arb(float(x.mid()) + float(x.rad()))   # the cancelling case
        for ball in (x, -x):
            f = up(ball)
            assert ball <= flint.arb(f) and not ball <= flint.arb(math.nextafter(f, -math.inf))
        assert down(x) == -up(-x) and flint.arb(down(x)) <= x


def test_widened_is_outward():
    lo, hi = widened(-2.0, -1.0, 0.1)
    assert F(lo) <= F(-2) * F("1.1") and F(-1) * F("0.9") <= F(hi)


def _ulps(x: float, k: int = 4) -> F:
    return F(k) * F(math.ulp(x))


@settings(max_examples=60, deadline=None)
@given(st.floats(-1e6, 1e6), st.floats(0.0, 1e6), st.floats(0.0, 0.5),
       st.floats(-1e3, 1e3), st.floats(0.5, 2.0))
def test_widened_and_scaled_up_are_outward_and_tight(lo, span, rel, x, factor):
    """Exact (rational) outer bounds for every sign and magnitude (|hi| != 1 too: the
    relative widening multiplies ``rel`` by ``|hi|``), within 4 ulps of the exact value."""
    hi = lo + span
    wl, wh = widened(lo, hi, rel)
    el, eh = F(lo) - F(rel) * abs(F(lo)), F(hi) + F(rel) * abs(F(hi))
    assert F(wl) <= el and eh <= F(wh)
    assert el - F(wl) <= _ulps(wl) and F(wh) - eh <= _ulps(wh)
    s = scaled_up(x, factor)
    assert F(x) * F(factor) <= F(s) <= F(x) * F(factor) + _ulps(s)


@pytest.mark.parametrize("name", ["paper", "other"])
def test_rate_bound_with_a_relative_error_is_an_outer_bound(name):
    """With a relative error e = 0.05 (both stored scenarios have e = 0, where the factor
    ``1 + e`` is 1): ``a_rate_bound >= (1 + e) max |a'|`` exactly, and within 1e-12."""
    sc = (Scenario.paper() if name == "paper"
          else Scenario.from_toml("examples/scenarios/other_vehicle.toml"))
    sc = dataclasses.replace(sc, a_rel_error=0.05)
    c = [F(repr(x)) for x in sc.vehicle.coefficients["a_psidelta"]]
    t0, t1 = (F(repr(x)) for x in sc.t)
    dlo, dhi = _extrema(_d(c), t0, t1, n=400)
    rate = max(-dlo, dhi) * (1 + F(repr(sc.a_rel_error)))
    assert rate <= F(sc.a_rate_bound) and float(F(sc.a_rate_bound) - rate) < 1e-11


@pytest.mark.parametrize("coefs, window", [((1.0, 0.7), (0.0, 1.0)),
                                           ((-0.3, -1.7, 0.9), (0.1, 0.9)),
                                           ((2.5, 0.0, -0.1), (-0.7, 0.3)),
                                           ((0.25, -1.0, 1.0), (0.0, 1.0)),
                                           ((0.0, 0.0, -1.0, 4.0), (0.0, 1.0))])
def test_range_is_tight_on_exact_decimal_data(coefs, window):
    """Each coefficient and end is a ball holding its decimal and its float, and no
    wider: the range of a polynomial with decimal data is within 1e-12 of the exact
    (rational) range, and outside it.  ``(t - 1/2)^2`` (exact floats) has its minimum 0
    at a bisection point, inside the window: a piece there is not monotone, and its
    mean-value form needs the derivative's enclosure to reach 0.  ``4 t^3 - t^2`` has its
    minimum -1/108 at t = 1/6, in the left half, and the right half (searched first)
    lies inside the end values: the search must go on after a piece that cannot widen
    the bounds."""
    lo, hi = polynomial_range(coefs, window)
    c = [F(repr(x)) for x in coefs]
    elo, ehi = _extrema(c, F(repr(window[0])), F(repr(window[1])), n=200)
    assert F(lo) <= elo and ehi <= F(hi)
    assert float(elo - F(lo)) < 1e-12 and float(F(hi) - ehi) < 1e-12

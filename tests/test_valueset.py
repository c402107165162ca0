"""Tests of robustyaw.analyses.valueset (zero exclusion + mapping theorem).

Sources of the reference answers:

- Routh-Hurwitz for cubics: ``s^3 + a2 s^2 + a1 s + a0`` is Hurwitz iff all
  ``a_i > 0`` and ``a2 a1 > a0`` (any control textbook, e.g. Ogata, *Modern
  Control Engineering*, 5th ed., section 5-6).
- Kharitonov (1978): an interval polynomial is robustly Hurwitz iff its four
  Kharitonov polynomials are; for degree 3 one polynomial suffices
  (Anderson, Jury and Mansour 1987): ``a2_min a1_min > a0_max`` with positive
  lower bounds.
- Vertex stability does not imply robust stability of a polytope of polynomials
  (Bartlett, Hollot and Lin 1988, edge theorem; Barmish 1994, ch. 8): a one-
  parameter affine cubic with stable ends and an unstable middle.
- Degree invariance is needed for zero exclusion (Barmish 1994, ch. 7): a root can
  leave through infinity without crossing the imaginary axis.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import Verdict
from robustyaw.analyses.valueset import (
    MultilinearFamily,
    frequency_cutoff,
    gilbert_directions,
    zero_exclusion_test,
)
from robustyaw.errors import PolynomialError

# p(s, q) = s^3 + q s^2 + (q + 1) s + (4 q - 2.24): a2 a1 - a0 = q^2 - 3 q + 2.24,
# negative exactly for q in (1.4, 1.6) (roots of the quadratic), by the cubic Routh test.
EDGE_FAMILY = MultilinearFamily.from_terms({(): [1, 0, 1, -2.24], "q": [0, 1, 1, 4]})


def _kharitonov_stable(lo, hi):
    """The four Kharitonov polynomials (coefficients highest first) are Hurwitz."""
    lo = np.asarray(lo, float)[::-1]
    hi = np.asarray(hi, float)[::-1]  # ascending powers a0, a1, ...
    patterns = [(0, 0, 1, 1), (1, 1, 0, 0), (0, 1, 1, 0), (1, 0, 0, 1)]
    polys = []
    for pat in patterns:
        c = [hi[k] if pat[k % 4] else lo[k] for k in range(lo.size)]
        polys.append(c[::-1])
    return bool(np.all(hurwitz_stable(np.array(polys))))


@pytest.mark.parametrize("box, expected", [
    ((1.0, 1.39), Verdict.CERTIFIED_STABLE),   # below the unstable band (1.4, 1.6)
    ((1.61, 2.5), Verdict.CERTIFIED_STABLE),   # above it
    ((1.3, 1.45), Verdict.UNSTABLE_MEMBER),    # the vertex q = 1.45 is unstable
])
def test_edge_family_routh_answer(box, expected):
    res = zero_exclusion_test(EDGE_FAMILY, {"q": box})
    assert res.verdict is expected
    if expected is Verdict.CERTIFIED_STABLE:
        assert res.details["min_normalised_margin"] > 0
        assert res.assumptions_held


def test_stable_vertices_unstable_interior_is_not_certified():
    """Bartlett-Hollot-Lin: both ends q = 1, 2.5 and the centre 1.75 are stable, q = 1.5 is not."""
    for q in (1.0, 1.75, 2.5):
        assert hurwitz_stable(EDGE_FAMILY.coefficients([[q]]))[0]
    assert not hurwitz_stable(EDGE_FAMILY.coefficients([[1.5]]))[0]
    res = zero_exclusion_test(EDGE_FAMILY, {"q": (1.0, 2.5)})
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert 1.4 < res.witness["q"] < 1.6      # the analytic unstable band
    assert not res.assumptions["zero exclusion"]
    # without the random search the verdict is the bare test's: not certified
    res0 = zero_exclusion_test(EDGE_FAMILY, {"q": (1.0, 2.5)}, n_random=0)
    assert res0.verdict is Verdict.NOT_CERTIFIED
    assert res.assumptions["stable member"] and res.assumptions["degree invariance"]
    # The unproven frequencies sit at the crossing: a member with a2 a1 = a0 has roots
    # +-j sqrt(a1); at q = 1.4 or 1.6, sqrt(2.4) = 1.549 and sqrt(2.6) = 1.612.
    w = res.details["failed_intervals"].mean(axis=1)
    assert np.all((w > 1.5) & (w < 1.65))


def test_degree_invariance_failure():
    """q s^3 + s^2 + 2 s + 1, q in [-0.5, 1]: p(jw) = (1 - w^2) + j w (2 - q w^2) is never 0
    for q < 2, yet q < 0 members are unstable (a root escapes through infinity)."""
    fam = MultilinearFamily.from_terms({(): [0, 1, 2, 1], "q": [1, 0, 0, 0]})
    ww = np.linspace(0, 100, 20001)
    for q in np.linspace(-0.5, 1, 31):
        val = (1 - ww**2) + 1j * ww * (2 - q * ww**2)
        assert np.min(np.abs(val)) > 0.5
    assert not hurwitz_stable([[-0.5, 1, 2, 1]])[0]
    res = zero_exclusion_test(fam, {"q": (-0.5, 1.0)})
    assert res.verdict is Verdict.NOT_CERTIFIED
    assert not res.assumptions["degree invariance"]
    assert "degree invariance failed" in res.details["reason"]


def test_cubic_interval_polynomial_anderson_jury_mansour():
    # a2 in [2, 3], a1 in [3, 4], a0 in [1, 5.9]: 2 * 3 = 6 > 5.9 -> robustly stable.
    res = zero_exclusion_test(*MultilinearFamily.interval_polynomial([1, 2, 3, 1], [1, 3, 4, 5.9]))
    assert res.verdict is Verdict.CERTIFIED_STABLE
    # a0 up to 6.1 > 6: the Kharitonov vertex (a2, a1, a0) = (2, 3, 6.1) is unstable.
    res = zero_exclusion_test(*MultilinearFamily.interval_polynomial([1, 2, 3, 1], [1, 3, 4, 6.1]))
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert res.witness is not None
    w = res.witness
    assert w["c1"] * w["c2"] < w["c3"]


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    spread=st.floats(0.01, 0.6),
)
def test_interval_quartic_agrees_with_kharitonov(seed, spread):
    """Kharitonov (1978) is exact for interval polynomials; so is the rectangle test."""
    rng = np.random.default_rng(seed)
    roots_ = -rng.uniform(0.3, 3.0, 4)
    nominal = np.poly(roots_)
    lo = nominal * (1 - spread * rng.uniform(0, 1, 5))
    hi = nominal * (1 + spread * rng.uniform(0, 1, 5))
    lo[0] = hi[0] = 1.0
    k = _kharitonov_stable(lo, hi)
    # skip borderline boxes: the verdict must be the same for 0.97x and 1.03x widths
    mid = 0.5 * (lo + hi)
    rad = 0.5 * (hi - lo)
    if _kharitonov_stable(mid - 0.97 * rad, mid + 0.97 * rad) != _kharitonov_stable(
        mid - 1.03 * rad, mid + 1.03 * rad
    ):
        return
    res = zero_exclusion_test(*MultilinearFamily.interval_polynomial(lo, hi))
    assert res.robustly_stable == k


def test_soundness_random_multilinear_members():
    """Certified => every sampled member is Hurwitz (independent Routh check)."""
    rng = np.random.default_rng(7)
    # p(s) = (s + q1)(s^2 + q2 s + q3) + q1 q2 q3 * 0.1 s: multilinear with products.
    fam = MultilinearFamily.from_terms({
        (): [1, 0, 0, 0],
        ("q2",): [0, 1, 0, 0],
        ("q1",): [0, 1, 0, 0],
        ("q3",): [0, 0, 1, 0],
        ("q1", "q2"): [0, 0, 1, 0],
        ("q1", "q3"): [0, 0, 0, 1],
        ("q1", "q2", "q3"): [0, 0, 0.1, 0],
    })
    certified = 0
    for _ in range(12):
        centre = rng.uniform(0.5, 2.0, 3)
        rad = centre * rng.uniform(0.05, 0.9, 3)
        box = {n: (c - r, c + r) for n, c, r in zip(fam.names, centre, rad, strict=True)}
        res = zero_exclusion_test(fam, box, max_intervals=20_000)
        if res.robustly_stable:
            certified += 1
            q = np.array([rng.uniform(*box[n], 2000) for n in fam.names]).T
            assert np.all(hurwitz_stable(fam.coefficients(q)))
    assert certified >= 3


def test_union_of_sub_boxes_and_breakpoints_cover_cutoff():
    fam, box = MultilinearFamily.interval_polynomial([1, 2, 3, 1], [1, 3, 4, 5.0])
    halves = [dict(box, c1=(2.0, 2.5)), dict(box, c1=(2.5, 3.0))]
    res = zero_exclusion_test(fam, halves)
    assert res.robustly_stable and res.details["n_boxes"] == 2
    bp = res.details["breakpoints"]
    assert bp[0] == 0.0 and bp[-1] == pytest.approx(res.details["frequency_cutoff"])
    assert np.all(np.diff(bp) > 0)


def test_frequency_cutoff_is_sound_on_samples():
    """No member has a zero of its even or odd part beyond the cut-off (dense check)."""
    rng = np.random.default_rng(3)
    cmin = np.array([0.5, 1.0, 2.0, 1.0, 0.2])
    cmax = np.array([1.0, 3.0, 5.0, 4.0, 2.0])
    wc = frequency_cutoff(cmin, cmax)
    c = cmin + rng.random((3000, 5)) * (cmax - cmin)
    # even part in x = w^2: c0 x^2 - c2 x + c4; odd part: c1 x - c3 (highest first c0..c4)
    disc = c[:, 2] ** 2 - 4 * c[:, 0] * c[:, 4]
    ok = disc >= 0
    xe = (c[ok, 2] + np.sqrt(disc[ok])) / (2 * c[ok, 0])
    xo = c[:, 3] / c[:, 1]
    assert math.sqrt(max(xe.max(initial=0), 0)) <= wc or math.sqrt(xo.max()) <= wc


def test_gilbert_reaches_the_nearest_hull_point():
    # square with corners 1 +- 1j, 3 +- 1j: nearest point to 0 is 1 (distance 1).
    z = np.array([[1 + 1j, 1 - 1j, 3 + 1j, 3 - 1j]])
    dirs = gilbert_directions(z, np.array([2.0 + 0.5j]), 20)
    best = max(float(np.min((np.conj(d)[:, None] * z).real)) for d in dirs)
    assert best == pytest.approx(1.0, abs=1e-6)


def test_bad_box_names_are_reported():
    with pytest.raises(PolynomialError, match="missing"):
        zero_exclusion_test(EDGE_FAMILY, {"r": (0, 1)})
    with pytest.raises(PolynomialError, match="repeats"):
        MultilinearFamily.from_terms({("q", "q"): [1, 0]})

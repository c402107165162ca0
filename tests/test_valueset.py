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


# --- tests added from mutation testing (tools/mutation.sh analyses, docs/mutation.md) ---

import robustyaw.analyses.valueset as VS  # noqa: E402  (private helpers tested directly)


@pytest.mark.parametrize("cmin, cmax, expected", [
    # 0.5..1 s^2 + 0.02..0.08: E(w) = a0 - a2 w^2, one lower term, so the Cauchy bound
    # sqrt(a0max / a2min) = 0.4 is attained: the member 0.5 s^2 + 0.08 has roots +-0.4j.
    ([0.5, 0.0, 0.02], [1.0, 0.0, 0.08], 0.4),
    # 0.25..1 s^3 + 0.5..1 s + 1: O(w) = a1 w - a3 w^3, root sqrt(a1 / a3) <= sqrt(1/0.25) = 2
    # (member 0.25 s^3 + s + 1); E's leading a2 = 0, so E gives no bound.
    ([0.25, 0.0, 0.5, 1.0], [1.0, 0.0, 1.0, 1.0], 2.0),
    # 1..2 s^4 + 1..16: E(w) = a0 + a4 w^4, roots of modulus (a0 / a4)^(1/4) <= 2.
    ([1.0, 0.0, 0.0, 0.0, 1.0], [2.0, 0.0, 0.0, 0.0, 16.0], 2.0),
    # s^2 + s + 1: the odd part O(w) = 1 never vanishes, so no w > 0 gives a zero.
    ([1.0, 1.0, 1.0], [1.0, 1.0, 1.0], 0.0),
    # [-1, 1] s^2 + [-1, 1] s + 1: both leading intervals contain 0, and the member
    # a s^2 + 1 (a1 = 0) has the zero w = 1 / sqrt(a) for every small a > 0: no cut-off.
    ([-1.0, -1.0, 1.0], [1.0, 1.0, 1.0], math.inf),
])
def test_frequency_cutoff_exact_values(cmin, cmax, expected):
    assert frequency_cutoff(cmin, cmax) == pytest.approx(expected, rel=1e-12)


def _derivative_samples(cmin, cmax, wl, wh, n_w=201):
    """Exact max |d Re p(jw)/dw|, |d Im p(jw)/dw| over the box vertices and a w grid.

    The derivatives are linear in the coefficients, so for each w the max over the box
    is attained at a vertex; the grid gives a lower bound on the sup over [wl, wh].
    """
    n = cmin.size - 1
    corners = np.array(np.meshgrid(*[(0, 1)] * (n + 1), indexing="ij")).reshape(n + 1, -1).T
    verts = np.where(corners == 1, cmax, cmin)  # (V, n + 1) highest first
    w = np.linspace(wl, wh, n_w)
    k = np.arange(n, -1, -1)  # power of each column
    # d/dw c_k (jw)^k = k c_k j^k w^(k-1)
    jk = (1j) ** k
    wp = np.where(k[None, :] >= 1, w[:, None] ** np.maximum(k - 1, 0)[None, :], 0.0)
    der = (verts[:, None, :] * (k * jk)[None, None, :] * wp[None, :, :]).sum(-1)
    return np.abs(der.real).max(), np.abs(der.imag).max()


def test_derivative_bounds_enclose_exact_derivatives():
    """|d Re p(jw)/dw| and |d Im p(jw)/dw| never exceed the bounds (random sign-mixed boxes)."""
    rng = np.random.default_rng(11)
    for _ in range(60):
        n = int(rng.integers(1, 7))
        a = rng.normal(size=n + 1) * rng.uniform(0.1, 3.0)
        b = a + rng.uniform(0.0, 1.5, n + 1)
        wl = rng.uniform(0.0, 3.0)
        wh = wl + rng.uniform(0.0, 2.0)
        l_re, l_im = VS._derivative_bounds(a[None], b[None], np.array([wl]), np.array([wh]))
        s_re, s_im = _derivative_samples(a, b, wl, wh)
        # (a degree-1 polynomial has no even term of power >= 1: l_re is the scalar 0)
        assert np.max(l_re) >= s_re * (1 - 1e-12) - 1e-12
        assert np.max(l_im) >= s_im * (1 - 1e-12) - 1e-12


def test_derivative_bounds_exact_for_a_cubic():
    """a3 s^3 + a2 s^2 + a1 s + a0 with positive coefficients: d Re/dw = -2 a2 w and
    d Im/dw = a1 - 3 a3 w^2 are monotone in every variable, so their sups are corner values:
    2 a2max wh and max(|a1min - 3 a3max wh^2|, |a1max - 3 a3min wl^2|)."""
    cmin, cmax = np.array([1.0, 2.0, 3.0, 0.5]), np.array([2.0, 4.0, 5.0, 7.0])
    wl, wh = 0.5, 1.5
    l_re, l_im = VS._derivative_bounds(cmin[None], cmax[None], np.array([wl]), np.array([wh]))
    assert l_re[0, 0] == pytest.approx(2 * 4.0 * wh, rel=1e-12)
    assert l_im[0, 0] == pytest.approx(max(abs(3.0 - 3 * 2.0 * wh**2), abs(5.0 - 3 * 1.0 * wl**2)),
                                       rel=1e-12)
    s_re, s_im = _derivative_samples(cmin, cmax, wl, wh, n_w=3001)
    assert s_re == pytest.approx(l_re[0, 0], rel=1e-9)
    assert s_im == pytest.approx(l_im[0, 0], rel=1e-9)


def _margins(fam, box, wl, wh):
    boxes = fam._boxes(box)
    verts = VS._vertices(boxes)
    vc = fam.coefficients(verts)
    cc = fam.coefficients(boxes.mean(axis=-1))
    return VS._interval_margins(vc, cc, vc.min(axis=1), vc.max(axis=1), wl, wh, 12), vc


def test_interval_margin_is_a_lower_bound_on_the_distance_to_zero():
    """margin > 0 on [wl, wh] => |p(jw)| >= margin * max_v |p_v(j w_mid)| for every member
    (the margin divides a directional lower bound by scale + lip h >= max_v |p_v|)."""
    rng = np.random.default_rng(5)
    fam, box = MultilinearFamily.interval_polynomial([1, 2, 3, 1], [1.5, 3, 4, 2])
    edges = np.linspace(0.0, 4.0, 41)
    wl, wh = edges[:-1], edges[1:]
    m, vc = _margins(fam, box, wl, wh)
    lo = np.array([box[n][0] for n in fam.names])
    hi = np.array([box[n][1] for n in fam.names])
    coeffs = fam.coefficients(lo + rng.random((400, lo.size)) * (hi - lo))
    coeffs = np.concatenate([coeffs, vc[0]])
    assert np.any(m[:, 0] > 0)
    for i in np.flatnonzero(m[:, 0] > 0):
        w = np.linspace(wl[i], wh[i], 21)
        val = np.abs(np.polynomial.polynomial.polyval(1j * w, coeffs[:, ::-1].T))
        mid = 0.5 * (wl[i] + wh[i])
        scale = np.abs(np.polynomial.polynomial.polyval(1j * mid, vc[0][:, ::-1].T)).max()
        assert val.min() >= m[i, 0] * scale * (1 - 1e-9)


@pytest.mark.parametrize("half_width", [1e-3, 0.3, 3.0, 30.0])
def test_interval_margin_not_positive_around_an_axis_root(half_width):
    """(s^2 + 4)(s + 1) = s^3 + s^2 + 4 s + 4 is a member: p(2j) = 0, so no interval
    containing w = 2 may be proven zero-free, however wide (a wide interval once had a
    negative denominator scale - lip h)."""
    fam, box = MultilinearFamily.interval_polynomial([1, 1, 3.5, 4], [1, 1.5, 4, 4.5])
    wl = np.array([max(0.0, 2.0 - half_width)])
    wh = np.array([2.0 + half_width])
    m, _ = _margins(fam, box, wl, wh)
    assert m[0, 0] <= 0


def test_zero_exclusion_result_contract_on_each_path():
    """Verdict, witness, reason and assumptions of every return path (answers by Routh:
    EDGE_FAMILY is unstable exactly for q in (1.4, 1.6))."""
    def abscissa(q):
        return np.roots(EDGE_FAMILY.coefficients([[q]])[0]).real.max()

    # centre q = 1.5 unstable
    res = zero_exclusion_test(EDGE_FAMILY, {"q": (1.45, 1.55)})
    assert res.theorem == VS.THEOREM
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert res.witness == {"q": 1.5}
    assert res.details == {"reason": "centre unstable"}
    assert res.assumptions == {"degree invariance": True, "stable member": False,
                               "zero exclusion": False}
    # worst member: the sampled member (centre, vertices) of largest spectral abscissa
    qw = res.worst_member["q"]
    assert abscissa(qw) == max(abscissa(q) for q in (1.45, 1.5, 1.55))
    assert np.allclose(np.sort_complex(res.worst_roots),
                       np.sort_complex(np.roots(EDGE_FAMILY.coefficients([[qw]])[0])))
    # centre q = 1.375 stable, vertex q = 1.45 unstable
    res = zero_exclusion_test(EDGE_FAMILY, {"q": (1.3, 1.45)})
    assert res.verdict is Verdict.UNSTABLE_MEMBER and res.theorem == VS.THEOREM
    assert res.witness == {"q": 1.45}
    assert res.details == {"reason": "unstable vertex or sub-box centre"}
    assert res.assumptions == {"degree invariance": True, "stable member": True,
                               "zero exclusion": False}
    assert res.worst_member == {"q": 1.45} and res.worst_roots.size == 3
    # stable centre and vertices, unstable interior: a random member is the witness
    res = zero_exclusion_test(EDGE_FAMILY, {"q": (1.0, 2.5)})
    assert res.theorem == VS.THEOREM and res.worst_roots.size == 3
    assert 1.0 <= res.witness["q"] <= 2.5
    assert not hurwitz_stable(EDGE_FAMILY.coefficients([[res.witness["q"]]]))[0]
    assert res.details["reason"].startswith("zero exclusion not proven on ")
    assert res.details["reason"].endswith(" rad/s; a random member is unstable")
    fi = res.details["failed_intervals"]
    assert fi.ndim == 2 and fi.shape[1] == 2 and np.all(fi[:, 0] < fi[:, 1])
    assert f"w = {fi[0, 0]:.6g} rad/s" in res.details["reason"]
    again = zero_exclusion_test(EDGE_FAMILY, {"q": (1.0, 2.5)})
    assert again.witness == res.witness          # seeded search: reproducible
    res0 = zero_exclusion_test(EDGE_FAMILY, {"q": (1.0, 2.5)}, n_random=0)
    assert res0.theorem == VS.THEOREM and res0.witness is None
    assert res0.assumptions == {"degree invariance": True, "stable member": True,
                                "zero exclusion": False}
    assert res0.details["reason"].startswith("zero exclusion not proven")
    assert res0.worst_roots.size == 3 and res0.worst_member
    # certified
    res = zero_exclusion_test(EDGE_FAMILY, {"q": (1.61, 2.5)}, n_initial=8)
    assert res.theorem == VS.THEOREM and res.verdict is Verdict.CERTIFIED_STABLE
    assert res.witness is None and res.worst_member and res.worst_roots.size == 3
    assert all(res.assumptions.values()) and len(res.assumptions) == 3
    d = res.details
    bp = d["breakpoints"]
    assert d["n_intervals"] == bp.size - 1 and d["n_boxes"] == 1
    assert d["min_normalised_margin"] > 1e-9
    # the initial grid is linspace(0, cutoff, n_initial + 1), then bisected max_depth_used
    # times: every initial edge is a breakpoint, the finest step is cutoff / 8 / 2^depth
    assert np.all(np.isin(np.linspace(0.0, d["frequency_cutoff"], 9), bp))
    assert np.diff(bp).min() == pytest.approx(d["frequency_cutoff"] / 8 / 2 ** d["max_depth_used"])
    used = d["max_depth_used"]
    assert used >= 1
    assert zero_exclusion_test(EDGE_FAMILY, {"q": (1.61, 2.5)}, n_initial=8,
                               max_depth=used).robustly_stable
    short = zero_exclusion_test(EDGE_FAMILY, {"q": (1.61, 2.5)}, n_initial=8,
                                max_depth=used - 1, n_random=0)
    assert short.verdict is Verdict.NOT_CERTIFIED


@pytest.mark.parametrize("lead", [(0.0, 1.0), (-1.0, 0.0), (-1.0, 0.5), (-0.5, 0.9)])
def test_leading_interval_through_zero_is_not_certified(lead):
    """The leading coefficient can vanish: degree invariance fails (Barmish 1994, ch. 7);
    the worst member reported is the vertex of smallest |lead|."""
    fam = MultilinearFamily.from_terms({(): [0, 3, 3, 1], "q": [1, 0, 0, 0]})
    res = zero_exclusion_test(fam, {"q": lead})
    assert res.theorem == VS.THEOREM
    assert res.verdict is Verdict.NOT_CERTIFIED
    assert res.assumptions == {"degree invariance": False, "stable member": False,
                               "zero exclusion": False}
    assert res.details == {"reason": "degree invariance failed: the leading coefficient can vanish"}
    assert res.worst_member == {"q": min(lead, key=abs)}


def test_negative_leading_coefficients_certified_like_their_negation():
    """-p and p have the same roots: the negated Anderson-Jury-Mansour cubic is certified."""
    fam = MultilinearFamily.from_terms({(): [-1, -2, -3, -1], "a": [0, -1, 0, 0],
                                        "b": [0, 0, -1, 0], "c": [0, 0, 0, -1]})
    res = zero_exclusion_test(fam, {"a": (0, 1), "b": (0, 1), "c": (0, 4.9)})
    assert res.verdict is Verdict.CERTIFIED_STABLE


def test_unstable_full_centre_between_stable_sub_boxes():
    """Sub-boxes q in [1.3, 1.4] and [1.6, 1.7] (centres 1.35, 1.65: a2 a1 - a0 = 0.0125 > 0)
    around the unstable band: the centre of the union, q = 1.5, is the witness."""
    res = zero_exclusion_test(EDGE_FAMILY, [{"q": (1.3, 1.4)}, {"q": (1.6, 1.7)}])
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert res.witness == {"q": 1.5}
    assert res.details == {"reason": "centre unstable"}


def test_nothing_proven_reports_empty_breakpoints():
    """One interval [0, cutoff] with no bisection: it contains the crossing frequencies of
    the band (1.4, 1.6), so nothing is proven."""
    res = zero_exclusion_test(EDGE_FAMILY, {"q": (1.0, 2.5)}, n_initial=1, max_depth=0,
                              n_random=0)
    assert res.verdict is Verdict.NOT_CERTIFIED
    d = res.details
    assert d["n_intervals"] == 0 and d["breakpoints"].shape == (0,)
    assert math.isnan(d["min_normalised_margin"])
    assert d["failed_intervals"].shape == (1, 2)


def test_random_witness_lies_in_the_box():
    """A parameter r with no effect and a tiny range: the witness must still be in the box."""
    fam = MultilinearFamily.from_terms({(): [1, 0, 1, -2.24], "q": [0, 1, 1, 4],
                                        "r": [0, 0, 0, 0]})
    res = zero_exclusion_test(fam, {"q": (1.0, 2.5), "r": (5.0, 5.0 + 1e-9)})
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert 5.0 <= res.witness["r"] <= 5.0 + 1e-9 and 1.0 <= res.witness["q"] <= 2.5

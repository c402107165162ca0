"""Tests of robustyaw.analyses.polytopic (vertex and edge tests).

Sources:
- Hurwitz (1895): a quartic a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0 with positive
  coefficients is Hurwitz iff Delta3 = a3 a2 a1 - a4 a1^2 - a3^2 a0 > 0, and
  det H = a0 Delta3. Used with exact rational arithmetic to build a segment whose
  vertices are stable and whose midpoint is not (the classic "vertices are not enough"
  phenomenon, Bialas & Garloff 1985; Barmish 1994, ch. 6).
- Bialas (1985): a segment of Hurwitz polynomials is Hurwitz iff H(Pa)^-1 H(Pb) has no
  real non-positive eigenvalue; cross-checked against dense gridding of lambda + roots.
- Vertex lemma (Bhattacharyya, Chapellat & Keel 1995, ch. 2): a segment whose direction
  is s^t (c s + d) is Hurwitz iff its endpoints are.
- Kharitonov (1978): an interval polynomial is a polytope (a box in coefficient space);
  edge theorem and Kharitonov are both exact, so they must agree.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.kharitonov import kharitonov
from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.polytopic import (
    edge_test,
    hurwitz_matrix,
    polytope_from_affine,
    segment_crossings,
    vertex_lemma_applies,
    vertex_test,
)
from robustyaw.analyses.results import Verdict
from robustyaw.errors import PolynomialError

PA = [1, 4, 28, 6, 21]  # Delta3 = 672 - 36 - 336 = 300 > 0
PB = [1, 29, 21, 12, 8]  # Delta3 = 7308 - 144 - 6728 = 436 > 0


def _delta3(c):
    a4, a3, a2, a1, a0 = c
    return a3 * a2 * a1 - a4 * a1 * a1 - a3 * a3 * a0


def _member(lam):
    return [(1 - lam) * a + lam * b for a, b in zip(PA, PB, strict=True)]


def test_quartic_segment_stable_vertices_unstable_midpoint_exact():
    assert _delta3(PA) == 300 and _delta3(PB) == 436
    assert _delta3(_member(Fraction(1, 2))) == Fraction(-3123, 8)  # exact: midpoint unstable
    vt = vertex_test([PA, PB])
    assert vt.verdict is Verdict.NOT_CERTIFIED
    assert vt.details["reason"] == (
        "all vertices stable; vertices alone do not prove polytope stability"
    )
    et = edge_test([PA, PB])
    assert et.verdict is Verdict.UNSTABLE_MEMBER
    # critical lambdas = roots in (0, 1) of the exact cubic Delta3(lambda)
    pts = [Fraction(k, 3) for k in range(4)]
    vals = [_delta3(_member(x)) for x in pts]
    coeffs = np.polyfit([float(x) for x in pts], [float(v) for v in vals], 3)
    r = np.roots(coeffs)
    r = np.sort(r[(np.abs(r.imag) < 1e-12) & (r.real > 0) & (r.real < 1)].real)
    np.testing.assert_allclose(et.details["critical_lambdas"][0], r, rtol=1e-9)
    lam = et.witness["lambda"]
    assert lam in et.details["critical_lambdas"][0]
    roots = et.details["witness_roots"]
    assert abs(roots.real.max()) < 1e-9 * np.abs(roots).max()  # on the imaginary axis
    # a strictly unstable member lies between the two crossings
    assert not hurwitz_stable(_member(float(r.mean())))


def test_hurwitz_matrix_determinant_is_a0_times_delta3():
    H = hurwitz_matrix(np.array(PA, dtype=float))
    assert np.isclose(np.linalg.det(H), PA[-1] * _delta3(PA))


def _hurwitz_from_roots(draw_re, draw_im):
    """Monic polynomial with roots -re +- j im (pairs), Hurwitz by construction."""
    p = np.array([1.0])
    for re, im in zip(draw_re, draw_im, strict=True):
        p = np.polymul(p, [1.0, 2 * re, re * re + im * im])
    return p


pair = st.tuples(st.floats(0.05, 2.0), st.floats(0.0, 4.0))


@settings(max_examples=60, deadline=None)
@given(a=st.lists(pair, min_size=2, max_size=2), b=st.lists(pair, min_size=2, max_size=2),
       scale=st.floats(0.2, 5.0))
def test_bialas_agrees_with_dense_gridding(a, b, scale):
    pa = _hurwitz_from_roots(*zip(*a, strict=True))
    pb = scale * _hurwitz_from_roots(*zip(*b, strict=True))
    res = edge_test([pa, pb])
    lam = np.linspace(0.0, 1.0, 2001)
    members = (1 - lam[:, None]) * pa + lam[:, None] * pb
    grid_stable = np.all(np.linalg.eigvals(
        np.array([np.vstack([-m[1:] / m[0], np.eye(4)[:-1]]) for m in members])
    ).real < 0, axis=-1)
    if not grid_stable.all():
        assert res.verdict is Verdict.UNSTABLE_MEMBER
    if res.verdict is Verdict.CERTIFIED_STABLE:
        assert grid_stable.all()
    if res.verdict is Verdict.UNSTABLE_MEMBER:
        r = res.details["witness_roots"]
        assert abs(r.real.max()) <= 1e-6 * max(1.0, np.abs(r).max())


@settings(max_examples=60, deadline=None)
@given(a=st.lists(pair, min_size=2, max_size=2), c=st.floats(-3, 3), d=st.floats(-3, 3),
       t=st.integers(0, 3))
def test_vertex_lemma_direction_never_needs_edges(a, c, d, t):
    pa = _hurwitz_from_roots(*zip(*a, strict=True))
    direction = np.zeros(5)
    direction[4 - t] = d  # s^t (c s + d)
    if t + 1 <= 4:
        direction[3 - t] = c
    pb = pa + direction
    if not hurwitz_stable(pb):
        return
    assert vertex_lemma_applies(direction)
    assert vertex_test([pa, pb]).verdict is Verdict.CERTIFIED_STABLE
    assert edge_test([pa, pb]).verdict is Verdict.CERTIFIED_STABLE


def test_vertex_lemma_detection():
    assert vertex_lemma_applies([0, 0, 1.0, 0, 3.0])  # s^2 + 3: even
    assert vertex_lemma_applies([0, 2.0, 0, 1.0, 0])  # 2 s^3 + s = s (2 s^2 + 1)
    assert vertex_lemma_applies([1.0, 2.0, 0, 0])  # s^2 (s + 2)
    assert vertex_lemma_applies([0, 2.0, 4.0, 1.0, 2.0])  # (2 s + 4)(s^2 + 0.5), P even
    assert not vertex_lemma_applies([0, 1.0, 1.0, 1.0, 0])  # s (s^2 + s + 1)


@settings(max_examples=40, deadline=None)
@given(a=st.lists(pair, min_size=2, max_size=2), rel=st.floats(0.0, 0.8), seed=st.integers(0, 99))
def test_edge_theorem_agrees_with_kharitonov_on_interval_polynomials(a, rel, seed):
    centre = _hurwitz_from_roots(*zip(*a, strict=True))
    rng = np.random.default_rng(seed)
    lo = centre - rel * rng.random(5) * np.abs(centre)
    up = centre + rel * rng.random(5) * np.abs(centre)
    lo[0] = up[0] = 1.0
    box = np.stack([lo, up], axis=1)
    P = polytope_from_affine(np.zeros(5), np.eye(5), box)
    kh = kharitonov(lo, up)
    et = edge_test(P.vertices, P.edges)
    if kh.verdict is Verdict.CERTIFIED_STABLE:
        assert et.verdict is Verdict.CERTIFIED_STABLE
    else:
        assert et.verdict is Verdict.UNSTABLE_MEMBER


def test_polytope_from_affine_structure():
    p0 = [1.0, 3.0, 3.0, 1.0]
    d = [[0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]
    box = [(-0.5, 0.5), (0.0, 1.0), (-0.2, 0.3)]
    P = polytope_from_affine(p0, d, box)
    assert P.vertices.shape == (8, 4) and P.edges.shape == (12, 2)
    np.testing.assert_allclose(P.vertices, np.asarray(p0) + P.corners @ np.asarray(d))
    for i, j in P.edges:
        assert np.count_nonzero(P.corners[i] != P.corners[j]) == 1
    assert {tuple(c) for c in P.corners} == set(itertools.product(*box))
    with pytest.raises(PolynomialError, match=r"`box\[1\]` is inverted"):
        polytope_from_affine(p0, d, [(-0.5, 0.5), (1.0, 0.0), (0, 1)])
    with pytest.raises(PolynomialError, match="`directions`"):
        polytope_from_affine(p0, [[1.0, 0.0]], [(0, 1)])


def test_witness_reports_parameters():
    # p(s, q) = s^2 + q s + 1, q in [-1, 1]: the vertex q = -1 is unstable
    P = polytope_from_affine([1.0, 0.0, 1.0], [[0.0, 1.0, 0.0]], [(-1.0, 1.0)])
    res = edge_test(P.vertices, P.edges, parameters=P.corners)
    assert res.verdict is Verdict.UNSTABLE_MEMBER and res.witness["q1"] == -1.0


def test_degree_invariance_failure_is_not_certified():
    # p(s, q) = q s^2 + 2 s + 1, q in [0, 1]: the leading coefficient vanishes at q = 0
    P = polytope_from_affine([0.0, 2.0, 1.0], [[1.0, 0.0, 0.0]], [(0.0, 1.0)])
    for res in (edge_test(P.vertices, P.edges), vertex_test(P.vertices)):
        assert res.verdict is Verdict.NOT_CERTIFIED
        assert res.assumptions["degree invariance"] is False
        assert "degree invariance failed" in res.details["reason"]
    # q in [-1, 1]: vanishes inside the box; never certified (here a witness exists)
    P = polytope_from_affine([0.0, 2.0, 1.0], [[1.0, 0.0, 0.0]], [(-1.0, 1.0)])
    res = edge_test(P.vertices, P.edges)
    assert not res.robustly_stable and res.assumptions["degree invariance"] is False


def test_segment_crossings_scale_invariance():
    # s -> w s and overall scaling map segments to segments: the critical lambdas stay
    w = 37.0
    pw = [np.asarray(p, float) * w ** np.arange(4, -1, -1) * 1e-3 for p in (PA, PB)]
    base = segment_crossings([PA], [PB])[0]
    scaled = segment_crossings([pw[0]], [pw[1]])[0]
    np.testing.assert_allclose(base, scaled, rtol=1e-9)


def test_validation():
    with pytest.raises(PolynomialError, match="`vertices`"):
        vertex_test([[1.0, np.nan]])
    with pytest.raises(PolynomialError, match="`edges`"):
        edge_test([PA, PB], edges=[[0, 2]])
    with pytest.raises(PolynomialError, match="`n_grid`"):
        edge_test([PA, PB], n_grid=1)


# --- tests added from mutation testing (tools/mutation.sh analyses, docs/mutation.md) ---

from robustyaw.analyses.polytopic import EDGE_THEOREM, VERTEX_THEOREM  # noqa: E402

S1_4 = [1, 4, 6, 4, 1]          # (s + 1)^4
S1_3_2 = [1, 5, 9, 7, 2]        # (s + 1)^3 (s + 2); the segment to S1_4 is (s+1)^3 (s+1+lam)


def _abscissa(c):
    return float(np.roots(c).real.max())


def test_hurwitz_matrix_textbook_layout():
    """Hurwitz matrix of s^3 + 2 s^2 + 3 s + 4 (Gantmacher, vol. 2, ch. XV): rows
    (a2, a0, 0), (a3, a1, 0), (0, a2, a0); a quartic adds the pattern one size up."""
    np.testing.assert_array_equal(hurwitz_matrix([1, 2, 3, 4]),
                                  [[2, 4, 0], [1, 3, 0], [0, 2, 4]])
    np.testing.assert_array_equal(hurwitz_matrix([1, 2, 3, 4, 5]),
                                  [[2, 4, 0, 0], [1, 3, 5, 0], [0, 2, 4, 0], [0, 1, 3, 5]])


def test_segment_crossings_excludes_the_endpoints_and_beyond():
    # s^3 + 3 s^2 + 3 s + a0 has a2 a1 = a0 at a0 = 9: on [1, 8] the line crosses at
    # lam = 8/7 > 1 (outside the segment); on [1, 9] exactly at the endpoint lam = 1.
    assert [c.size for c in segment_crossings([[1, 3, 3, 1]], [[1, 3, 3, 8]])] == [0]
    assert [c.size for c in segment_crossings([[1, 3, 3, 1]], [[1, 3, 3, 9]])] == [0]
    # [1, 10]: a0 = 9 at lam = 8/9 inside
    (c,) = segment_crossings([[1, 3, 3, 1]], [[1, 3, 3, 10]])
    assert c.size == 1 and c[0] == pytest.approx(8 / 9, rel=1e-9)
    # degree 0: nothing can cross, for every segment
    out = segment_crossings([[2.0], [1.0], [3.0]], [[3.0], [5.0], [4.0]])
    assert len(out) == 3 and all(c.size == 0 for c in out)
    # the line beyond lam = 1 crosses, the segment does not: certified
    assert edge_test([[1, 3, 3, 1], [1, 3, 3, 8]]).verdict is Verdict.CERTIFIED_STABLE


def test_crossing_on_a_late_edge_is_found():
    """More edges than the degree, the only crossing on the last edge: every edge is tested."""
    v = [S1_4, S1_3_2, PA, PB]
    edges = np.array([(0, 1)] * 5 + [(2, 3)])
    res = edge_test(v, edges, parameters=[[0.0], [1.0], [2.0], [3.0]])
    assert res.verdict is Verdict.UNSTABLE_MEMBER and res.theorem == EDGE_THEOREM
    w = res.witness
    assert (w["edge"], w["vertex_a"], w["vertex_b"]) == (5.0, 2.0, 3.0)
    lam = w["lambda"]
    assert 0 < lam < 1 and w["q1"] == pytest.approx(2.0 + lam)
    p = (1 - lam) * np.array(PA, float) + lam * np.array(PB, float)
    assert [w[f"a{k}"] for k in range(4, -1, -1)] == pytest.approx(p.tolist())
    r = res.details["witness_roots"]
    assert abs(r.real).min() < 1e-6 * abs(r).max()       # a root on the imaginary axis
    assert res.details["reason"] == (
        f"edge 5 has a member with a root on the imaginary axis (lambda={lam:.6g})")
    assert list(res.details["critical_lambdas"]) == [5]


def test_edge_and_vertex_results_contract():
    # unstable vertex: vertex 1 = s^3 + s^2 + s + 3 (a2 a1 = 1 < 3)
    v = [[1, 3, 3, 1], [1, 1, 1, 3], [1, 1, 1, 2]]
    for res in (edge_test(v, parameters=[[0, 1], [2, 3], [4, 5]]),
                vertex_test(v, parameters=[[0, 1], [2, 3], [4, 5]])):
        assert res.verdict is Verdict.UNSTABLE_MEMBER
        assert res.witness == {"vertex": 1.0, "q1": 2.0, "q2": 3.0,
                               "a3": 1.0, "a2": 1.0, "a1": 1.0, "a0": 3.0}
        assert res.details["reason"] == "vertex 1 is not Hurwitz"
        assert res.assumptions == {"degree invariance": True}
    assert vertex_test(v).theorem == VERTEX_THEOREM and edge_test(v).theorem == EDGE_THEOREM
    # worst member: the vertex of largest spectral abscissa, with its roots
    vt = vertex_test(v, parameters=[[0, 1], [2, 3], [4, 5]])
    assert vt.worst_member == {"vertex": 1.0, "q1": 2.0, "q2": 3.0}
    assert np.allclose(np.sort_complex(vt.worst_roots), np.sort_complex(np.roots(v[1])))
    assert vt.details["n_vertices"] == 3 and vt.details["stable"].tolist() == [True, False, False]
    assert vt.details["spectral_abscissae"] == pytest.approx([_abscissa(c) for c in v])
    et = edge_test(v, n_grid=0, parameters=[[0, 1], [2, 3], [4, 5]])
    assert et.worst_member == {"vertex": 1.0, "q1": 2.0, "q2": 3.0}
    assert np.allclose(np.sort_complex(et.worst_roots), np.sort_complex(np.roots(v[1])))
    # grid worst member on an edge: members (1 - lam) pa + lam pb, reported with parameters
    et = edge_test([S1_4, S1_3_2], n_grid=5, parameters=[[0.0], [4.0]])
    assert et.verdict is Verdict.CERTIFIED_STABLE and et.witness is None
    assert et.details["reason"] == ("degree invariant, vertices Hurwitz, no edge crosses the "
                                    "imaginary axis")
    # (s+1)^3 (s+1+lam): abscissa -1 for every lam; the grid's first maximiser is lam = 0
    assert et.worst_member == {"edge": 0.0, "vertex_a": 0.0, "vertex_b": 1.0, "lambda": 0.0,
                               "q1": 0.0}
    assert et.worst_roots.size == 4
    et = edge_test([[1, 3, 4, 1], [1, 3, 4, 8]], n_grid=5, parameters=[[0.0], [4.0]])
    # abscissa grows with a0 (towards the crossing a0 = 12): worst at lam = 1
    assert et.worst_member == {"edge": 0.0, "vertex_a": 0.0, "vertex_b": 1.0, "lambda": 1.0,
                               "q1": 4.0}
    assert np.allclose(np.sort_complex(et.worst_roots), np.sort_complex(np.roots([1, 3, 4, 8])))
    # vertex lemma and single member
    res = vertex_test([[1, 3, 3, 1], [1, 3, 4, 1]])
    assert res.verdict is Verdict.CERTIFIED_STABLE
    assert res.theorem == "vertex lemma for segments (Bhattacharyya, Chapellat & Keel 1995)"
    assert res.assumptions == {"degree invariance": True,
                               "direction s^t (a s + b) P(s), P even or odd": True}
    assert res.details["reason"] == ("both endpoints Hurwitz; the direction has the "
                                     "vertex-lemma form")
    res = vertex_test([[1, 3, 3, 1]])
    assert res.verdict is Verdict.CERTIFIED_STABLE
    assert res.theorem == VERTEX_THEOREM + " (single member)"
    assert res.details["reason"] == "the family has a single member, which is Hurwitz"
    res = vertex_test([[1, 3, 3, 1], [1, 4, 4, 1], [1, 3, 4, 2]])
    assert res.verdict is Verdict.NOT_CERTIFIED and res.theorem == VERTEX_THEOREM
    assert res.witness is None


@pytest.mark.parametrize("test", [vertex_test, edge_test])
def test_leading_coefficients_reaching_zero_are_not_certified(test):
    """-(s + 1)^3 and -3 s^2 - 3 s - 1 (leading coefficient 0): the degree drops."""
    res = test([[-1, -3, -3, -1], [0, -3, -3, -1]])
    assert res.verdict is Verdict.NOT_CERTIFIED
    assert res.assumptions == {"degree invariance": False}
    assert res.details["reason"] == ("degree invariance failed: leading coefficients change "
                                     "sign or vanish")
    assert res.theorem == (VERTEX_THEOREM if test is vertex_test else EDGE_THEOREM)
    # negative leading coefficients throughout: -p has the roots of p
    assert test([[-1, -3, -3, -1], [-1, -3, -4, -1]]).verdict is Verdict.CERTIFIED_STABLE


@settings(max_examples=60, deadline=None)
@given(a=st.floats(0.2, 3), b=st.floats(0.2, 3), t=st.integers(0, 2), odd=st.booleans(),
       p=st.lists(st.floats(0.3, 3), min_size=1, max_size=3))
def test_vertex_lemma_form_detected(a, b, t, odd, p):
    """s^t (a s + b) P(s), P even (or odd): P = sum p_i s^(2i) (times s)."""
    asc = np.zeros(2 * len(p) + 1)
    asc[0::2][: len(p)] = p
    if odd:
        asc = np.concatenate([[0.0], asc])
    d = np.polymul([a, b], asc[::-1])
    d = np.concatenate([d, np.zeros(t)])
    assert vertex_lemma_applies(d)
    # a generic perturbation of a middle coefficient destroys the form
    d2 = d.copy()
    nz = np.flatnonzero(d2)
    if nz.size >= 4:
        d2[nz[1]] += 0.37
        # the form requires E and O to be proportional up to a factor s: check directly
        asc2 = np.trim_zeros(np.trim_zeros(d2, "b"), "f")[::-1]
        even = asc2[0::2]
        odd_c = asc2[1::2]
        prop = (np.linalg.matrix_rank(np.vstack([even[: odd_c.size], odd_c[: even.size]])) <= 1
                if even.size == odd_c.size else False)
        if not prop:
            assert not vertex_lemma_applies(d2)


def test_edge_test_reports_its_documented_tolerances_and_sizes():
    """Defaults as documented: imag_tol = 1e-7, verify_tol = 1e-6; n_grid 0 or >= 2."""
    res = edge_test([S1_4, S1_3_2, [1, 6, 13, 12, 4]])   # third: (s + 1)^2 (s + 2)^2
    assert res.details["imag_tol"] == 1e-7 and res.details["verify_tol"] == 1e-6
    assert res.details["n_vertices"] == 3 and res.details["n_edges"] == 3
    assert res.verdict is Verdict.CERTIFIED_STABLE
    for bad in (1, -1):
        with pytest.raises(PolynomialError, match="n_grid"):
            edge_test([S1_4, S1_3_2], n_grid=bad)
    for ok in (0, 2):
        assert edge_test([S1_4, S1_3_2], n_grid=ok).verdict is Verdict.CERTIFIED_STABLE
    # n_grid = 2 looks at both ends only; (s+1)^2 (s+2)^2 has abscissa -1 like the others
    res = edge_test([[1, 3, 4, 1], [1, 3, 4, 8]], n_grid=2)
    assert res.worst_member["lambda"] == 1.0


def test_tangential_touch_of_the_axis_is_found():
    """a2 = a1 = 1 + lam, a0 = 0.99 + 2.2 lam: a2 a1 - a0 = (lam - 0.1)^2 (cubic Routh), so
    the ends are Hurwitz and the member at lam = 0.1 has roots +-j sqrt(1.1): a double
    root of det H, i.e. a double Bialas eigenvalue mu = 1 - 1/lam = -9 (|mu| > 1)."""
    res = edge_test([[1, 1, 1, 0.99], [1, 2, 2, 3.19]])
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert res.witness["lambda"] == pytest.approx(0.1, abs=1e-4)


def test_unconfirmed_near_real_eigenvalue_is_not_a_witness():
    """A certified quartic segment whose Bialas matrix has a complex pair with Re mu < 0:
    with imag_tol = 0.5 the pair counts as a candidate, its member is Hurwitz (roots), so
    the answer is NOT_CERTIFIED (not a false witness, not a certificate)."""
    pa = np.array([1.0, 5.1, 22.75, 41.47, 64.94])
    pb = np.array([1.0, 2.3, 4.21, 5.3, 2.5])
    mu = np.linalg.eigvals(np.linalg.solve(hurwitz_matrix(pa), hurwitz_matrix(pb)))
    pair = mu[(np.abs(mu.imag) > 1e-3) & (mu.real < 0)]
    assert pair.size == 2 and np.all(np.abs(pair.imag) < 0.5 * np.maximum(1, np.abs(pair)))
    assert not np.any((np.abs(mu.imag) < 1e-9) & (mu.real <= 0))   # no real crossing
    assert edge_test([pa, pb]).verdict is Verdict.CERTIFIED_STABLE
    lam = 1 / (1 - pair[0].real)
    r = np.roots((1 - lam) * pa + lam * pb)
    assert r.real.max() / np.abs(r).max() < -1e-3     # Hurwitz, far beyond verify_tol = 1e-6
    res = edge_test([pa, pb], imag_tol=0.5)
    assert res.verdict is Verdict.NOT_CERTIFIED and res.witness is None
    assert res.theorem == EDGE_THEOREM
    assert res.details["reason"] == ("near-real Bialas eigenvalues could not be confirmed as "
                                     "crossings")
    assert res.details["critical_lambdas"][0] == pytest.approx([lam], rel=1e-6)


def test_no_edges_checks_the_vertices_only():
    res = edge_test([S1_4, S1_3_2], edges=np.zeros((0, 2), dtype=int))
    assert res.verdict is Verdict.CERTIFIED_STABLE and res.details["n_edges"] == 0
    assert res.worst_member["vertex"] in (0.0, 1.0)


def test_segment_crossings_default_tolerance_ignores_a_complex_pair():
    """The complex pair of the segment above (|Im mu| ~ 0.3 |mu|) is no crossing by default."""
    (c,) = segment_crossings([[1.0, 5.1, 22.75, 41.47, 64.94]], [[1.0, 2.3, 4.21, 5.3, 2.5]])
    assert c.size == 0

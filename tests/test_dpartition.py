"""D-partition stability regions: paper member, textbook Routh-Hurwitz regions, Gamma-stability.

Every reference region below is checked against an independent oracle (Routh-Hurwitz
in closed form, ``robustyaw.analyses.polynomials.hurwitz_stable``, or eigenvalues of the
closed-loop state matrix) on >= 10^4 seeded random points of the window, excluding only
points within ``TOL`` (normalised window units) of the region's boundary.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from shapely import affinity

from robustyaw.analyses.dpartition import BoundaryCurve, Region, stability_region
from robustyaw.analyses.polynomials import hurwitz_stable, min_damping, spectral_abscissa
from robustyaw.errors import PolynomialError, RegionError
from robustyaw.family.frozen import characteristic_coefficients, closed_loop_matrix
from robustyaw.model.vehicle import Vehicle

TOL = 2e-3  # distance to the boundary (fraction of the window) excluded from agreement checks
N_POINTS = 10_000

# Source paper, section 5 and Fig. 14: member at t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s,
# zeta = 0.4, window Kp in [0, 400], Kd in [0, 25].
PAPER_WINDOW = ((0.0, 400.0), (0.0, 25.0))


@pytest.fixture(scope="module")
def paper():
    a = Vehicle.paper().a_psidelta(0.6)
    p0, p1, p2 = characteristic_coefficients(0.001, 0.02, 0.4, a)
    return a, (p0, p1, p2), stability_region(p0, p1, p2, PAPER_WINDOW)


def _sample(bounds, n=N_POINTS, seed=0):
    rng = np.random.default_rng(seed)
    (a, b), (c, d) = bounds
    return rng.uniform(a, b, n), rng.uniform(c, d, n)


def _coeffs(polys, k1, k2):
    n = max(len(p) for p in polys)
    P = [np.concatenate([np.zeros(n - len(p)), np.asarray(p, float)]) for p in polys]
    return P[0] + k1[:, None] * P[1] + k2[:, None] * P[2]


def _far_from_boundary(region: Region, k1, k2, tol=TOL):
    """Points farther than ``tol`` (in normalised window units) from the region boundary."""
    if region.is_empty:
        return np.ones(k1.shape, bool)
    (a, b), (c, d) = region.bounds
    g = affinity.affine_transform(region.geometry, [1 / (b - a), 0, 0, 1 / (d - c),
                                                    -a / (b - a), -c / (d - c)])
    pts = shapely.points((k1 - a) / (b - a), (k2 - c) / (d - c))
    return shapely.distance(g.boundary, pts) > tol


def _assert_agrees(region, k1, k2, oracle, max_excluded=0.03):
    far = _far_from_boundary(region, k1, k2)
    inside = region.contains(k1, k2)
    bad = np.flatnonzero((inside != oracle) & far)
    assert bad.size == 0, f"{bad.size} disagreements, e.g. at {k1[bad[:3]]}, {k2[bad[:3]]}"
    assert far.mean() >= 1 - max_excluded  # the check is not vacuous


# ---------------------------------------------------------------------------------------
# The paper's member (source paper, eq. 18-19 and Fig. 14; shared/ANCHORS.md)
# ---------------------------------------------------------------------------------------


def _paper_exact_area(a):
    """Green's theorem on eq. (19): Kp(w) = w^2 Re(-D(jw))/a, Kd(w) = -w Im D(jw)/a."""
    c1, c2, c3 = 0.001 + 2 * 0.4 * 0.02, 2 * 0.4 * 0.001 * 0.02 + 0.02**2, 0.001 * 0.02**2
    kp = lambda w: w**2 * (1 - c2 * w**2) / -a  # noqa: E731
    dkd = lambda w: (2 * c1 * w - 4 * c3 * w**3) / -a  # noqa: E731
    return quad(lambda w: kp(w) * dkd(w), 0.0, 1 / math.sqrt(c2), limit=200)[0]


def test_paper_member_area_and_extent_match_anchors(paper):
    # ANCHORS.md: area about 4,840, Kp up to about 336.9, Kd up to about 21.6; paper
    # Fig. 14: Kp up to ~340, Kd up to ~22. The anchor area is a rounded figure: the exact
    # area (Green's theorem on the paper's eq. 19 curve) is 4853.09, so 1 % tolerance.
    a, _, region = paper
    assert region.area == pytest.approx(4840.0, rel=0.01)
    assert region.max_k1 == pytest.approx(336.9, abs=0.5)
    assert region.max_k2 == pytest.approx(21.6, abs=0.05)
    # Independent exact reference: the polyline is accurate to ~1e-5 relative.
    assert region.area == pytest.approx(_paper_exact_area(a), rel=1e-4)
    # Analytic extremes of eq. (19): max Kp = 1 / (4 c2 |a|), Kd at the Kp = 0 crossing.
    c2 = 2 * 0.4 * 0.001 * 0.02 + 0.02**2
    assert region.max_k1 == pytest.approx(1 / (4 * c2 * -a), rel=1e-5)
    assert region.min_k1 == pytest.approx(0.0, abs=1e-9)
    kinds = {b.kind for b in region.boundaries}
    assert kinds == {"complex", "real"}  # MODEL.md sec. 3: no infinite-root boundary


def test_paper_gains_inside(paper):
    # Source paper, section 6: the chosen design Kp = 1.33, Kd = 0.2 is stable at t = 0.6 s.
    _, _, region = paper
    assert region.contains(1.33, 0.2)
    assert not region.contains(-1.0, 0.2)  # outside the window
    assert not region.contains(350.0, 5.0)  # beyond the largest stable Kp


def test_paper_member_agrees_with_closed_loop_eigenvalues(paper):
    # Cross-method: D-partition vs eigenvalues of the 5x5 closed-loop matrix (family.py).
    a, _, region = paper
    kp, kd = _sample(PAPER_WINDOW, seed=1)
    eig = np.linalg.eigvals(closed_loop_matrix(0.001, 0.02, 0.4, a, kp, kd))
    _assert_agrees(region, kp, kd, np.all(eig.real < 0, axis=-1))


def test_paper_member_agrees_with_hurwitz(paper):
    _, polys, region = paper
    kp, kd = _sample(PAPER_WINDOW, seed=2)
    _assert_agrees(region, kp, kd, hurwitz_stable(_coeffs(polys, kp, kd)))


def test_boundary_provenance_points_are_roots_on_the_axis(paper):
    # Each complex-boundary vertex (k1, k2) at frequency w satisfies p(jw) = 0 (eq. 19).
    _, polys, region = paper
    curves = [b for b in region.boundaries if b.kind == "complex"]
    assert curves and all(isinstance(b, BoundaryCurve) for b in curves)
    for b in curves:
        pts, w = b.points[1:-1], b.omega[1:-1]  # end vertices are tiny overshoots
        c = _coeffs(polys, pts[:, 0], pts[:, 1])
        val = np.array([np.polyval(ci, 1j * wi) for ci, wi in zip(c, w, strict=True)])
        mag = np.array([np.polyval(np.abs(ci), wi) for ci, wi in zip(c, w, strict=True)])
        assert np.all(np.abs(val) <= 1e-9 * mag + 1e-12)


def test_region_reporting(paper):
    _, _, region = paper
    d = json.loads(json.dumps(region.to_dict()))
    assert d["area"] == pytest.approx(region.area)
    assert d["max_k1"] == pytest.approx(region.max_k1)
    assert sum(c["stable"] for c in d["cells"]) == 1
    assert sum(c["area"] for c in d["cells"]) == pytest.approx(400 * 25, rel=1e-9)
    assert "stable area" in region.summary()
    assert len(region.polygons) == 1 and region.polygons[0].shape[1] == 2
    import matplotlib

    matplotlib.use("Agg")
    ax = region.plot(labels=("Kp", "Kd"))
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Kp", "Kd")
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "complex-root boundary" in legend and "real-root boundary" in legend


# ---------------------------------------------------------------------------------------
# Textbook regions with closed-form Routh-Hurwitz boundaries
# ---------------------------------------------------------------------------------------


def test_ogata_b_5_21_quartic():
    # Ogata, Modern Control Engineering, 5th ed., Problem B-5-21:
    # s^4 + 2 s^3 + (4 + K) s^2 + 9 s + 25 is stable iff K > 109/18.  With the constant
    # term freed (k2 instead of 25), Routh's first column gives
    # (2 k1 - 1)/2 > 0 and 0 < k2 < 9 (2 k1 - 1)/4.
    polys = ([1, 2, 4, 9, 0], [0, 0, 1, 0, 0], [0, 0, 0, 0, 1])
    bounds = ((-2.0, 12.0), (-5.0, 40.0))
    r = stability_region(*polys, bounds)
    k1, k2 = _sample(bounds, seed=3)
    closed = (2 * k1 - 1 > 0) & (k2 > 0) & (k2 < 9 * (2 * k1 - 1) / 4)
    _assert_agrees(r, k1, k2, closed)
    _assert_agrees(r, k1, k2, hurwitz_stable(_coeffs(polys, k1, k2)))
    # The textbook slice k2 = 25: stable exactly for K > 109/18 = 6.0556.
    k = np.array([109 / 18 - 1e-3, 109 / 18 + 1e-3])
    assert r.contains(k, 25.0).tolist() == [False, True]
    # Area of the wedge 0 < k2 < 9 (2 k1 - 1)/4 inside the window (triangle + trapezoid).
    k1_top = 40 * 4 / 9 / 2 + 0.5  # where 9 (2 k1 - 1)/4 reaches k2 = 40
    exact = 0.5 * (k1_top - 0.5) * 40 + (12 - k1_top) * 40
    assert r.area == pytest.approx(exact, rel=1e-6)


def test_pi_control_of_nonminimum_phase_plant():
    # Plant G(s) = (1 - s) / ((s + 1)(s + 2)) (right-half-plane zero at s = 1) under PI
    # control Kp + Ki/s: p(s) = s^3 + (3 - Kp) s^2 + (2 + Kp - Ki) s + Ki.  Routh for a
    # cubic (Routh 1877; Ogata, 5th ed., sec. 5-6): Kp < 3, Ki > 0 and
    # (3 - Kp)(2 + Kp - Ki) > Ki, i.e. Ki < (3 - Kp)(2 + Kp)/(4 - Kp).
    # Area = int_{-2}^{3} (x + 3 - 6/(4 - x)) dx = 17.5 - 6 ln 6.
    polys = ([1, 3, 2, 0], [0, -1, 1, 0], [0, 0, -1, 1])
    bounds = ((-3.0, 4.0), (-1.0, 3.0))
    r = stability_region(*polys, bounds)
    kp, ki = _sample(bounds, seed=4)
    closed = (kp < 3) & (ki > 0) & (ki < (3 - kp) * (2 + kp) / (4 - kp))
    _assert_agrees(r, kp, ki, closed)
    assert r.area == pytest.approx(17.5 - 6 * math.log(6), rel=1e-5)
    # Largest Ki: 1 - 6/(4 - x)^2 = 0 at x = 4 - sqrt(6), Ki = 7 - 2 sqrt(6).
    assert r.max_k2 == pytest.approx(7 - 2 * math.sqrt(6), rel=1e-5)
    assert r.max_k1 == pytest.approx(3.0, abs=1e-6)


def test_pd_cannot_stabilise_plant_with_negative_coefficient():
    # G(s) = 1/(s^2 (s - 1)) with PD: p(s) = s^3 - s^2 + Kd s + Kp.  Stodola's necessary
    # condition (all coefficients of a Hurwitz polynomial have one sign) fails for every
    # gain: the region is empty.
    polys = ([1, -1, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0])
    bounds = ((-10.0, 10.0), (-10.0, 10.0))
    r = stability_region(*polys, bounds)
    assert r.is_empty and r.area == 0.0 and r.max_k1 is None
    assert len(r.cells) >= 2 and not any(c.stable for c in r.cells)
    k1, k2 = _sample(bounds, seed=5)
    assert not np.any(r.contains(k1, k2))
    assert not np.any(hurwitz_stable(_coeffs(polys, k1, k2)))
    assert "empty" in r.summary()


def test_first_order_two_stable_cells_and_infinite_boundary():
    # p(s) = k1 s + k2 has its root -k2/k1 < 0 iff k1 k2 > 0: two stable quadrants,
    # separated by the real-root boundary k2 = 0 and the infinite-root boundary k1 = 0.
    r = stability_region([0, 0], [1, 0], [0, 1], ((-1.0, 2.0), (-1.0, 3.0)))
    assert sum(c.stable for c in r.cells) == 2
    assert r.area == pytest.approx(2 * 3 + 1 * 1)
    assert {b.kind for b in r.boundaries} >= {"real", "infinite"}
    k1, k2 = _sample(r.bounds, seed=6)
    _assert_agrees(r, k1, k2, k1 * k2 > 0)


def test_singular_line_when_determinant_vanishes_identically():
    # p(s) = s^4 + s^3 + k2 s^2 + s + k1: both gains act on even powers, so Re/Im of
    # p(jw) = 0 are dependent at every w (Gryazina & Polyak 2006, singular frequencies).
    # Im p(jw) = w - w^3 = 0 at w = 1 gives the singular line k1 - k2 + 1 = 0.  Routh:
    # k2 - 1 > 0, (k2 - 1 - k1)/(k2 - 1) > 0, k1 > 0  <=>  k1 > 0, k2 > k1 + 1.
    polys = ([1, 1, 0, 1, 0], [0, 0, 0, 0, 1], [0, 0, 1, 0, 0])
    bounds = ((-1.0, 3.0), (-1.0, 5.0))
    r = stability_region(*polys, bounds)
    assert r.details["contours"][0]["singular_lines"] == [pytest.approx(1.0)]
    lines = [b for b in r.boundaries if b.kind == "complex"]
    assert len(lines) == 1 and np.allclose(lines[0].omega, 1.0)
    k1, k2 = _sample(bounds, seed=7)
    _assert_agrees(r, k1, k2, (k1 > 0) & (k2 > k1 + 1))
    assert r.area == pytest.approx(0.5 * 3 * 3 + 3 * 1)  # triangle + strip up to k2 = 5


def test_removable_singular_frequency_gives_a_singular_line():
    # p = (s^2 + 1)(s + 2 + k1) + k2 s: at w = 1 the determinant and both Cramer
    # numerators vanish (Gryazina & Polyak 2006, singular frequency): p(j) = j k2, so the
    # whole line k2 = 0 has roots +-j. Routh for s^3 + (2 + k1) s^2 + (1 + k2) s
    # + (2 + k1): 2 + k1 > 0 and (2 + k1)(1 + k2) > 2 + k1  <=>  k1 > -2, k2 > 0.
    polys = ([1, 2, 1, 2], [0, 1, 0, 1], [0, 0, 1, 0])
    bounds = ((-4.0, 2.0), (-2.0, 3.0))
    r = stability_region(*polys, bounds)
    assert r.details["contours"][0]["singular_lines"] == [pytest.approx(1.0)]
    assert r.area == pytest.approx(4 * 3)
    k1, k2 = _sample(bounds, seed=14)
    _assert_agrees(r, k1, k2, (k1 > -2) & (k2 > 0))


def test_curve_with_a_pole_at_a_finite_frequency():
    # p = s^4 + (2 + k2) s^3 + 3 s^2 + (1 + 4 k2) s + k1: p2 = s^3 + 4 s has Im p2(jw) = 0
    # at w = 2 where p1 = 1 is real, so the Cramer determinant vanishes there while the
    # system is inconsistent: the boundary curve escapes to infinity (a pole).  Routh for
    # a quartic (Ogata sec. 5-6): a3 > 0, a3 a2 - a1 > 0, (a3 a2 - a1) a1 - a3^2 a0 > 0,
    # a0 > 0  <=>  k1 > 0, -2 < k2 < 5, k1 < (5 - k2)(1 + 4 k2)/(2 + k2)^2.
    polys = ([1, 2, 3, 1, 0], [0, 0, 0, 0, 1], [0, 1, 0, 4, 0])
    bounds = ((-0.5, 2.0), (-3.0, 6.0))
    r = stability_region(*polys, bounds)
    assert r.details["contours"][0]["poles"] == [pytest.approx(2.0)]
    k1, k2 = _sample(bounds, seed=8)
    closed = (k1 > 0) & (k2 > -2) & (k2 < 5) & (k1 < (5 - k2) * (1 + 4 * k2) / (2 + k2) ** 2)
    _assert_agrees(r, k1, k2, closed)


# ---------------------------------------------------------------------------------------
# Gamma-stability: decay rate and damping
# ---------------------------------------------------------------------------------------

SECOND_ORDER = ([1, 0, 0], [0, 0, 1], [0, 1, 0])  # s^2 + k2 s + k1
SO_WINDOW = ((-1.0, 5.0), (-1.0, 5.0))


def test_second_order_decay_closed_form():
    # s^2 + k2 s + k1 has Re s < -sigma iff q(s) = p(s - sigma) = s^2 + (k2 - 2 sigma) s
    # + (sigma^2 - sigma k2 + k1) is Hurwitz (Ackermann 2002, ch. 4, shifted axis):
    # k2 > 2 sigma and k1 > sigma k2 - sigma^2.
    sigma = 0.5
    r = stability_region(*SECOND_ORDER, SO_WINDOW, decay=sigma)
    k1, k2 = _sample(SO_WINDOW, seed=9)
    _assert_agrees(r, k1, k2, (k2 > 2 * sigma) & (k1 > sigma * k2 - sigma**2))
    # Area: k2 in (1, 5), k1 from sigma k2 - sigma^2 to 5.
    exact = quad(lambda y: 5 - (sigma * y - sigma**2), 2 * sigma, 5)[0]
    assert r.area == pytest.approx(exact, rel=1e-6)


def test_second_order_damping_closed_form():
    # s^2 + k2 s + k1 with k1, k2 > 0 has damping k2/(2 sqrt(k1)) (complex pair) or 1
    # (real roots): damping >= zeta iff k1 > 0 and k2 >= 2 zeta sqrt(k1).
    zeta = 0.5
    r = stability_region(*SECOND_ORDER, SO_WINDOW, damping=zeta)
    k1, k2 = _sample(SO_WINDOW, seed=10)
    _assert_agrees(r, k1, k2, (k1 > 0) & (k2 > 2 * zeta * np.sqrt(np.maximum(k1, 0))))
    exact = quad(lambda x: 5 - 2 * zeta * math.sqrt(x), 0, 5)[0]
    assert r.area == pytest.approx(exact, rel=1e-5)


def test_second_order_decay_and_damping_combined():
    sigma, zeta = 0.3, 0.5
    r = stability_region(*SECOND_ORDER, SO_WINDOW, decay=sigma, damping=zeta)
    k1, k2 = _sample(SO_WINDOW, seed=11)
    closed = ((k2 > 2 * sigma) & (k1 > sigma * k2 - sigma**2)
              & (k1 > 0) & (k2 > 2 * zeta * np.sqrt(np.maximum(k1, 0))))
    _assert_agrees(r, k1, k2, closed)
    r_decay = stability_region(*SECOND_ORDER, SO_WINDOW, decay=sigma)
    r_damp = stability_region(*SECOND_ORDER, SO_WINDOW, damping=zeta)
    both = r_decay.geometry.intersection(r_damp.geometry)
    assert r.area == pytest.approx(both.area, rel=1e-4)


def test_paper_member_decay_region(paper):
    # sigma = 2: inside, every root has Re s < -2; outside but Hurwitz, abscissa >= -2.
    _, polys, plain = paper
    sigma = 2.0
    r = stability_region(*polys, PAPER_WINDOW, decay=sigma)
    kp, kd = _sample(PAPER_WINDOW, seed=12)
    absc = spectral_abscissa(_coeffs(polys, kp, kd))
    far = _far_from_boundary(r, kp, kd)
    inside = r.contains(kp, kd)
    assert np.all(absc[inside & far] < -sigma)
    stable_outside = ~inside & hurwitz_stable(_coeffs(polys, kp, kd)) & far
    assert stable_outside.sum() > 100 and np.all(absc[stable_outside] >= -sigma)
    # Nested: the decay region lies inside the plain region.
    assert r.area < plain.area
    assert r.geometry.difference(plain.geometry).area <= 1e-9 * plain.area
    assert not np.any(inside & ~plain.contains(kp, kd))


def test_paper_member_damping_region(paper):
    _, polys, plain = paper
    zeta = 0.3
    r = stability_region(*polys, PAPER_WINDOW, damping=zeta)
    kp, kd = _sample(PAPER_WINDOW, seed=13)
    c = _coeffs(polys, kp, kd)
    _assert_agrees(r, kp, kd, hurwitz_stable(c) & (min_damping(c) >= zeta))
    assert r.geometry.difference(plain.geometry).area <= 1e-9 * plain.area


# ---------------------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "exc", "name"),
    [
        ({"p0": [1, np.nan, 1]}, PolynomialError, "`p0`"),
        ({"p2": [np.inf, 1]}, PolynomialError, "`p2`"),
        ({"p0": [0, 1, 1], "p1": [0, 1], "p2": [1]}, PolynomialError, "`p0, p1, p2`"),
        ({"bounds": ((1.0, 0.0), (0.0, 1.0))}, RegionError, "`bounds[0]`"),
        ({"bounds": ((0.0, 1.0), (2.0, 2.0))}, RegionError, "`bounds[1]`"),
        ({"bounds": (0.0, 1.0, 2.0)}, RegionError, "`bounds`"),
        ({"omega_max": 0.0}, RegionError, "`omega_max`"),
        ({"omega_max": -3.0}, RegionError, "`omega_max`"),
        ({"damping": 1.0}, RegionError, "`damping`"),
        ({"damping": 0.0}, RegionError, "`damping`"),
        ({"decay": -0.1}, RegionError, "`decay`"),
        ({"decay": float("nan")}, RegionError, "`decay`"),
        ({"n_freq": 3}, RegionError, "`n_freq`"),
    ],
)
def test_bad_inputs_name_the_parameter(kwargs, exc, name):
    args = {"p0": [1, 0, 0], "p1": [0, 0, 1], "p2": [0, 1, 0], "bounds": ((0, 1), (0, 1))}
    args.update(kwargs)
    bounds = args.pop("bounds")
    with pytest.raises(exc) as info:
        stability_region(args.pop("p0"), args.pop("p1"), args.pop("p2"), bounds, **args)
    assert name in str(info.value)


def test_omega_max_override_and_gain_free_family():
    # omega_max covering every crossing (the root bound is 2 sqrt(5) here) changes nothing.
    r1 = stability_region(*SECOND_ORDER, SO_WINDOW)
    r2 = stability_region(*SECOND_ORDER, SO_WINDOW, omega_max=50.0)
    assert r2.details["contours"][0]["t_max"] == 50.0
    assert r1.area == pytest.approx(r2.area, rel=1e-6) == pytest.approx(25.0)
    # Gains that do not enter p: the whole window is stable (s^2 + 3 s + 2) or not.
    r = stability_region([1, 3, 2], [0], [0], ((0, 1), (0, 1)))
    assert r.area == pytest.approx(1.0) and len(r.cells) == 1
    assert stability_region([1, -3, 2], [0], [0], ((0, 1), (0, 1))).is_empty


# ---------------------------------------------------------------------------------------
# Property: random low-degree families agree with Routh-Hurwitz away from the boundary
# ---------------------------------------------------------------------------------------

_coef = st.floats(-3, 3, allow_nan=False).map(lambda x: 0.0 if abs(x) < 0.3 else x)


@st.composite
def _families(draw):
    deg = draw(st.integers(1, 4))
    lead = draw(st.floats(0.5, 3))
    p0 = [lead] + [draw(_coef) for _ in range(deg)]
    p1 = [0.0] + [draw(_coef) for _ in range(deg)]
    p2 = [draw(st.sampled_from([0.0, 0.0, 0.4]))] + [draw(_coef) for _ in range(deg)]
    return p0, p1, p2


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_families(), st.integers(0, 2**31 - 1))
def test_property_contains_agrees_with_hurwitz(polys, seed):
    bounds = ((-3.0, 3.0), (-3.0, 3.0))
    r = stability_region(*polys, bounds)
    assert r.details["coverage"] == pytest.approx(1.0, abs=1e-9)
    k1, k2 = _sample(bounds, n=2000, seed=seed)
    far = _far_from_boundary(r, k1, k2)
    oracle = hurwitz_stable(_coeffs(polys, k1, k2))
    assert not np.any((r.contains(k1, k2) != oracle) & far)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_families(), st.sampled_from([0.2, 0.5]), st.sampled_from([None, 0.3, 0.6]),
       st.integers(0, 2**31 - 1))
def test_property_gamma_regions_agree_with_roots(polys, sigma, zeta, seed):
    bounds = ((-3.0, 3.0), (-3.0, 3.0))
    r = stability_region(*polys, bounds, decay=sigma, damping=zeta)
    k1, k2 = _sample(bounds, n=2000, seed=seed)
    c = _coeffs(polys, k1, k2)
    oracle = spectral_abscissa(c) < -sigma
    if zeta is not None:
        oracle &= min_damping(c) >= zeta
    far = _far_from_boundary(r, k1, k2)
    assert not np.any((r.contains(k1, k2) != oracle) & far)


def test_omega_max_that_misses_the_boundary_is_an_error(paper):
    # Fig. 14 member: the complex-root boundary inside the window runs up to w = 1/sqrt(q4)
    # = 49 rad/s (Kp(w) = w^2 (1 - q4 w^2)/b > 0 below it); a range that stops at 10 rad/s
    # would silently drop most of it, so it must be refused, naming `omega_max`.
    p0, p1, p2 = characteristic_coefficients(0.001, 0.02, 0.4, Vehicle.paper().a_psidelta(0.6))
    window = ((0.0, 400.0), (0.0, 25.0))
    with pytest.raises(RegionError, match="`omega_max`"):
        stability_region(p0, p1, p2, window, omega_max=10.0)
    covering = stability_region(p0, p1, p2, window, omega_max=1000.0)
    assert covering.area == pytest.approx(stability_region(p0, p1, p2, window).area, rel=1e-6)

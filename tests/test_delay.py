"""Time-delay families: construction, the delay oracle's soundness, certificates, tampering.

References used below:
- ``s + 1 + k exp(-sT)``: for ``k > 1`` the first crossing is at ``w = sqrt(k^2 - 1)``,
  ``T* = arccos(-1/k) / sqrt(k^2 - 1)``; for ``|k| < 1`` it is stable for every
  ``T >= 0`` (Michiels and Niculescu 2007, ch. 1; Hale and Verduyn Lunel 1993, ch. 12).
- Lescher and Roos, CDC-ECC 2011, example 1 (as encoded in glob_stab's suite).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import robustyaw as ry
from robustyaw.analyses.quasipolynomial import (
    spectral_abscissa,
    spectral_roots,
    unstable_root_count,
)
from robustyaw.analyses.results import Verdict
from robustyaw.errors import ModelError, RegionError
from robustyaw.family.delay import DelayFamily
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.delay import sampled_stable
from robustyaw.region.delay_oracle import DelayOracle
from robustyaw.region.engine import verify_cells


def first_order(k, T):
    return DelayFamily(["1", "1"], delayed=[{"delay": "T", "p0": ["k"]}],
                       params={"k": k, "T": T})


def t_star(k):
    return float(np.arccos(-1.0 / k) / np.sqrt(k * k - 1.0))


LESCHER1 = dict(p0=["1", "delta*7/200 + 93/200", "delta*(-21/50) + 3/25"],
                delayed=[{"delay": "T", "p0": ["-1/5", "3965/10000 + 35/10000*delta"]},
                         {"delay": "2*T", "p0": ["-3/100"]}])


def lescher(delta=(-1, 1), T=(0, 10)):
    d = dict(LESCHER1)
    return DelayFamily(d["p0"], delayed=d["delayed"], params={"delta": delta, "T": T},
                       name="lescher2011 ex1")


# --------------------------------------------------------------------- hostile input
@pytest.mark.parametrize("kwargs, needle", [
    (dict(delayed=[{"delay": "T", "p0": ["k", "1"]}], params={"k": (0, 1), "T": (0, 1)}),
     "neutral type"),
    (dict(delayed=[{"delay": "T", "p0": ["1", "k", "1"]}], params={"k": (0, 1), "T": (0, 1)}),
     "advanced type"),
    (dict(delayed=[{"delay": "T", "p0": ["k"]}], params={"k": (0, 1), "T": (-0.1, 1)}),
     "must be >= 0"),
    (dict(delayed=[{"delay": "T", "p0": ["k"]}], params={"k": (0, 1), "T": (0, 1e9)}),
     "at most"),
    (dict(delayed=[{"delay": "-T", "p0": ["k"]}], params={"k": (0, 1), "T": (0, 1)}),
     "negative weight"),
    (dict(delayed=[{"delay": "T*k", "p0": ["k"]}], params={"k": (0, 1), "T": (0, 1)}),
     "sum of delay parameters"),
    (dict(delayed=[{"delay": "T", "p0": ["T"]}], params={"k": (0, 1), "T": (0, 1)}),
     "appears in a coefficient"),
    (dict(delayed=[], params={"k": (0, 1)}), "non-empty"),
    (dict(delayed=[{"p0": ["k"]}], params={"k": (0, 1), "T": (0, 1)}), "needs a 'delay'"),
])
def test_hostile_delay_input_one_line_error(kwargs, needle):
    with pytest.raises(ModelError) as exc:
        DelayFamily(["1", "1"], **kwargs)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


def test_map_refuses_negative_delay_bounds():
    with pytest.raises(RegionError, match="must lie in"):
        ry.parameter_map(lescher(), "delta", "T", bounds=((-1, 1), (-1, 5)))


def test_members_are_not_polynomials_and_round_trip():
    fam = first_order((0, 0.5), (0, 2))
    with pytest.raises(ModelError, match="quasi-polynomials"):
        fam.coefficients({"k": 0.1, "T": 1.0})
    back = DelayFamily.from_dict(fam.to_dict())
    w = np.array([0.3, 2.0])
    z = np.array([[0, 0, 0.4, 1.5], [0, 0, 0.1, 0.2]])
    assert np.allclose(back.image(w, z), fam.image(w, z))
    expect = 1j * w + 1 + z[:, 2] * np.exp(-1j * w * z[:, 3])
    assert np.allclose(fam.image(w, z), expect)


# --------------------------------------------------------------- evidence cross-check
def test_argument_principle_agrees_with_spectral_method():
    rng = np.random.default_rng(3)
    for _ in range(12):
        c = np.zeros((1, 2, 3))
        c[0, 0] = [1.0, rng.uniform(0.1, 2), rng.uniform(0.1, 2)]
        c[0, 1, 1:] = rng.uniform(-1.5, 1.5, 2)
        d = np.array([[0.0, rng.uniform(0, 4)]])
        a = spectral_abscissa(c[0], d[0], nodes=60)
        if abs(a) < 1e-3:
            continue
        assert (unstable_root_count(c, d)[0] == 0) == (a < 0)


def test_first_order_delay_margin_matches_the_formula():
    k = 2.0
    ts = t_star(k)
    c = np.array([[[1.0, 1.0], [0.0, k]]])
    assert unstable_root_count(c, np.array([[0, 0.99 * ts]]))[0] == 0
    assert unstable_root_count(c, np.array([[0, 1.01 * ts]]))[0] == 2
    assert abs(spectral_abscissa(c[0], np.array([0, ts]), nodes=60)) < 1e-6


# ------------------------------------------------------------------ oracle soundness
def test_delay_oracle_bound_below_sampled_minimum():
    fam = lescher()
    orc = DelayOracle(fam)
    rng = np.random.default_rng(0)
    n = 40
    w0 = rng.uniform(0, 3, n)
    lo = np.stack([w0, np.zeros(n), np.zeros(n), rng.uniform(-1, 0.8, n),
                   rng.uniform(0, 9, n)], axis=1)
    hi = lo + np.stack([rng.uniform(0, 0.5, n), np.zeros(n), np.zeros(n),
                        rng.uniform(0, 0.2, n), rng.uniform(0, 1, n)], axis=1)
    ctx = orc.prepare(lo, hi)
    d = np.exp(1j * rng.uniform(0, 2 * np.pi, n))
    lb, mag, _, _ = orc.bound(d, ctx, np.arange(n))
    for r in range(n):
        pts = lo[r] + rng.random((4000, 5)) * (hi[r] - lo[r])
        vals = (np.conj(d[r]) * fam.image(pts[:, 0], pts[:, 1:])).real
        assert lb[r] <= vals.min() + 1e-12
    # the rigorous version proves nothing the float bound does not
    sel = np.flatnonzero(lb > 1e-9 * mag)[:6]
    assert np.all(orc.rigorous_bound(d[sel], lo[sel], hi[sel]))


def test_cutoff_dominance_holds_beyond_w():
    fam = lescher()
    orc = DelayOracle(fam)
    zlo = np.array([[0.0, 0, 0, -1, 0]])
    zhi = np.array([[0.0, 0, 0, 1, 10]])
    W = float(orc.cutoff(zlo, zhi)[0])
    assert np.isfinite(W) and orc.rigorous_cutoff_ok(np.array([W * 1.000001]), zlo, zhi)[0]
    assert not orc.rigorous_cutoff_ok(np.array([W * 0.5]), zlo, zhi)[0]
    co, de = fam.term_coefficients({"delta": np.linspace(-1, 1, 9), "T": 0.0})
    r = np.geomspace(W, 100 * W, 50)
    for c in co:
        lead = abs(c[0, 0]) * r ** 2
        rest = sum(np.abs(c[i, j]) * r ** (2 - j) for i in range(3) for j in range(1, 3))
        assert np.all(lead > rest)


# ------------------------------------------------------------------- certification
def test_first_order_certified_up_to_the_margin_and_refused_beyond():
    k = 2.0
    ts = t_star(k)
    ok = ry.robust_stability(first_order((1.5, 2.0), (0.0, 0.95 * ts)))
    assert ok.verdict is Verdict.CERTIFIED_STABLE
    bad = ry.robust_stability(first_order((1.5, 2.0), (0.0, 1.05 * ts)))
    assert bad.verdict is Verdict.UNSTABLE_MEMBER
    assert bad.witness["T"] > ts


def test_every_delay_when_gain_below_one():
    res = ry.robust_stability(first_order((0.0, 0.9), (0.0, 20.0)))
    assert res.verdict is Verdict.CERTIFIED_STABLE


def test_anchor_needed_and_checked_when_delays_start_above_zero():
    res = ry.robust_stability(first_order((1.5, 2.0), (0.5, 1.0)))
    assert res.verdict is Verdict.CERTIFIED_STABLE
    assert res.details["anchor_boxes"] > 0


def test_zero_delay_equals_undelayed_family():
    """``T = [0, 0]``: the same verdicts and (nearly) the same map as the polynomial."""
    fam = DelayFamily(["1", "a", "b", "1"], delayed=[{"delay": "T", "p0": ["0"]}],
                      params={"a": (0.5, 3), "b": (0.5, 3), "T": (0, 0)})
    poly = ParametricFamily(["1", "a", "b", "1"], params={"a": (0.5, 3), "b": (0.5, 3)})
    m1 = ry.parameter_map(fam, "a", "b", grid=(4, 4), max_depth=2)
    m2 = ry.parameter_map(poly, "a", "b", grid=(4, 4), max_depth=2)
    assert abs(m1.fraction - m2.fraction) < 0.02
    a, b = np.meshgrid(np.linspace(0.5, 3, 30), np.linspace(0.5, 3, 30))
    truth = a * b > 1      # s^3 + a s^2 + b s + 1 is Hurwitz iff a b > 1 (a, b > 0)
    assert not np.any(m1.contains(a, b) & ~truth)


def pd_loop(tmax):
    """``s^2 + a s + (k1 + k2 s)``, the proportional part delayed: ``k1 exp(-s T)``."""
    return DelayFamily(["1", "a", "0"], ["0", "0", "0"], ["0", "1", "0"],
                       delayed=[{"delay": "T", "p0": ["0"], "p1": ["1"]}],
                       params={"a": (0.5, 1.0), "T": (0.0, tmax)}, gains=("k1", "k2"))


WINDOW = ((0.01, 4.0), (0.0, 3.0))
BUDGET = ry.RefinementBudget(max_depth=3, grid=(8, 8))


@pytest.fixture(scope="module")
def pd_regions():
    return {t: ry.robust_region(pd_loop(t), WINDOW, budget=BUDGET) for t in (0.0, 0.3, 0.8)}


def test_regions_shrink_as_delay_grows(pd_regions):
    a = [pd_regions[t].certified.area for t in (0.0, 0.3, 0.8)]
    s = [pd_regions[t].sampled_area for t in (0.0, 0.3, 0.8)]
    assert a[0] > a[1] > a[2] > 0 and s[0] > s[1] > s[2]
    # a gain pair certified for T in [0, 0.8] is certified-or-sampled-stable for [0, 0.3]
    c = pd_regions[0.8].certified.cells
    mid = np.stack([0.5 * (c[:, 0] + c[:, 1]), 0.5 * (c[:, 2] + c[:, 3])], axis=1)
    g = pd_regions[0.3].sampled_geometry
    import shapely
    assert shapely.contains_xy(g.buffer(0.2), mid[:, 0], mid[:, 1]).all()


def test_zero_delay_region_equals_the_polynomial_region(pd_regions):
    poly = ParametricFamily(["1", "a", "0"], ["0", "0", "1"], ["0", "1", "0"],
                            params={"a": (0.5, 1.0)}, gains=("k1", "k2"))
    ref = ry.robust_region(poly, WINDOW, budget=BUDGET)
    # s^2 + (a + k2) s + k1 is Hurwitz iff k1 > 0 and k2 > -a: the whole window; the two
    # oracles (delay: modulus cut-off, elevated degree) differ only in boundary cells
    assert ref.certified.area == pytest.approx(pd_regions[0.0].certified.area, rel=0.05)
    assert pd_regions[0.0].certified.area > 0.9 * (3.99 * 3.0)
    assert pd_regions[0.0].sampled_area == pytest.approx(3.99 * 3.0, rel=1e-9)


@pytest.fixture(scope="module")
def lescher_map():
    return ry.parameter_map(lescher(), "delta", "T", grid=(8, 8), max_depth=3)


def test_lescher_map_sound_against_sampled_roots(lescher_map):
    m = lescher_map
    rng = np.random.default_rng(1)
    q = np.stack([rng.uniform(-1, 1, 3000), rng.uniform(0, 10, 3000)], axis=1)
    inside = m.contains(q[:, 0], q[:, 1])
    st = sampled_stable(m.family, q[inside], [])
    assert inside.sum() > 100 and st.all()
    # the stable pocket around T = 8 s for delta near -1 (Lescher and Roos 2011) is found
    assert bool(m.contains(-0.99, 7.9))
    # spectral brute force at a few certified points
    for x, t in q[inside][:8]:
        co, de = m.family.term_coefficients({"delta": x, "T": t})
        assert spectral_abscissa(co[0], de[0], nodes=50) < 0
    for w in m.witnesses[:5]:
        co, de = m.family.term_coefficients(dict(zip(m.family.names, w, strict=True)))
        assert spectral_abscissa(co[0], de[0], nodes=50) > 0


def test_map_verify_checks_the_claimed_delay_boxes_and_anchors(lescher_map):
    m = lescher_map
    assert m.verify() and m.verify(rigorous=False)
    cert = m.certificates
    # a forged certificate: one cell's delay interval shrunk
    boxes = cert.boxes.copy()
    boxes[0, 1, 1] = 0.5 * (boxes[0, 1, 0] + boxes[0, 1, 1])
    forged = dataclasses.replace(m, certificates=dataclasses.replace(cert, boxes=boxes))
    assert not forged.verify()
    # anchors dropped or re-pointed
    has = np.flatnonzero(m.anchors[1] >= 0)
    assert has.size
    assert not dataclasses.replace(m, anchors=None).verify()
    bad_of = m.anchors[1].copy()
    bad_of[has[0]] = -1
    assert not dataclasses.replace(m, anchors=(m.anchors[0], bad_of)).verify()
    # an anchor moved off its cell's centre member
    a = m.anchors[0]
    ab = a.boxes.copy()
    ab[0, 1, :] += 0.01
    forged_a = dataclasses.replace(m, anchors=(dataclasses.replace(a, boxes=ab), m.anchors[1]))
    assert not forged_a.verify()


@pytest.mark.parametrize("k, T, expect", [(2.0, 1.0, 0), (2.0, 1.5, 2), (2.0, 5.0, 4),
                                           (0.5, 3.0, 0), (3.0, 0.2, 0), (3.0, 2.0, 2)])
def test_anchor_root_count_matches_the_spectral_count(k, T, expect):
    """The rigorous phase count of one member equals the roots counted numerically."""
    from robustyaw.region.delay import anchor_root_counts
    from robustyaw.region.engine import certify_cells

    fam = first_order((k, k), (T, T))
    orc = DelayOracle(fam)
    ok, cert = certify_cells(orc, np.zeros((1, 4)), boxes=np.array([[[k, k], [T, T]]]))
    assert ok[0]
    roots = spectral_roots(np.array([[1.0, 1.0], [0, k]]),
                                                       np.array([0, T]), nodes=80)
    assert int(np.sum(roots.real > 1e-9)) == expect
    assert anchor_root_counts(orc, cert)[0] == expect


def test_rigorous_recheck_of_a_delay_certificate_and_forged_direction():
    fam = first_order((1.5, 2.0), (0.0, 1.0))
    res = ry.robust_stability(fam)
    cert = res.details["certificate"]
    orc = DelayOracle(fam)
    assert verify_cells(orc, cert, rigorous=True).all()
    bad = dataclasses.replace(cert, direction=-cert.direction)
    assert not verify_cells(orc, bad).any()
    assert not verify_cells(orc, bad, rigorous=True).any()
    cut = dataclasses.replace(cert, cutoff=cert.cutoff * 0.3)
    assert not verify_cells(orc, cut, rigorous=True).any()


def test_robust_region_of_a_delay_family_is_sound(pd_regions):
    reg = pd_regions[0.8]
    fam = reg.family
    assert reg.certified.cells.shape[0] > 0 and reg.certified.verify()
    rng = np.random.default_rng(2)
    g = np.stack([rng.uniform(0.01, 4, 400), rng.uniform(0, 3, 400)], axis=1)
    g = g[reg.certified.contains(g[:, 0], g[:, 1])]
    assert g.shape[0] > 20
    for a, t in ((0.5, 0.8), (1.0, 0.8), (0.5, 0.0), (0.75, 0.4)):
        qq = np.broadcast_to([a, t], (g.shape[0], 2))
        co, de = fam.term_coefficients(qq, g)
        assert (unstable_root_count(co, de) == 0).all()
        assert spectral_abscissa(co[0], de[0], nodes=40) < 0



def test_robust_region_with_a_delay_away_from_zero_uses_anchors():
    fam = pd_loop(0.8).with_box({"T": (0.4, 0.5)})
    reg = ry.robust_region(fam, WINDOW, budget=ry.RefinementBudget(max_depth=2))
    orc = reg.certified.oracle
    assert reg.certified.cells.shape[0] > 0 and len(orc.anchors) > 0
    assert reg.certified.verify()
    # a forged anchor (moved off its cell's centre) fails the re-check of its cell
    key = next(iter(orc.anchors))
    cert = orc.anchors[key]
    orc.anchors[key] = dataclasses.replace(cert, boxes=cert.boxes + 0.01)
    assert not reg.certified.verify()
    orc.anchors[key] = cert
    rng = np.random.default_rng(7)
    g = np.stack([rng.uniform(0.01, 4, 300), rng.uniform(0, 3, 300)], axis=1)
    g = g[reg.certified.contains(g[:, 0], g[:, 1])]
    for a, t in ((0.5, 0.4), (1.0, 0.5)):
        co, de = fam.term_coefficients(np.broadcast_to([a, t], (g.shape[0], 2)), g)
        assert (unstable_root_count(co, de) == 0).all()

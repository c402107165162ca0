"""Certified D-stability (decay, damping sector) and the certified delay margin.

Cross-checks are against exact roots (numpy) and the independent sampled margins of
:mod:`robustyaw.design.margins` (``PM / w_c`` at sampled members), and for delays the
Chebyshev collocation of :mod:`robustyaw.analyses.quasipolynomial`.
"""

from __future__ import annotations

import dataclasses
import itertools
from fractions import Fraction

import numpy as np
import pytest

from robustyaw.analyses.quasipolynomial import spectral_abscissa, unstable_root_count
from robustyaw.design.margins import box_margins
from robustyaw.errors import RegionError, ScenarioError
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily, yaw_delay_family, yaw_family_for
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import RefinementBudget
from robustyaw.region.delay_margin import certified_delay_margin, delayed_gain_family
from robustyaw.region.gamma import (
    SectorOracle,
    certified_damping,
    certified_decay,
    gamma_region,
    sector_point,
    shifted_family,
)

CUBIC = ParametricFamily(["1", "a", "b", "1"], params={"a": (2, 3), "b": (3, 4)})


def sampled_roots(fam, n=11, gains=None):
    axes = [np.linspace(lo, hi, n) for lo, hi in fam.box]
    q = np.array(list(itertools.product(*axes)))
    return np.concatenate([np.roots(c) for c in fam.coefficients(q, gains)])


def test_shifted_family_is_exact():
    sf = shifted_family(CUBIC, 0.25)
    q = np.array([[2.3, 3.7]])
    r1 = np.sort_complex(np.roots(CUBIC.coefficients(q)[0]))
    r2 = np.sort_complex(np.roots(sf.coefficients(q)[0]))
    assert np.allclose(r1 + 0.25, r2)


def test_sector_point_is_rational_on_the_circle_and_conservative():
    for z in (0.05, 0.1, 0.5, 0.9):
        ur, ui, zeta = sector_point(z)
        assert isinstance(ur, Fraction) and ur * ur + ui * ui == 1 and ui > 0
        assert -ur >= Fraction(z) and zeta - z < 1e-8
    with pytest.raises(RegionError, match="open interval"):
        sector_point(1.0)


def test_certified_damping_and_decay_below_the_exact_worst():
    r = sampled_roots(CUBIC)
    worst_z = float(np.min(-r.real / np.abs(r)))
    worst_s = float(np.min(-r.real))
    bz = certified_damping(CUBIC, None)
    bs = certified_decay(CUBIC, None, upper=2.0)
    assert bz.value <= worst_z and bz.value > worst_z - 0.01
    assert bs.value <= worst_s and bs.value > worst_s - 0.03
    assert bz.verify(CUBIC, None) and bs.verify(CUBIC, None)
    # forged claims: a larger damping than the certificate's sector, another family
    assert not dataclasses.replace(bz, value=bz.value + 0.05).verify(CUBIC, None)
    other = CUBIC.with_box({"a": (1.5, 3)})
    assert not bz.verify(other, None) and not bs.verify(other, None)
    assert not dataclasses.replace(bs, value=bs.value * 1.5).verify(CUBIC, None,
                                                                    rigorous=False)


def test_sector_member_test_matches_roots():
    rng = np.random.default_rng(4)
    o = SectorOracle(ParametricFamily(["1", "a", "b", "c"], params={
        "a": (0, 5), "b": (0, 5), "c": (0, 5)}), 0.3)
    for _ in range(60):
        q = rng.uniform(0.05, 5, 3)
        r = np.roots([1, *q])
        inside = bool(np.all(-r.real / np.abs(r) > o.zeta + 1e-9))
        outside = bool(np.any(-r.real / np.abs(r) < o.zeta - 1e-9))
        got = bool(o.member_ok(np.r_[0, 0, q][None], np.r_[0, 0, q][None])[0])
        if inside or outside:
            assert got == inside


@pytest.fixture(scope="module")
def other_gamma():
    sc = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
    fam = YawFamily.from_scenario(sc)
    return sc, gamma_region(fam, (sc.kp_range, sc.kd_range), damping=0.05, decay=0.2,
                            n_samples=2, budget=RefinementBudget(max_depth=2,
                                                                 grid=(8, 8)))


def test_gamma_region_sound_against_roots(other_gamma):
    sc, g = other_gamma
    fam = g.family
    assert g.area > 0 and g.verify()
    rng = np.random.default_rng(5)
    k = np.stack([rng.uniform(*sc.kp_range, 3000), rng.uniform(*sc.kd_range, 3000)], 1)
    k = k[g.contains(k[:, 0], k[:, 1])][:60]
    assert k.shape[0] > 10
    q = fam.lower + rng.random((40, fam.n_params)) * (fam.upper - fam.lower)
    q = np.concatenate([q, np.array(list(itertools.product(*fam.box)))])
    for kk in k:
        r = np.concatenate([np.roots(c) for c in fam.coefficients(q, kk)])
        assert np.all(-r.real / np.abs(r) >= 0.05) and np.all(r.real < -0.2)


def test_gamma_verify_checks_the_claim(other_gamma):
    _, g = other_gamma
    assert not dataclasses.replace(g, damping=0.3).verify()
    assert not dataclasses.replace(g, decay=0.5).verify()
    assert not dataclasses.replace(g, family=g.family.with_box({"zeta": (0.05, 0.6)})
                                   ).verify()
    parts = dict(g.parts)
    parts.pop("decay")
    assert not dataclasses.replace(g, parts=parts).verify()


def roots_in_gamma(g, k, n=40, seed=5):
    """Exact roots (numpy) of random members and the box's corners at gains ``k``: every
    root has damping >= g.damping and Re s < -g.decay (each constraint claimed)."""
    fam = g.family
    rng = np.random.default_rng(seed)
    q = fam.lower + rng.random((n, fam.n_params)) * (fam.upper - fam.lower)
    q = np.concatenate([q, np.array(list(itertools.product(*fam.box)))])
    for kk in k:
        r = np.concatenate([np.roots(c) for c in fam.coefficients(q, kk)])
        if g.damping is not None and not np.all(-r.real / np.abs(r) >= g.damping):
            return False
        if g.decay is not None and not np.all(r.real < -g.decay):
            return False
    return True


def certified_points(g, window, n=3000, keep=40, seed=6):
    rng = np.random.default_rng(seed)
    k = np.stack([rng.uniform(*window[0], n), rng.uniform(*window[1], n)], 1)
    return k[g.contains(k[:, 0], k[:, 1])][:keep]


def depth_budget(depth, **kw):
    """A budget stopped by its depth (cells and refinements: work, no time limit)."""
    return RefinementBudget(max_depth=depth, **kw)


#: Work budget of the paper-box Gamma regions: 16 x 16 cells, 4 quadtree refinements.
DEPTH4 = depth_budget(4)


@pytest.mark.slow
def test_paper_gamma_region_covers_the_sampled_region():
    """Damping >= 0.05 on the paper's scenario (every root: the steering machine's own
    pair is damped below 0.1 at its zeta = 0.1 corner, so damping >= 0.1 is empty there:
    see test_paper_damping_01_is_empty). Measured 97.6 % at depth 4 (about 20 s CPU),
    never outside the sampled region, sound against exact roots."""
    sc = Scenario.paper()
    win = (sc.kp_range, sc.kd_range)
    g = gamma_region(YawFamily.from_scenario(sc), win, damping=0.05, budget=DEPTH4)
    _covers_and_sound(g, win)


@pytest.mark.slow
def test_damping_01_region_where_it_exists():
    """Damping >= 0.1 on the paper's vehicle with the steering machine's damping in
    [0.15, 0.9] (where the every-root region is not empty): measured 97.5 % of the sampled
    Gamma region at depth 4 (about 30 s CPU), never outside it, sound against roots."""
    sc = Scenario.paper()
    win = (sc.kp_range, sc.kd_range)
    fam = YawFamily.from_scenario(sc).with_box({"zeta": (0.15, 0.9)})
    g = gamma_region(fam, win, damping=0.1, budget=DEPTH4)
    _covers_and_sound(g, win)


@pytest.mark.slow
def test_paper_decay_region_covers_the_sampled_region():
    """Re s < -0.1 for every member on the paper's box: measured 98.4 % of the sampled
    region at depth 4 (about 17 s CPU), never outside it, sound against exact roots."""
    sc = Scenario.paper()
    win = (sc.kp_range, sc.kd_range)
    g = gamma_region(YawFamily.from_scenario(sc), win, decay=0.1, budget=DEPTH4)
    _covers_and_sound(g, win)


def test_damping_01_region_cheap():
    """The same claim at a small budget (8 x 8 cells, one refinement): sound, inside."""
    sc = Scenario.paper()
    win = (sc.kp_range, sc.kd_range)
    fam = YawFamily.from_scenario(sc).with_box({"zeta": (0.15, 0.9)})
    g = gamma_region(fam, win, damping=0.1, n_samples=2,
                     budget=depth_budget(1, grid=(8, 8)))
    assert g.area > 0.5 * g.sampled_area and shapely_inside(g) and g.verify()
    k = certified_points(g, win, keep=15)
    assert k.shape[0] >= 10 and roots_in_gamma(g, k, n=20)


def _covers_and_sound(g, win):
    """At least 97 % of the sampled Gamma region, never outside it, verified, and the
    roots of members at 20 or more certified gain points inside Gamma."""
    assert g.coverage >= 0.97 and shapely_inside(g) and g.verify()
    k = certified_points(g, win)
    assert k.shape[0] >= 20 and roots_in_gamma(g, k)


def shapely_inside(g):
    import shapely

    return float(shapely.difference(g.geometry, g.sampled_geometry.buffer(1e-6)).area) == 0.0


def test_paper_damping_01_is_empty():
    sc = Scenario.paper()
    fam = YawFamily.from_scenario(sc)
    g = gamma_region(fam, (sc.kp_range, sc.kd_range), damping=0.1)
    assert g.sampled_area == 0 and g.area == 0
    # independent of the D-partition: at every gain pair of a grid over the window some
    # zeta = 0.1 corner member has a root with damping < 0.1, by isolating balls of the
    # exact rational polynomial's roots (python-flint), or a root in Re s >= 0
    import flint

    box = list(fam.box)
    box[2] = (0.1, 0.1)
    corners = np.array(list(itertools.product(*box)))
    for kp in np.linspace(*sc.kp_range, 9):
        for kd in np.linspace(*sc.kd_range, 7):
            below = False
            for c in fam.coefficients(corners, [kp, kd]):
                P = flint.fmpq_poly([flint.fmpq(*Fraction(float(x)).as_integer_ratio())
                                     for x in c[::-1]])
                for z, _ in P.complex_roots():
                    x, y = z.real, z.imag
                    if x >= 0 or 99 * x * x < y * y:   # zeta < 0.1 <=> 99 x^2 < y^2
                        below = True
            assert below, (kp, kd)


# ------------------------------------------------------------------ delay margin
def test_scenario_loop_delay_validated_and_round_trips():
    sc = dataclasses.replace(Scenario.paper(), loop_delay=(0.0, 0.02))
    assert Scenario.from_dict(sc.to_dict()) == sc
    assert "loop_delay" not in Scenario.paper().to_dict()
    for bad in ((-0.01, 0.02), (0.0, 50.0), (0.03, 0.02)):
        with pytest.raises(ScenarioError) as exc:
            dataclasses.replace(Scenario.paper(), loop_delay=bad)
        assert "loop_delay" in str(exc.value) and "\n" not in str(exc.value)
    fam = yaw_family_for(sc)
    assert fam.delay_names == ("T",) and fam.delay_box == ((0.0, 0.02),)
    assert isinstance(yaw_family_for(Scenario.paper()), YawFamily)


#: The recommended gains on the paper scenario (README, design section).
RECOMMENDED = (0.5806, 0.4322)


@pytest.fixture(scope="module")
def margin_recommended():
    return certified_delay_margin(Scenario.paper(), RECOMMENDED, t_max=1.0, tol=0.004)


def test_certified_delay_margin_against_sampled_and_brute_force(margin_recommended):
    dm = margin_recommended
    sc = Scenario.paper()
    s_margin, member = box_margins(sc, *RECOMMENDED).worst("delay")
    # the proof never exceeds the sampled margin (PM / w_c), and is tight to the bisection
    assert dm.value <= s_margin + 1e-9 and dm.value > 0.97 * s_margin
    fam = yaw_delay_family(sc.tau1, sc.tau2, sc.zeta, sc.b_range, (0, 1.0))
    # brute force at the certified delay: every sampled member stable (argument
    # principle and Chebyshev collocation) ...
    axes = [np.linspace(lo, hi, 3) for lo, hi in fam.box[:4]]
    q = np.array(list(itertools.product(*axes)))
    qq = np.c_[q, np.full(len(q), dm.value)]
    co, de = fam.term_coefficients(qq, [*RECOMMENDED])
    assert (unstable_root_count(co, de) == 0).all()
    assert max(spectral_abscissa(c, d, nodes=24)
               for c, d in zip(co[::10], de[::10], strict=True)) < 0
    # ... and 2 % beyond the sampled margin its worst member is unstable
    w = {**member, "b": -member["a"], "T": 1.02 * s_margin}
    co, de = fam.term_coefficients({k: w[k] for k in fam.names}, [*RECOMMENDED])
    assert spectral_abscissa(co[0], de[0], nodes=40) > 0


def test_delay_margin_verify_checks_the_claim(margin_recommended):
    dm = margin_recommended
    fam = YawFamily.from_scenario(Scenario.paper())
    assert dm.verify(fam, RECOMMENDED, rigorous=False)
    assert not dm.verify(fam, (0.6, RECOMMENDED[1]), rigorous=False)
    assert not dataclasses.replace(dm, value=dm.value * 1.1).verify(fam, RECOMMENDED,
                                                                    rigorous=False)
    assert not dm.verify(fam.with_box({"zeta": (0.05, 0.4)}), RECOMMENDED,
                         rigorous=False)
    # a stored oracle that accepts anything does not help: verify builds the claim's own

    class Yes:
        family = dm.family

        def __getattr__(self, name):
            return lambda *a, **k: np.ones(a[0].shape[0] if a else 1, bool)

    bad = dataclasses.replace(dm.certificate, direction=-dm.certificate.direction)
    assert not dataclasses.replace(dm, certificate=bad, oracle=Yes()).verify(
        fam, RECOMMENDED, rigorous=False)
    assert not dataclasses.replace(dm, certificate=bad).verify(fam, RECOMMENDED,
                                                               rigorous=False)


def test_delayed_gain_family_refuses_bad_input():
    with pytest.raises(RegionError, match="no gain terms"):
        delayed_gain_family(CUBIC, 0.1)
    with pytest.raises(RegionError, match="t_max"):
        certified_delay_margin(Scenario.paper(), (1.0, 0.2), t_max=-1)

"""The delayed yaw loop: YawDelayOracle, its region, and the sampled delayed region.

Cross-checks: the oracle's bounds against the quasi-polynomial evaluated directly
(``DelayFamily.image``), the certified region against the D-partition of delayed members
and against Chebyshev collocation (spectral abscissa) and the argument principle at
members, the zero-delay region against the undelayed yaw oracle's.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
import shapely

from robustyaw.analyses.quasipolynomial import spectral_abscissa, unstable_root_count
from robustyaw.errors import RegionError, ScenarioError
from robustyaw.family.delay import DelayFamily
from robustyaw.family.yaw import YawFamily, yaw_delay_family
from robustyaw.model.scenario import Scenario
from robustyaw.region.engine import certify_cells, verify_cells
from robustyaw.region.gain_region import RegionResolution, robust_gain_region
from robustyaw.region.yaw_delay_oracle import YawDelayOracle, delayed_gain_minimum
from robustyaw.region.yaw_oracle import YawOracle

OTHER = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
RES = RegionResolution(n_actuator=2, n_times=3, grid=(8, 8), max_depth=4, target=0.02)
BOX = ((0.003, 0.012), (0.015, 0.04), (0.3, 0.7), (2.9, 3.9))


def fam_of(T):
    return yaw_delay_family(*BOX, (0.0, T))


@pytest.fixture(scope="module")
def other_regions():
    return {T: robust_gain_region(dataclasses.replace(OTHER, loop_delay=(0.0, T)),
                                  resolution=RES) for T in (0.0, 0.02, 0.04)}


@pytest.fixture(scope="module")
def other_undelayed():
    return robust_gain_region(OTHER, resolution=RES)


def test_bound_below_the_sampled_minimum():
    rng = np.random.default_rng(3)
    fam = fam_of(0.05)
    o = YawDelayOracle(fam)
    n = 300
    lo = np.array([0.0, 0.0, 0.0, *fam.lower])
    hi = np.array([60.0, 40.0, 3.0, *fam.upper])
    a = lo + rng.random((n, 8)) * (hi - lo)
    b = a + rng.random((n, 8)) * (hi - lo) * 0.2
    b = np.minimum(b, hi)
    d = np.exp(2j * np.pi * rng.random(n))
    ctx = o.prepare(a, b)
    lb, _, _, _ = o.bound(d, ctx, np.arange(n))
    z = a[:, None, :] + rng.random((n, 400, 8)) * (b - a)[:, None, :]
    img = fam.image(z[..., 0].ravel(), z[..., 1:].reshape(-1, 7)).reshape(n, 400)
    f = (np.conj(d)[:, None] * img).real.min(axis=1)
    assert np.all(lb <= f + 1e-9 * (1 + np.abs(f)))


def test_phase_minimum_is_exact():
    # the delayed gain part's minimum against a dense scan of the phase and the corners
    rng = np.random.default_rng(5)
    for _ in range(50):
        d = np.exp(2j * np.pi * rng.random())
        kl, kh = np.sort(rng.random(2) * 5)
        ul, uh = np.sort(rng.random(2) * 5)
        c, r = rng.random() * 6, rng.random() * 2
        m, *_ = delayed_gain_minimum(d, kl, kh, ul, uh, c, r, 1.0, 2.0)
        th = np.linspace(c - r, c + r, 4001)
        vals = [b * (np.conj(d) * np.exp(-1j * th) * (k + 1j * u)).real
                for k in (kl, kh) for u in (ul, uh) for b in (1.0, 2.0)]
        assert m == pytest.approx(np.min(vals), abs=1e-5)


def test_cells_certified_and_rechecked_in_balls_forged_directions_fail():
    o = YawDelayOracle(fam_of(0.02))
    ok, cert = certify_cells(o, [[1.0, 1.2, 0.4, 0.45], [2.0, 2.2, 1.0, 1.05]])
    assert ok.all()
    assert verify_cells(o, cert, rigorous=True).all()
    bad = dataclasses.replace(cert, direction=-cert.direction)
    assert not verify_cells(o, bad, rigorous=True).any()
    assert not verify_cells(o, bad).any()


def test_zero_delay_cells_agree_with_the_undelayed_oracle():
    rng = np.random.default_rng(1)
    k = rng.random((40, 2)) * [30.0, 2.8]
    cells = np.c_[k[:, 0], k[:, 0] + 0.5, k[:, 1], k[:, 1] + 0.05]
    ok_d, _ = certify_cells(YawDelayOracle(fam_of(0.0)), cells)
    ok_u, _ = certify_cells(YawOracle(YawFamily(*BOX)), cells)
    assert ok_d.sum() > 5 and np.array_equal(ok_d, ok_u)


def test_zero_delay_region_equals_the_undelayed_region(other_regions, other_undelayed):
    undelayed = other_undelayed
    r0 = other_regions[0.0]
    assert r0.certified.area == pytest.approx(undelayed.certified.area, rel=2e-3)
    assert r0.sampled_area == pytest.approx(undelayed.sampled.area, rel=2e-3)


def test_delayed_region_close_to_the_sampled_one_and_never_outside(other_regions):
    r = other_regions[0.02]
    assert r.conservatism >= 0.9
    assert r.certified.geometry.difference(r.delayed_sampled).area <= 1e-9
    assert r.verify(rigorous=False)


def test_delayed_region_sound_against_collocation_and_argument_principle(other_regions):
    # points drawn in certified cells, members at the box's vertices, largest delay
    r = other_regions[0.02]
    cells = r.certified.cells
    rng = np.random.default_rng(0)
    w = (cells[:, 1] - cells[:, 0]) * (cells[:, 3] - cells[:, 2])
    i = rng.choice(cells.shape[0], size=60, p=w / w.sum())
    u = rng.random((60, 2))
    pts = np.c_[cells[i, 0] + u[:, 0] * (cells[i, 1] - cells[i, 0]),
                cells[i, 2] + u[:, 1] * (cells[i, 3] - cells[i, 2])]
    fam = fam_of(0.02)
    verts = np.array(list(itertools.product(*fam.box)))
    for q in verts[::3]:
        co, de = fam.term_coefficients(np.broadcast_to(q, (60, 5)), pts)
        assert (unstable_root_count(co, de) == 0).all()
    co, de = fam.term_coefficients(np.broadcast_to(verts[-1], (60, 5)), pts)
    assert max(spectral_abscissa(c, d, nodes=24) for c, d in zip(co[::6], de[::6],
                                                                 strict=True)) < 0


def test_sampled_delayed_region_matches_a_raster_by_the_argument_principle(other_regions):
    r = other_regions[0.02]
    fam = fam_of(0.02)
    rng = np.random.default_rng(2)
    pts = rng.random((150, 2)) * [OTHER.kp_range[1], OTHER.kd_range[1]]
    inside = shapely.contains_xy(r.delayed_sampled, pts[:, 0], pts[:, 1])
    q = np.array([m for m in itertools.product(*fam.box)])
    stable = np.ones(len(pts), bool)
    for m in q:
        co, de = fam.term_coefficients(np.broadcast_to(m, (len(pts), 5)), pts)
        stable &= unstable_root_count(co, de) == 0
    # the sampled region is the region of (more) sampled members: inside => raster-stable
    assert np.all(stable[inside]) and inside.sum() > 20


def test_regions_shrink_as_the_delay_grows(other_regions):
    a = [other_regions[T] for T in (0.0, 0.02, 0.04)]
    assert a[0].sampled_area > a[1].sampled_area > a[2].sampled_area
    assert a[0].certified.area > a[1].certified.area > a[2].certified.area
    # a region proven for [0, 0.04] s covers the claim [0, 0.02] s, not the other way round
    sc02 = dataclasses.replace(OTHER, loop_delay=(0.0, 0.02))
    sc04 = dataclasses.replace(OTHER, loop_delay=(0.0, 0.04))
    assert dataclasses.replace(a[2], scenario=sc02).verify()
    assert not dataclasses.replace(a[1], scenario=sc04).verify()
    # and an undelayed claim is not the delayed family's
    assert not dataclasses.replace(a[1], scenario=OTHER).verify()


def test_tampered_region_certificate_fails(other_regions):
    r = other_regions[0.02]
    cert = r.certified.certificates
    bad = dataclasses.replace(cert, direction=-cert.direction)
    forged = dataclasses.replace(r, certified=dataclasses.replace(r.certified,
                                                                  certificates=bad))
    assert not forged.verify()


def test_oracle_refuses_what_it_cannot_prove():
    with pytest.raises(RegionError, match="start at 0") as exc:
        YawDelayOracle(yaw_delay_family(*BOX, (0.01, 0.02)))
    assert "\n" not in str(exc.value)
    other = DelayFamily(["1", "1", "0"], delayed=[{"delay": "T", "p0": ["1"]}],
                        params={"T": (0, 1)})
    with pytest.raises(RegionError, match="delayed yaw family"):
        YawDelayOracle(other)
    # same names, another principal term: refused (its actuator bounds would be wrong)
    data = fam_of(0.02).to_dict()
    data["p0"] = ["tau1*tau2**2", "tau2**2", "tau1 + 2*zeta*tau2", "1", "0", "0"]
    with pytest.raises(RegionError, match="terms differ"):
        YawDelayOracle(DelayFamily.from_dict(data))
    o = YawDelayOracle(fam_of(0.02))
    vlo = np.array([[1.0, 0.4, *fam_of(0.02).lower]])
    vhi = np.array([[1.2, 0.45, *fam_of(0.02).upper]])
    assert o.member_ok(vlo, vhi).all()
    vlo[0, 6] = 0.001          # a cell box whose delays leave 0: no stable member there
    assert not o.member_ok(vlo, vhi).any()
    # a forged per-cell box whose delay interval starts above 0 is refused by verify
    ok, cert = certify_cells(o, [[1.0, 1.2, 0.4, 0.45]])
    boxes = np.stack([fam_of(0.02).lower, fam_of(0.02).upper], axis=1)[None].copy()
    boxes[0, 4, 0] = 0.001
    assert not verify_cells(o, dataclasses.replace(cert, boxes=boxes)).any()


@pytest.mark.parametrize("bad", [(-0.01, 0.02), (0.0, 1e9), (0.03, 0.02)])
def test_hostile_loop_delay_one_line_error(bad):
    with pytest.raises(ScenarioError) as exc:
        dataclasses.replace(OTHER, loop_delay=bad)
    assert "loop_delay" in str(exc.value) and "\n" not in str(exc.value)


def test_certified_delay_margin_on_another_vehicle_below_the_sampled_one():
    from robustyaw.design.margins import box_margins, certified_delay

    d = certified_delay(OTHER, 2.0, 0.5)
    sampled, member = box_margins(OTHER, 2.0, 0.5).worst("delay")
    assert d["verified"] and 0.97 * sampled < d["certified_s"] <= sampled
    # brute force just beyond the sampled margin: the worst member is unstable
    fam = yaw_delay_family(OTHER.tau1, OTHER.tau2, OTHER.zeta, OTHER.b_range, (0, 1.0))
    w = {**member, "b": -member["a"], "T": 1.02 * sampled}
    co, de = fam.term_coefficients({k: w[k] for k in fam.names}, [2.0, 0.5])
    assert spectral_abscissa(co[0], de[0], nodes=40) > 0


def test_robust_region_of_the_delayed_yaw_family_uses_its_oracle():
    from robustyaw.region.certified import RefinementBudget
    from robustyaw.region.robust import robust_region, robust_stability

    fam = fam_of(0.02)
    r = robust_region(fam, ((0.0, 10.0), (0.0, 1.5)),
                      budget=RefinementBudget(grid=(6, 6), max_depth=2))
    assert r.certified.oracle.name == "yaw-delay-exact" and r.certified.area > 0
    assert r.certified.geometry.difference(r.sampled_geometry).area <= 1e-9
    assert r.conservatism > 0.75          # two refinements only
    assert robust_stability(fam, (1.0, 0.4)).verdict.name == "CERTIFIED_STABLE"


@pytest.mark.slow
def test_paper_box_with_a_20_ms_loop_delay(paper_region):
    """The paper's box with loop_delay = [0, 0.02] s at the default resolution: >= 90 %
    of the sampled delayed region certified, never outside it, smaller than the
    undelayed region, and re-checked against the delayed claim."""
    sc = dataclasses.replace(Scenario.paper(), loop_delay=(0.0, 0.02))
    r = robust_gain_region(sc)
    assert r.conservatism >= 0.9
    assert r.certified.geometry.difference(r.delayed_sampled).area <= 1e-9
    assert r.certified.area < paper_region.certified.area
    assert r.sampled_area < paper_region.sampled.area
    assert r.verify()


def test_report_region_data_names_the_delay(other_regions, other_undelayed):
    from robustyaw.study.results import region_data

    r = other_regions[0.02]
    d = region_data(r, None, r.scenario, False)
    assert d["loop_delay_s"] == [0.0, 0.02]
    assert d["certified_fraction"] == pytest.approx(r.conservatism)
    assert d["sampled_delayed_area_s"] == pytest.approx(r.delayed_sampled.area)
    area = sum(shapely.Polygon(p).area for p in d["sampled_delayed_polygons"])
    assert area >= r.delayed_sampled.area * 0.999
    und = region_data(other_undelayed, None, OTHER, False)
    assert und["loop_delay_s"] is None and und["sampled_delayed_polygons"] is None

"""Soundness of the certified engine (robustyaw.region.engine): each test targets one way
an unsound change could let a certificate pass (mutation testing kills them here).

Families are chosen so that the answer is known independently: Routh on explicit
polynomials, explicit roots on the imaginary axis, and the exact covering arithmetic of
split codes.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from engine_cases import codes_certificate
from hypothesis import given, settings
from hypothesis import strategies as st

import robustyaw.region.engine as E
from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import Verdict
from robustyaw.errors import RegionError
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily
from robustyaw.region.oracles import GUARD, BernsteinOracle, frequency_cutoff_from_bounds
from robustyaw.region.robust import robust_stability
from robustyaw.region.yaw_oracle import YawOracle

YAW = YawFamily((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), (1.003, 2.791))


def _cert(oracle, cells):
    ok, cert = E.certify_cells(oracle, np.asarray(cells, float))
    assert ok.all()
    return cert


def test_a_wholly_unstable_family_is_never_certified(monkeypatch):
    """(s - 2)(s - 3) + small terms: zero exclusion holds on the whole axis (no imaginary
    roots) yet every member has Re s >= 1.9. Only the stable-member check stops it."""
    fam = ParametricFamily(["1", "-5 + q", "6"], params={"q": (0.0, 0.1)})
    assert not hurwitz_stable(fam.coefficients([[0.05]]))[0]
    assert robust_stability(fam, n_random=50).verdict is Verdict.UNSTABLE_MEMBER
    # with the stable-member check switched off the search would prove zero exclusion...
    monkeypatch.setattr(E, "_centre_ok", lambda f, lo, hi: np.ones(lo.shape[0], bool))
    ok, cert = E.certify_cells(BernsteinOracle(fam), [[0.0, 0.0, 0.0, 0.0]])
    assert ok[0]
    monkeypatch.undo()
    # ... and the re-check rejects that certificate, in floats and in exact arithmetic
    assert not E.verify_cells(BernsteinOracle(fam), cert)[0]
    assert not E.verify_cells(BernsteinOracle(fam), cert, rigorous=True)[0]


def test_a_member_on_the_imaginary_axis_is_never_certified():
    """s^2 + q s + 1 with q in [0, 1]: q = 0 has roots +-j (p(j1) = 0 exactly), so no
    positive margin exists there; a guard that lets a zero margin pass would certify."""
    fam = ParametricFamily(["1", "q", "1"], params={"q": (0.0, 1.0)})
    res = robust_stability(fam, n_random=50)
    assert res.verdict is not Verdict.CERTIFIED_STABLE
    assert robust_stability(fam.with_box({"q": (0.01, 1.0)})).verdict is \
        Verdict.CERTIFIED_STABLE
    assert GUARD > 0


def test_verify_rejects_a_zero_margin_box():
    """A stored direction whose bound is exactly 0 on one box must fail the re-check."""
    fam = ParametricFamily(["1", "q", "1"], params={"q": (0.01, 1.0)})
    orc = BernsteinOracle(fam)
    cert = _cert(orc, [[0, 0, 0, 0]])
    assert E.verify_cells(orc, cert)[0] and E.verify_cells(orc, cert, rigorous=True)[0]
    wider = ParametricFamily(["1", "q", "1"], params={"q": (0.0, 1.0)})
    assert not E.verify_cells(BernsteinOracle(wider), cert)[0]
    assert not E.verify_cells(BernsteinOracle(wider), cert, rigorous=True)[0]


@pytest.mark.parametrize("codes, complete", [
    (((0,), (1,)), True),                       # w halves
    (((0,), (2, 0), (2, 1)), False),             # second half split before being made
    (((0,), (1, 6), (1, 7)), True),              # second half split along dim 3
    (((0,), (7,)), False),                       # halves of different dimensions
    (((0,), (0,), (1,)), False),                 # a duplicated box
    (((0,), (0, 6), (1,)), False),               # a box and one of its own halves
    (((0,),), False),                            # half the box missing
    (((0, 6), (0, 7), (1, 0), (1, 1)), True),
    (((0, 6), (0, 9), (1,)), False),             # siblings split different dimensions
])
def test_cover_is_complete_exactly_when_the_codes_tile_the_box(codes, complete):
    cert = codes_certificate(*codes)
    assert bool(E.cover_is_complete(cert)[0]) is complete


def test_cover_check_matches_a_volume_computation():
    """Replay random split trees: complete trees pass; removing or duplicating a leaf fails
    (checked against the summed volume of the replayed boxes)."""
    rng = np.random.default_rng(0)
    for _ in range(30):
        leaves = [()]
        for _ in range(rng.integers(1, 12)):
            i = rng.integers(len(leaves))
            d = int(rng.integers(0, 4))
            leaf = leaves.pop(i)
            leaves += [leaf + (2 * d,), leaf + (2 * d + 1,)]
        cert = codes_certificate(*leaves)
        assert E.cover_is_complete(cert)[0]
        vlo, vhi = np.zeros((1, 3)), np.ones((1, 3))
        zlo, zhi = E.replay_boxes(vlo, vhi, np.ones(1), cert.cell, cert.code, cert.length)
        assert np.prod(zhi - zlo, axis=1).sum() == pytest.approx(1.0)
        drop = codes_certificate(*leaves[1:]) if len(leaves) > 1 else None
        if drop is not None:
            assert not E.cover_is_complete(drop)[0]
        dup = codes_certificate(*(leaves + [leaves[0]]))
        assert not E.cover_is_complete(dup)[0]


def test_tampered_certificates_are_rejected_in_floats_and_balls():
    orc = YawOracle(YAW)
    cert = _cert(orc, [[1.3, 1.36, 0.19, 0.21], [0.2, 0.3, 0.8, 0.85]])
    assert E.verify_cells(orc, cert).all() and E.verify_cells(orc, cert, rigorous=True).all()
    # a cut-off below the one recomputed leaves high frequencies unproven
    low = dataclasses.replace(cert, cutoff=cert.cutoff * 0.3)
    assert not E.verify_cells(orc, low).any()
    assert not E.verify_cells(orc, low, rigorous=True).any()
    # rotated directions
    rot = dataclasses.replace(cert, direction=cert.direction * np.exp(2.5j))
    assert not E.verify_cells(orc, rot).all()
    assert not E.verify_cells(orc, rot, rigorous=True).all()
    # a wider parameter box than the one certified (b up to 3.5)
    wide = YawOracle(YAW.with_box({"b": (1.003, 3.5), "zeta": (0.02, 0.4)}))
    assert not E.verify_cells(wide, cert).all()
    assert not E.verify_cells(wide, cert, rigorous=True).all()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_cutoff_exceeds_every_imaginary_axis_crossing(seed):
    """For random coefficient boxes: beyond the cut-off, the even part or the odd part of
    every sampled member has no positive real root (explicit roots)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    c = rng.uniform(-3, 3, n + 1)
    c[-1] = rng.uniform(0.5, 3)                      # leading (ascending order: last)
    w = rng.uniform(0, 0.5, n + 1) * np.abs(c)
    clo, chi = (c - w)[None], (c + w)[None]
    W = frequency_cutoff_from_bounds(clo, chi)[0]
    if not np.isfinite(W):
        return
    for _ in range(40):
        m = clo[0] + rng.random(n + 1) * (chi[0] - clo[0])
        even = np.zeros(n + 1)
        odd = np.zeros(n + 1)
        for j in range(n + 1):
            s = (-1) ** (j // 2)
            (even if j % 2 == 0 else odd)[j] = s * m[j]
        def pos_roots(a):
            a = np.trim_zeros(a[::-1], "f")
            if a.size <= 1:
                return np.zeros(0)
            r = np.roots(a)
            return np.abs(r[(np.abs(r.imag) < 1e-9) & (r.real > 0)].real)
        re = pos_roots(even)
        im = pos_roots(odd)
        beyond = (re.size and re.max() > W * (1 + 1e-9)) and (im.size and im.max() > W * (1 + 1e-9))
        assert not beyond


def test_yaw_cutoff_against_explicit_roots():
    """The yaw oracle's cut-off: at and beyond it, even or odd part has no root."""
    orc = YawOracle(YAW)
    vlo, vhi = E.full_boxes(YAW, np.array([[1.0, 2.0, 0.1, 0.3]]))
    z0lo = np.concatenate([np.zeros((1, 1)), vlo], 1)
    z0hi = np.concatenate([np.zeros((1, 1)), vhi], 1)
    W = orc.cutoff(z0lo, z0hi)[0]
    rng = np.random.default_rng(1)
    for _ in range(200):
        z = vlo[0] + rng.random(6) * (vhi[0] - vlo[0])
        c = YAW.evaluate_tensor(z[None])[0]            # ascending
        even = np.array([c[4], 0, -c[2], 0, c[0]])      # q4 w^4 - w^2 + q0
        odd = np.array([c[5], 0, -c[3], 0, c[1]])       # q5 w^4 - q3 w^2 + q1
        r_e, r_o = np.roots(even), np.roots(odd)
        re = np.abs(r_e[np.abs(r_e.imag) < 1e-9].real)
        ro = np.abs(r_o[np.abs(r_o.imag) < 1e-9].real)
        assert min(re.max(initial=0), ro.max(initial=0)) <= W


def test_engine_settings_and_bad_codes_are_errors():
    with pytest.raises(RegionError, match="`max_boxes_per_cell`"):
        E.EngineSettings(max_boxes_per_cell=0)
    cert = codes_certificate((0,), (1,))
    bad = dataclasses.replace(cert, code=np.full_like(cert.code, 255))
    with pytest.raises(RegionError, match="dimension"):
        E.verify_cells(YawOracle(YAW), bad)


def test_work_budget_stop_is_stated_and_reproducible():
    """A small work budget (boxes evaluated) stops the refinement; the result says so,
    never spends more than the budget, and two runs certify the same cells."""
    from robustyaw.model.scenario import Scenario
    from robustyaw.region.gain_region import RegionResolution, robust_gain_region

    res = RegionResolution(n_actuator=2, n_times=3, max_boxes=6000, recheck="none")
    g1, g2 = (robust_gain_region(Scenario.paper(), resolution=res) for _ in range(2))
    c = g1.certified
    assert c.tightness.name == "WORK_BUDGET"
    assert "work budget" in c.summary()
    assert c.details["boxes_evaluated"] <= 6000 and c.undecided_share > 0.05
    assert np.array_equal(c.cells, g2.certified.cells)
    assert np.array_equal(c.certificates.code, g2.certified.certificates.code)


def test_engine_work_budget_fails_only_undecided_cells():
    """certify_cells under a box budget: within it, and what passes is a subset of what
    the unlimited call certifies (the rest is counted, not hidden)."""
    orc = YawOracle(YAW)
    cells = np.array([[kp, kp + 0.2, kd, kd + 0.05] for kp in (0.5, 1.0, 1.5, 2.0)
                      for kd in (0.1, 0.2, 0.3)])
    full, cf = E.certify_cells(orc, cells)
    part, cp = E.certify_cells(orc, cells, max_boxes=cf.stats["boxes_evaluated"] // 3)
    assert cp.stats["boxes_evaluated"] <= cf.stats["boxes_evaluated"] // 3
    assert cp.stats["out_of_budget"] > 0 and part.sum() < full.sum()
    assert np.all(full[part])
    assert E.verify_cells(orc, cp).all()
    with pytest.raises(RegionError, match="`max_boxes`"):
        E.certify_cells(orc, cells, max_boxes=-1)


def test_time_limit_is_an_opt_in_stated_as_machine_dependent():
    from robustyaw.model.scenario import Scenario
    from robustyaw.region.certified import RefinementBudget
    from robustyaw.region.gain_region import RegionResolution, robust_gain_region

    g = robust_gain_region(Scenario.paper(), resolution=RegionResolution(
        n_actuator=2, n_times=3, time_limit=1e-3))
    assert g.certified.tightness.name == "TIME_LIMIT"
    assert "stopped by time: machine-dependent" in g.certified.summary()
    assert g.certified.undecided_share > 0.5
    assert RefinementBudget().time_limit is None
    for bad in ({"max_boxes": 0}, {"max_boxes": 2.5}, {"time_limit": -1.0},
                {"time_limit": float("inf")}):
        with pytest.raises(RegionError, match="`max_boxes`|`time_limit`"):
            RefinementBudget(**bad)

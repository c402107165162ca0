"""Fast, exact tests of the claim checks (targets of the ``claims`` mutation profile).

No LMI is solved here: the certificates are read from ``tests/data/
claims_certificates.json`` (a genuine gain cell of the paper's box, a quadratic cell
and a finite-burn certificate of a small box, made by ``certify_cell`` and
``finite_burn_certificate`` and stored as plain JSON), and every forgery is one field
changed. Each check is tested at its boundary (equality passes, one ulp outside fails)
and on NaN, so that a weakened comparison is caught.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from robustyaw.analyses.certificate import LmiClaim, LyapunovCertificate, SolverStatus
from robustyaw.analyses.claims import at_least, covers, covers_box, interval_ok, positive
from robustyaw.errors import CertificateError, RegionError
from robustyaw.family.yaw import YawFamily
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import CertifiedRegion, Tightness, family_covers
from robustyaw.region.engine import certify_cells
from robustyaw.region.window import cells_disjoint, cells_well_formed
from robustyaw.region.yaw_oracle import YawOracle
from robustyaw.timevarying.cell_region import RegionSettings, TimeVaryingRegion
from robustyaw.timevarying.claim import BurnClaim
from robustyaw.timevarying.finite_burn import FiniteBurnCertificate
from robustyaw.timevarying.gain_cell import CellCertificate

DATA = json.loads((Path(__file__).parent / "data" / "claims_certificates.json").read_text())
PAPER = Scenario.paper()
SMALL = Scenario.from_dict(DATA["small_scenario"])
UP = math.nextafter


def cell() -> CellCertificate:
    return CellCertificate.from_dict(DATA["paper_cell"])


def quad() -> CellCertificate:
    return CellCertificate.from_dict(DATA["small_quadratic_cell"])


def burn() -> FiniteBurnCertificate:
    return FiniteBurnCertificate.from_dict(DATA["small_finite_burn"])


# ---------------------------------------------------------------- analyses/claims.py
def test_covers_boundaries_and_values():
    c = covers("x", (1.0, 2.0), (1.0, 2.0))
    assert c.passed and c.value == 0.0 and c.bound == 0.0
    assert covers("x", (0.0, 3.0), (1.0, 2.0)).value == -1.0
    assert not covers("x", (1.0, 2.0), (UP(1.0, 0), 2.0)).passed
    assert not covers("x", (UP(1.0, 2), 2.0), (1.0, 2.0)).passed
    assert not covers("x", (1.0, UP(2.0, 0)), (1.0, 2.0)).passed
    bad = covers("x", (1.0, 1.5), (1.0, 2.0))
    assert bad.value == 0.5 and not bad.passed
    for have, want in (((float("nan"), 2.0), (1.0, 2.0)), ((1.0, 2.0), (1.0, float("nan"))),
                       ((0.0, 3.0), (2.0, 1.0)), ((0.0, 3.0), (1.5, 1.0)),
                       ((0.0, float("inf")), (1.0, 2.0)), ("ab", (1.0, 2.0)), (None, (1, 2))):
        chk = covers("x", have, want)
        assert not chk.passed and chk.value == math.inf, (have, want)
    inverted = covers("x", (2.0, 1.0), (1.5, 1.5))
    assert not inverted.passed and inverted.value == 0.5
    assert "x: certified" in c.name and "claimed" in c.name


def test_covers_box_and_helpers():
    good = covers_box("b", [(0, 2), (0, 2)], [(0, 1), (1, 2)], ["p", "q"])
    assert [c.passed for c in good] == [True, True] and good[1].name.startswith("q:")
    assert [c.passed for c in covers_box("b", [(0, 2), (0, 1)], [(0, 1), (1, 2)])] == \
        [True, False]
    assert covers_box("b", [(0, 2), (0, 1)], [(0, 1), (1, 2)])[1].name.startswith("b[1]")
    short = covers_box("b", [(0, 2)], [(0, 1), (1, 2)])
    assert len(short) == 1 and not short[0].passed and short[0].value == math.inf
    assert interval_ok((1, 1)) and not interval_ok((2, 1)) and not interval_ok((0, math.nan))
    assert not interval_ok((0, math.inf)) and not interval_ok((1,)) and not interval_ok(None)
    assert at_least("r", 2.0, 2.0).passed and at_least("r", 2.0, 2.0).value == 0.0
    assert at_least("r", 3.0, 2.0).value == -1.0
    low = at_least("r", UP(2.0, 0), 2.0)
    assert not low.passed and low.value > 0
    for have, want in ((math.nan, 1.0), (1.0, math.nan), (math.inf, 1.0), (-math.inf, 1.0)):
        assert not at_least("r", have, want).passed
        assert at_least("r", have, want).value == math.inf
    assert positive("e", 1e-300).passed and positive("e", 2.0).value == -2.0
    for x in (0.0, -0.0, -1e-12, math.nan, math.inf):
        assert not positive("e", x).passed and positive("e", x).value == math.inf


# ---------------------------------------------------------------- timevarying/claim.py
def test_burn_claim_validation_and_checks():
    claim = BurnClaim.from_scenario(PAPER)
    assert claim.box == PAPER.actuator_box and claim.a_range == PAPER.a_range
    assert claim.a_rate == PAPER.a_rate_bound and claim.kp is None
    for bad in ({"box": PAPER.actuator_box[:2]}, {"box": ((0.0, 1.0),) * 3},
                {"box": ((2.0, 1.0),) * 3}, {"a_range": (1.0, 0.0)},
                {"a_rate": -1.0}, {"a_rate": math.nan}, {"a_rate": math.inf},
                {"kp": (2.0, 1.0)}, {"kd": (0.0, math.nan)}):
        kw = {"box": claim.box, "a_range": claim.a_range, "a_rate": claim.a_rate, **bad}
        with pytest.raises(CertificateError):
            BurnClaim(**kw)
    assert BurnClaim(claim.box, claim.a_range, 0.0).a_rate == 0.0
    own = dict(box=claim.box, a_range=claim.a_range, a_rate=claim.a_rate)
    assert all(c.passed for c in claim.checks(**own))
    assert len(claim.checks(**own)) == 5
    assert len(claim.checks(**own, any_rate=True)) == 4
    assert all(c.passed for c in claim.checks(**dict(own, a_rate=0.0), any_rate=True))
    assert not claim.checks(**dict(own, a_rate=0.0))[-1].passed
    cell_claim = claim.for_cell((1, 2), (3, 4))
    assert cell_claim.kp == (1.0, 2.0) and cell_claim.kd == (3.0, 4.0)
    got = cell_claim.checks(**own, kp=(1, 2), kd=(3, 4))
    assert len(got) == 7 and all(c.passed for c in got)
    assert not cell_claim.checks(**own, kp=(1, 2), kd=(3, 3.5))[-1].passed
    assert not cell_claim.checks(**own, kp=(1.5, 2), kd=(3, 4))[-2].passed
    assert not cell_claim.checks(**own)[-1].passed          # no gain cell given
    assert all(c.passed for c in claim.covered_by(claim))
    wider = BurnClaim(claim.box, (claim.a_range[0] - 1, claim.a_range[1]), claim.a_rate + 1)
    assert all(c.passed for c in claim.covered_by(wider))
    assert not all(c.passed for c in wider.covered_by(claim))
    assert claim.to_dict()["a_rate"] == claim.a_rate and claim.to_dict()["kp"] is None
    assert cell_claim.to_dict()["kd"] == [3.0, 4.0]


# ---------------------------------------------------------------- gain_cell.py
def test_stored_cell_certificate_passes_its_claim_in_floats_and_balls():
    c = cell()
    claim = BurnClaim.from_scenario(PAPER).for_cell(c.kp, c.kd)
    assert c.verify(claim) and c.verify(claim, rigorous=True)
    assert c.verify(claim, rigorous=True).rigorous and not c.verify(claim).rigorous
    assert c.verify() and c.claim.kp == c.kp and c.claim.a_range == tuple(c.a_nodes[[0, -1]])
    with pytest.raises(CertificateError, match="BurnClaim"):
        c.verify(claim.to_dict())


@pytest.mark.parametrize("field, value", [
    ("eps", 0.0), ("eps", -1e-6), ("eps", math.nan), ("a_rate", -1.0), ("a_rate", math.nan),
    ("a_rate", math.inf), ("kp", (math.nan, 2.2)), ("kd", (0.9, math.inf)),
    ("box", ((0.001, 0.01), (0.01, 0.03))), ("box", ((0.0, 0.01), (0.01, 0.03), (0.1, 0.4))),
    ("box", ((0.001, math.nan), (0.01, 0.03), (0.1, 0.4)))])
def test_cell_own_checks_fail_on_each_malformed_field(field, value):
    forged = dataclasses.replace(cell(), **{field: value})
    assert not forged.verify()
    assert not forged.verify(rigorous=True)
    assert "does not cover" in forged.verify().reason
    # with a claim the own checks still hold (a claim adds checks, never replaces them):
    # the claim of the genuine cell, which the forgery covers in box, range and rate
    claim = cell().claim
    for rigorous in (False, True):
        rep = forged.verify(claim, rigorous=rigorous)
        assert not rep and rep.rigorous is rigorous and "does not cover" in rep.reason
        assert rep.failed and all(c.name in {x.name for x in rep.checks} for c in rep.failed)


@pytest.mark.parametrize("change", ["box0", "box1", "box2", "a_lo", "a_hi", "rate", "kp", "kd"])
def test_cell_fails_a_claim_one_ulp_beyond_it(change):
    c = cell()
    box = [list(b) for b in PAPER.actuator_box]
    a_lo, a_hi = (float(c.a_nodes[0]), float(c.a_nodes[-1]))
    rate, kp, kd = c.a_rate, list(c.kp), list(c.kd)
    if change.startswith("box"):
        i = int(change[-1])
        box[i][1] = UP(box[i][1], math.inf)
    a_lo = UP(a_lo, -math.inf) if change == "a_lo" else a_lo
    a_hi = UP(a_hi, math.inf) if change == "a_hi" else a_hi
    rate = UP(rate, math.inf) if change == "rate" else rate
    kp[0] = UP(kp[0], -math.inf) if change == "kp" else kp[0]
    kd[1] = UP(kd[1], math.inf) if change == "kd" else kd[1]
    claim = BurnClaim(tuple(map(tuple, box)), (a_lo, a_hi), rate, tuple(kp), tuple(kd))
    rep = c.verify(claim)
    assert not rep and not c.verify(claim, rigorous=True)
    exact = BurnClaim(PAPER.actuator_box, (float(c.a_nodes[0]), float(c.a_nodes[-1])),
                      c.a_rate, c.kp, c.kd)
    assert c.verify(exact)


def test_quadratic_cell_needs_no_rate_but_the_rest_of_the_claim():
    q = quad()
    claim = BurnClaim.from_scenario(SMALL)
    fast = BurnClaim(claim.box, claim.a_range, 1e9).for_cell(q.kp, q.kd)
    assert q.verify(fast)                          # one P: any rate of a
    assert q.verify(fast, rigorous=True)
    sub = BurnClaim(((0.001, 0.0025),) + claim.box[1:], claim.a_range, 0.0)
    assert not q.verify(sub.for_cell(q.kp, q.kd))


# ---------------------------------------------------------------- cell_region.py
def _region(certs, sc, **kw):
    base = dict(a_range=sc.a_range, a_rate=sc.a_rate_bound, box=sc.actuator_box)
    base.update(kw)
    return TimeVaryingRegion(tuple(certs), np.zeros((0, 4)), np.zeros((0, 4)), None,
                             RegionSettings(), sc.name, base["a_range"], base["a_rate"],
                             base["box"])


def test_region_verify_all_ties_cells_to_the_region_and_scenario():
    c = cell()
    reg = _region([c], PAPER)
    rep = reg.verify_all()
    assert rep and not rep.rigorous and reg.verify_all(rigorous=True).rigorous
    assert reg.verify_all(scenario=PAPER)
    assert reg.verify_all(scenario=SMALL)            # SMALL's claim lies inside the paper's
    wide = dataclasses.replace(PAPER, zeta=(0.05, 0.4))
    assert not reg.verify_all(scenario=wide)         # a wider box is not covered
    assert not _region([], PAPER).verify_all()
    assert not _region([c], PAPER, a_rate=UP(c.a_rate, math.inf)).verify_all()
    assert not _region([c], PAPER, a_range=(UP(c.a_nodes[0], -math.inf),
                                            c.a_nodes[-1])).verify_all()
    box = list(PAPER.actuator_box)
    box[2] = (box[2][0], UP(box[2][1], math.inf))
    assert not _region([c], PAPER, box=tuple(box)).verify_all()
    bad = _region([c], PAPER, a_rate=-1.0)
    assert not bad.verify_all() and "malformed" in bad.verify_all().reason
    lower = dataclasses.replace(reg, a_rate=0.0)
    assert lower.verify_all() and not lower.verify_all(scenario=PAPER)
    with pytest.raises(RegionError, match="Scenario"):
        reg.verify_all(scenario=PAPER.to_dict())
    assert reg.claim == BurnClaim(PAPER.actuator_box, PAPER.a_range, PAPER.a_rate_bound)


def test_region_checks_every_cell_not_only_the_first():
    c = cell()
    far = dataclasses.replace(c, kp=(c.kp[0] + 10, c.kp[1] + 10), eps=-1.0)
    assert not _region([c, far], PAPER).verify_all()
    assert not _region([far, c], PAPER).verify_all()
    overlap = dataclasses.replace(c, kp=(c.kp[0] + 0.1, c.kp[1] + 0.1))
    rep = _region([c, overlap], PAPER).verify_all()
    assert not rep and "disjoint" in rep.reason
    side = dataclasses.replace(c, kp=(c.kp[1], c.kp[1] + (c.kp[1] - c.kp[0])))
    two = _region([c, side], PAPER).verify_all(scenario=PAPER)   # shared edge: disjoint
    assert two.passed is (bool(side.verify()) and True)


# ---------------------------------------------------------------- window.py
def test_cells_disjoint_and_well_formed_exact():
    c = np.array([[0, 1, 0, 1], [1, 2, 0, 1], [0, 1, 1, 2], [1, 2, 1, 2]], float)
    assert cells_disjoint(c) == 0 and cells_disjoint(c, chunk=1) == 0
    assert cells_disjoint(np.vstack([c, c[:1]])) == 1
    assert cells_disjoint(np.vstack([c, [[0.5, 1.5, 0.5, 1.5]]]), chunk=2) == 4
    assert cells_disjoint(np.array([[0, 1, 0, 1], [UP(1.0, 0), 2, 0, 1]])) == 1
    assert cells_disjoint(np.zeros((0, 4))) == 0
    assert cells_well_formed(c).all()
    bad = np.array([[1, 0, 0, 1], [0, 1, 1, 0], [0, np.nan, 0, 1], [0, 1, -np.inf, 1],
                    [0, 0, 0, 0]], float)
    assert cells_well_formed(bad).tolist() == [False, False, False, False, True]


# ---------------------------------------------------------------- region/certified.py
@pytest.fixture(scope="module")
def frozen():
    fam = YawFamily.from_scenario(PAPER)
    oracle = YawOracle(fam)
    ok, good = certify_cells(oracle, [[1.3, 1.36, 0.19, 0.21], [1.36, 1.42, 0.19, 0.21]])
    assert ok.all()
    return fam, oracle, good


def _cr(oracle, certs):
    return CertifiedRegion(oracle, certs, None, Tightness.TARGET_MET, math.nan, {})


def test_certified_region_claim_checks_boxes_family_and_cells(frozen):
    fam, oracle, good = frozen
    reg = _cr(oracle, good)
    assert reg.verify() and reg.verify(family=fam) and reg.verify(0, family=fam)
    assert reg.verify_all().tolist() == [True, True]
    assert reg.verify_all(only=np.array([1])).tolist() == [True]
    box = np.stack([fam.lower, fam.upper], axis=1)
    full = np.broadcast_to(box, (2, *box.shape)).copy()
    assert _cr(oracle, dataclasses.replace(good, boxes=full)).verify(rigorous=True)
    for i in range(fam.n_params):
        for end, step in ((0, math.inf), (1, -math.inf)):
            sub = full.copy()
            sub[1, i, end] = UP(sub[1, i, end], step)
            r = _cr(oracle, dataclasses.replace(good, boxes=sub))
            assert r.verify_all().tolist() == [True, False], (i, end)
            assert not r.verify() and not r.verify(1) and not r.verify(0)
    wrong_shape = _cr(oracle, dataclasses.replace(good, boxes=full[:, :2]))
    assert wrong_shape.verify_all().tolist() == [False, False]
    lo, hi = fam.box[2]
    narrow = fam.with_box({"zeta": (lo, UP(hi, -math.inf))})
    assert not _cr(YawOracle(narrow), good).verify(family=fam)
    assert _cr(YawOracle(narrow), good).verify(family=narrow)
    wider = fam.with_box({"zeta": (lo, UP(hi, math.inf))})
    assert not reg.verify(family=wider)
    assert reg.verify(family=narrow)              # a proof for more covers less
    checks = reg.claim_checks()
    assert [c.passed for c in checks] == [True, True]
    assert len(reg.claim_checks(fam)) == 2 + 1 + fam.n_params


def test_family_covers_compares_polynomials_names_gains_and_box(frozen):
    fam, _, _ = frozen
    assert all(c.passed for c in family_covers(fam, fam))
    assert len(family_covers(fam, fam)) == 1 + fam.n_params
    assert not family_covers(None, fam)[0].passed
    other = YawFamily(fam.box[0], fam.box[1], fam.box[2], fam.box[3], name="renamed")
    assert all(c.passed for c in family_covers(fam, other))          # the name is no claim
    from robustyaw.family.parametric import ParametricFamily
    p = fam.to_dict()
    swapped = ParametricFamily(p["p0"], p["p2"], p["p1"], params=p["params"], gains=p["gains"])
    assert not family_covers(fam, swapped)[0].passed
    regained = ParametricFamily(p["p0"], p["p1"], p["p2"], params=p["params"],
                                gains=["K1", "K2"])
    assert not family_covers(fam, regained)[0].passed
    skip = family_covers(fam, fam.with_box({"tau1": (0.0001, 1.0)}), skip=("tau1",))
    assert all(c.passed for c in skip) and len(skip) == fam.n_params


def test_inverted_and_nan_cells(frozen):
    _, oracle, good = frozen
    for col in (0, 2):
        inv = good.cells.copy()
        inv[1, [col, col + 1]] = inv[1, [col + 1, col]]
        with pytest.raises(RegionError, match=r"cells\[1\]"):
            _cr(oracle, dataclasses.replace(good, cells=inv))
    reg = _cr(oracle, good)
    area = reg.area
    cells = good.cells.copy()
    cells[0, 3] = np.nan
    object.__setattr__(reg.certificates, "cells", cells)
    assert reg.area == pytest.approx(area / 2)
    assert reg.verify_all().tolist() == [False, True]
    assert not reg.verify() and not reg.verify(rigorous=True)


# ---------------------------------------------------------------- analyses/certificate.py
def _lyap(method="quadratic", **kw):
    A = (np.diag([-1.0, -2.0]), np.array([[-1.0, 0.5], [0.0, -3.0]]))
    base = dict(method=method, status=SolverStatus.OPTIMAL, matrices=A, P=(np.eye(2),),
                eps=1e-6)
    base.update(kw)
    return LyapunovCertificate(**base)


def test_lmi_claim_vertices_decay_and_cone():
    cert = _lyap()
    A = cert.matrices
    assert cert.verify(LmiClaim(A)) and cert.verify(LmiClaim(A[:1]))
    assert len(cert.verify(LmiClaim(A)).checks) == len(cert.verify().checks) + 3
    assert not cert.verify(LmiClaim((A[0] + 1e-12,)))
    assert not cert.verify(LmiClaim(()))
    assert not cert.verify(LmiClaim(A, decay=1e-9))
    assert cert.verify(LmiClaim(A, decay=-1.0))
    assert not cert.verify(LmiClaim(A, zeta_min=0.1))     # no cone proven
    scaled = _lyap(scaling=np.array([1.0, 2.0]),
                   matrices=tuple((m / np.array([1.0, 2.0])[:, None]) * np.array([1.0, 2.0])
                                  for m in A))
    assert scaled.claim_checks(LmiClaim(A))[1].passed
    assert not scaled.claim_checks(LmiClaim(scaled.matrices))[1].passed
    with pytest.raises(CertificateError, match="LmiClaim"):
        cert.verify({"matrices": A})
    with pytest.raises(CertificateError, match="rigorous"):
        cert.verify(True)
    forged = _lyap()
    object.__setattr__(forged, "eps", -1.0)
    assert not forged.verify() and not forged.verify(rigorous=False)
    assert "eps" in forged.verify().reason


def test_lmi_claim_pdlf_boxes():
    A0, A1 = np.diag([-2.0, -3.0]), np.diag([0.5, 0.25])
    cert = LyapunovCertificate("pdlf-multiconvex", SolverStatus.OPTIMAL, (A0, A1),
                               (np.eye(2), np.zeros((2, 2))), 1e-6,
                               param_box=((-1.0, 1.0),), rate_box=((-2.0, 2.0),))
    claim = LmiClaim((A0, A1), param_box=((-1.0, 1.0),), rate_box=((-2.0, 2.0),))
    assert cert.verify(claim)
    assert cert.verify(LmiClaim((A0, A1), ((-0.5, 0.5),), ((0.0, 0.0),)))
    assert not cert.verify(LmiClaim((A0, A1), ((-1.0, UP(1.0, 2)),), ((-2.0, 2.0),)))
    assert not cert.verify(LmiClaim((A0, A1), ((-1.0, 1.0),), ((UP(-2.0, -3), 2.0),)))
    assert not cert.verify(LmiClaim((A0, 2 * A1), ((-1.0, 1.0),), ((-2.0, 2.0),)))
    assert not cert.verify(LmiClaim((A0,), ((-1.0, 1.0),), ((-2.0, 2.0),)))


# ---------------------------------------------------------------- finite_burn.py
def test_stored_finite_burn_certificate_against_its_scenario():
    fb = burn()
    assert fb.verify(SMALL) and fb.verify(SMALL, rigorous=True)
    assert fb.verify(SMALL, rigorous=True).rigorous and fb.certified
    own = fb.claim_checks()
    assert len(own) == 5 and all(c.passed for c in own)
    assert len(fb.claim_checks(SMALL)) == 5 + 7 + 3
    with pytest.raises(CertificateError, match="Scenario"):
        fb.verify(SMALL.to_dict())
    with pytest.raises(CertificateError, match="rigorous"):
        fb.verify(True)


@pytest.mark.parametrize("forge", ["eps", "rate", "wmax", "lam", "mu", "x0", "window",
                                   "box", "a_range", "kp", "w_lower", "rate_lower"])
def test_finite_burn_forgeries(forge):
    fb = burn()
    r = dataclasses.replace
    forged = {
        "eps": lambda: r(fb, eps=0.0),
        "rate": lambda: r(fb, a_rate=-fb.a_rate),
        "wmax": lambda: r(fb, w_max=math.nan),
        "lam": lambda: r(fb, growth=r(fb.growth, lam=math.inf)),
        "mu": lambda: r(fb, peak=r(fb.peak, mu=-1e-300)),
        "x0": lambda: r(fb, x0=fb.x0 * (1 + 1e-15) + 1e-300),
        "window": lambda: r(fb, window=(fb.window[0], UP(fb.window[1], 0))),
        "box": lambda: r(fb, box=(fb.box[0], fb.box[1], (fb.box[2][0], UP(fb.box[2][1], 0)))),
        "a_range": lambda: r(fb, a_range=(UP(fb.a_range[0], 0), fb.a_range[1])),
        "kp": lambda: r(fb, kp=UP(fb.kp, 0)),
        "w_lower": lambda: r(fb, w_max=UP(fb.w_max, 0)),
        "rate_lower": lambda: r(fb, a_rate=UP(fb.a_rate, 0)),
    }[forge]()
    gains = (fb.kp, fb.kd)
    assert not forged.verify(SMALL, gains=gains)
    assert not forged.verify(SMALL, rigorous=True, gains=gains)


def test_finite_burn_ball_proof_rejects_a_stated_bound_below_the_proven_one():
    fb = burn()
    r = dataclasses.replace
    assert fb.verify(SMALL, gains=(fb.kp, fb.kd))
    assert not fb.verify(SMALL, gains=(fb.kp, UP(fb.kd, 0)))
    assert not fb.verify(SMALL, gains=(UP(fb.kp, 9), fb.kd))
    for kind in ("growth", "peak"):
        part = getattr(fb, kind)
        proven = [c for c in fb.verify(rigorous=True).checks
                  if c.name.startswith(kind) and "stated bound" in c.name][0]
        assert proven.passed and proven.value <= part.value
        shown = math.nextafter(proven.value, math.inf)     # >= the ball's upper end
        low = r(fb, **{kind: r(part, value=UP(UP(UP(shown, 0), 0), 0))})
        assert not low.verify(rigorous=True)
        # the float re-check alone may pass at one ulp: the proof in balls is the arbiter
        lower = r(fb, **{kind: r(part, value=part.value / (1 + 2e-9))})
        assert not lower.verify() and not lower.verify(rigorous=True)
    neg = r(fb, growth=r(fb.growth, Q0=-fb.growth.Q0))
    assert not neg.verify(rigorous=True)


def test_lyapunov_forgeries_fail_after_a_json_round_trip():
    cert = _lyap()
    data = cert.to_dict()
    with pytest.raises(CertificateError, match="eps"):
        LyapunovCertificate.from_dict(dict(data, eps=-1e12))
    with pytest.raises(CertificateError, match="eps"):
        LyapunovCertificate.from_dict(dict(data, eps=0.0))
    minus = LyapunovCertificate.from_json(json.dumps(dict(data, P=[(-np.eye(2)).tolist()])))
    assert not minus.verify() and not minus.verify(rigorous=False)
    back = LyapunovCertificate.from_json(cert.to_json())
    assert back.verify(LmiClaim(cert.matrices))
    assert not back.verify(LmiClaim(cert.matrices, decay=0.5))


def test_burn_claim_covered_by_compares_gain_cells_and_to_dict_is_exact():
    """Killers of mutation survivors: ``covered_by`` dropped the gain cells; ``to_dict``
    keys renamed."""
    base = BurnClaim.from_scenario(PAPER)
    inner = base.for_cell((1.0, 2.0), (0.5, 1.0))
    outer = base.for_cell((0.5, 2.5), (0.25, 1.5))
    assert all(c.passed for c in inner.covered_by(outer))
    assert len(inner.covered_by(outer)) == 7
    assert not all(c.passed for c in outer.covered_by(inner))
    kp_only = base.for_cell((1.0, 2.0), (0.0, 9.0))
    assert not kp_only.covered_by(outer)[-1].passed         # Kd [0, 9] not in [0.25, 1.5]
    assert not base.for_cell((0.0, 9.0), (0.5, 1.0)).covered_by(outer)[-2].passed
    assert inner.to_dict() == {"box": [list(b) for b in PAPER.actuator_box],
                               "a_range": list(PAPER.a_range), "a_rate": PAPER.a_rate_bound,
                               "kp": [1.0, 2.0], "kd": [0.5, 1.0]}


def test_at_least_reports_its_value_and_bound_and_claim_errors_name_the_field():
    """Killers of survivors: the value and bound of ``at_least`` (what a report shows),
    the messages of BurnClaim's validation."""
    c = at_least("r", 1.5, 2.0)
    assert not c.passed and c.value == 0.5 and c.bound == 0.0
    ok = at_least("r", 1e308, 1e308)            # want + have overflows, want - have is 0
    assert ok.passed and ok.value == 0.0 and ok.bound == 0.0
    claim = BurnClaim.from_scenario(PAPER)
    for kw, word in (({"box": claim.box[:2]}, "`box`"), ({"a_range": (1.0, 0.0)}, "`a_range`"),
                     ({"a_rate": -1.0}, "`a_rate`"), ({"kp": (2.0, 1.0)}, "`kp`"),
                     ({"kd": (2.0, 1.0)}, "`kd`")):
        args = {"box": claim.box, "a_range": claim.a_range, "a_rate": claim.a_rate, **kw}
        with pytest.raises(CertificateError, match=word):
            BurnClaim(**args)


def test_burn_claim_normalises_its_fields_and_names_its_checks():
    """Killers of survivors: the normalised box, a range and rate not stored; the check
    names of ``checks`` (what a failing report says)."""
    c = BurnClaim([[1, 2], [3, 4], [5, 6]], [-2, -1], 3, kp=[0, 1], kd=[1, 2])
    assert c.box == ((1.0, 2.0), (3.0, 4.0), (5.0, 6.0)) and isinstance(c.box[0], tuple)
    assert c.a_range == (-2.0, -1.0) and isinstance(c.a_range, tuple)
    assert c.a_rate == 3.0 and isinstance(c.a_rate, float)
    assert c.kp == (0.0, 1.0) and isinstance(c.kd, tuple)
    names = [k.name for k in c.checks(box=c.box, a_range=c.a_range, a_rate=c.a_rate,
                                      kp=c.kp, kd=c.kd)]
    assert [n.split(":")[0] for n in names] == ["tau1", "tau2", "zeta", "a_psidelta range",
                                                "|a'| bound", "Kp", "Kd"]
    short = c.checks(box=c.box[:2], a_range=c.a_range, a_rate=c.a_rate, kp=c.kp, kd=c.kd)
    assert short[0].name.startswith("actuator box") and not short[0].passed
    with pytest.raises(CertificateError, match="`kd`"):
        BurnClaim(c.box, c.a_range, 1.0, kd=(math.nan, 1.0))


def test_covers_box_never_drops_an_interval_and_failed_checks_have_bound_zero():
    """Killers of survivors: ``zip(strict=False)`` in covers_box (a short label list would
    leave intervals unchecked), the bound of failing checks."""
    short = covers_box("b", [(0, 2), (0, 2), (0, 1)], [(0, 1), (0, 1), (0, 2)], ["p", "q"])
    assert len(short) == 1 and not short[0].passed and short[0].bound == 0.0
    assert covers_box("b", [(0, 2)], [(0, 1), (1, 2)])[0].bound == 0.0
    assert positive("e", -1.0).bound == 0.0 and positive("e", 1.0).bound == 0.0
    assert covers_box("b", [(0, 2)], [(0, 1)], None)[0].name.startswith("b[0]")


# ---------------------------------------------------------------- claims profile, run 2
def test_cells_disjoint_checks_pairs_beyond_the_first_chunk():
    """1,100 unit cells in a row share edges only; then the last two overlap: exactly one
    pair, found whatever the chunk size (a loop stopping after the first chunk of 512
    rows, or over 512 start rows, would miss it)."""
    n = 1100
    x = np.arange(n, dtype=float)
    c = np.stack([x, x + 1.0, np.zeros(n), np.ones(n)], axis=1)
    assert cells_disjoint(c) == 0
    c[-1, 0] -= 0.5
    assert cells_disjoint(c) == 1 and cells_disjoint(c, chunk=7) == 1


@pytest.mark.parametrize("key", ["p0", "p1", "p2"])
def test_family_covers_compares_each_polynomial(frozen, key):
    """A family that differs from the certified one in one polynomial only (same
    parameters, gains and box) is not covered."""
    from robustyaw.family.parametric import ParametricFamily

    fam, _, _ = frozen
    p = fam.to_dict()
    polys = {k: list(p[k]) for k in ("p0", "p1", "p2")}
    polys[key][0] = f"({polys[key][0]}) + tau1"
    other = ParametricFamily(polys["p0"], polys["p1"], polys["p2"], params=p["params"],
                             gains=p["gains"])
    assert tuple(other.names) == tuple(fam.names) and other.to_dict()[key] != p[key]
    assert not family_covers(fam, other)[0].passed
    assert not family_covers(other, fam)[0].passed


def test_own_checks_accept_a_rate_bound_of_zero_and_below_one():
    """A rate bound of 0 (a constant a) or below 1 is well posed: ``a_rate >= 0``, not
    ``> 0`` or ``>= 1``, for gain cells and finite-burn certificates."""
    for rate in (0.0, 0.5):
        assert all(ch.passed for ch in dataclasses.replace(cell(), a_rate=rate).claim_checks(None))
        fb = dataclasses.replace(burn(), a_rate=rate)
        assert all(ch.passed for ch in fb.claim_checks())
    fb = dataclasses.replace(burn(), w_max=0.0)
    assert all(ch.passed for ch in fb.claim_checks())


def test_lmi_cone_certificate_covers_a_cone_claim_up_to_its_zeta():
    A = _lyap().matrices
    cone = _lyap(zeta_min=0.2)
    assert all(ch.passed for ch in cone.claim_checks(LmiClaim(A, zeta_min=0.2)))
    assert all(ch.passed for ch in cone.claim_checks(LmiClaim(A, zeta_min=0.1)))
    assert not all(ch.passed for ch in cone.claim_checks(LmiClaim(A, zeta_min=UP(0.2, 1))))


def test_region_reports_carry_the_arithmetic_and_the_failing_check():
    c = cell()
    reg = _region([c], PAPER)
    assert reg.verify_all(rigorous=True, scenario=PAPER).rigorous
    assert not reg.verify_all(rigorous=False, scenario=PAPER).rigorous
    far = dataclasses.replace(c, kp=(c.kp[0] + 10, c.kp[1] + 10), eps=-1.0)
    want = far.verify(BurnClaim.from_scenario(PAPER).for_cell(far.kp, far.kd)).failed[0]
    for rigorous in (False, True):
        rep = _region([c, far], PAPER).verify_all(rigorous=rigorous)
        assert not rep and rep.rigorous is rigorous     # the arithmetic asked for, also
        assert any(ch.name.endswith(want.name) and not ch.passed for ch in rep.checks)
        for bad in (_region([], PAPER), _region([c], PAPER, a_rate=-1.0)):  # on failures
            assert bad.verify_all(rigorous=rigorous).rigorous is rigorous


def _ball_forgeries(fb: FiniteBurnCertificate):
    """Finite-burn forgeries, each failing one check of the ball proof (the LMIs are
    tight: the genuine certificate's margin is about 1.4 eps / 2 for growth, 2 eps / 2
    for peak)."""
    from robustyaw.timevarying.burn_balls import verify_burn_rigorous

    r = dataclasses.replace
    lmi = {c.name.split(":")[0]: c.value for c in verify_burn_rigorous(fb).checks
           if "dV/dt" in c.name}
    for kind in ("growth", "peak"):      # a margin eps / 2 just beyond the proven one
        yield f"{kind} LMI", f"{kind}: dV/dt", r(fb, eps=-2.0 * lmi[kind] * (1 + 1e-3))
    yield "peak LMI", "peak: dV/dt", r(fb, peak=r(fb.peak, mu=0.5 * fb.peak.mu))
    yield "peak LMI", "peak: dV/dt", r(fb, peak=r(fb.peak, mu=0.9999 * fb.peak.mu))  # tight
    yield "growth LMI", "growth: dV/dt", r(fb, a_rate=1.001 * fb.a_rate)            # tight
    # the same rate given negative: the proof must still check both signs of a'
    yield "growth LMI", "growth: dV/dt", r(fb, a_rate=-1.001 * fb.a_rate)
    yield "peak LMI", "peak: dV/dt", r(fb, peak=r(fb.peak, lam=0.9 * fb.peak.lam))
    yield "growth LMI", "growth: dV/dt", r(fb, growth=r(fb.growth, lam=-0.5))
    yield "growth LMI", "growth: dV/dt", r(fb, a_rate=1.01 * fb.a_rate)
    yield "growth P", "growth: P > 0", r(fb, growth=r(fb.growth, Q0=-fb.growth.Q0))
    for kind in ("growth", "peak"):
        part = getattr(fb, kind)
        yield f"{kind} bound", f"{kind}: bound proven", r(
            fb, **{kind: r(part, value=part.value / (1 + 1e-3))})
    yield "peak bound", "peak: bound proven", r(fb, window=(fb.window[0], fb.window[1] + 0.01))


def test_ball_proof_alone_rejects_each_finite_burn_forgery():
    """:func:`verify_burn_rigorous` on its own (no float pre-check, no claim check): the
    genuine certificate passes, each forgery fails the check it breaks."""
    from robustyaw.timevarying.burn_balls import verify_burn_rigorous

    fb = burn()
    good = verify_burn_rigorous(fb)
    assert good and good.rigorous and len(good.checks) == 6
    none = verify_burn_rigorous(dataclasses.replace(fb, growth=None, peak=None))
    assert not none and none.rigorous is True and none.reason == "no bound to check"
    for name, prefix, forged in _ball_forgeries(fb):
        rep = verify_burn_rigorous(forged)
        assert not rep and rep.rigorous, name
        failed = [c for c in rep.checks if not c.passed]
        assert any(c.name.startswith(prefix) for c in failed), (name, failed)
        assert all(c.value > c.bound for c in failed), name


@pytest.mark.parametrize("variant", ["stored", "psi0 only", "psi_rate0 only", "growth lam 0.1",
                                     "scaled coordinates"])
def test_ball_bounds_agree_with_the_float_recomputation(variant):
    """Two independent derivations of the growth and peak bounds (numpy in
    ``FiniteBurnCertificate._verify_float``, balls in :func:`verify_burn_rigorous`)
    agree to 1e-12 on the stored certificate and on variants that change the initial
    state (psi0 != psi'0) and the growth rate; coordinates scaled by 1e200 are not
    proven (the eigenvalue bounds underflow) and must not pass."""
    from robustyaw.timevarying.burn_balls import verify_burn_rigorous

    fb, r = burn(), dataclasses.replace
    x0 = np.zeros(5)
    forged = {"stored": lambda: fb,
              "psi0 only": lambda: r(fb, x0=x0 + [fb.x0[0], 0, 0, 0, 0]),
              "psi_rate0 only": lambda: r(fb, x0=x0 + [0, fb.x0[1], 0, 0, 0]),
              "growth lam 0.1": lambda: r(fb, growth=r(fb.growth, lam=0.1)),
              "scaled coordinates": lambda: r(fb, scaling=fb.scaling * 1e200)}[variant]()
    balls = verify_burn_rigorous(forged)
    if variant == "scaled coordinates":
        assert not balls
        assert any(c.name.startswith("growth: eigenvalue") and not c.passed for c in balls.checks)
        return
    floats = {c.name.split(":")[0]: c.value for c in forged._verify_float().checks
              if "recomputed bound" in c.name}
    proven = {c.name.split(":")[0]: c.value for c in balls.checks
              if "bound proven in ball arithmetic" in c.name}
    assert floats.keys() == proven.keys() == {"growth", "peak"}
    for kind, value in floats.items():
        assert value * (1 - 1e-12) <= proven[kind] <= value * (1 + 1e-12), kind
    # psi'0 alone and lam 0.1 raise a bound above the stored statement, psi0 alone lowers it
    assert bool(balls) is (variant in ("stored", "psi0 only"))

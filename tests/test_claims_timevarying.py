"""Forged time-varying certificates must fail against the claim they are used for.

A certificate proves a statement about its own cell, box, a range and rate. The
forgeries below (from issue 16: a negative or zero ``eps`` with ``P = -I`` for the
frozen-unstable gains Kp [60, 61] x Kd [2, 2.05], a genuine certificate of a smaller
box, a shorter a range or a lower rate, a stored rate lowered to 0 or made negative)
each fail ``verify()`` and ``verify(rigorous=True)``, after a JSON round trip, and
inside a :class:`TimeVaryingRegion` that claims the scenario's box, range and rate.
Everything runs on the paper's scenario and on one that is not the paper's.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from robustyaw.analyses.certificate import SolverStatus
from robustyaw.errors import CertificateError
from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.model.scenario import Scenario
from robustyaw.timevarying.cell_geometry import Coordinates
from robustyaw.timevarying.cell_region import RegionSettings, TimeVaryingRegion
from robustyaw.timevarying.claim import BurnClaim
from robustyaw.timevarying.gain_cell import CellCertificate, CellMethod, certify_cell

PAPER = Scenario.paper()
OTHER = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
SCENARIOS = {"paper": PAPER, "other": OTHER}


def _roundtrip(cert: CellCertificate) -> CellCertificate:
    return CellCertificate.from_dict(json.loads(json.dumps(cert.to_dict())))


def _region(certs, sc: Scenario) -> TimeVaryingRegion:
    return TimeVaryingRegion(tuple(certs), np.zeros((0, 4)), np.zeros((0, 4)), None,
                             RegionSettings(), sc.name, sc.a_range, sc.a_rate_bound,
                             sc.actuator_box)


def _fails_everywhere(cert: CellCertificate, sc: Scenario) -> None:
    claim = BurnClaim.from_scenario(sc).for_cell(cert.kp, cert.kd)
    for c in (cert, _roundtrip(cert)):
        assert not c.verify(claim)
        assert not c.verify(claim, rigorous=True)
        region = _region([c], sc)
        assert not region.verify_all()
        assert not region.verify_all(rigorous=True)


def _minus_identity(sc: Scenario, eps: float, method=CellMethod.QUADRATIC) -> CellCertificate:
    """P = -I for the gains Kp [60, 61] x Kd [2, 2.05] (issue 16)."""
    eye = np.eye(5)
    n_q = 0 if method is CellMethod.QUADRATIC else 2
    return CellCertificate((60.0, 61.0), (2.0, 2.05), sc.actuator_box, np.array(sc.a_range),
                           sc.a_rate_bound, method, Coordinates.NATURAL,
                           () if n_q == 0 else (0, 1), np.array([-eye, -eye]),
                           np.zeros((2, n_q, 5, 5)), np.zeros((1, n_q + 1, 5, 5)),
                           np.ones(5), eps, SolverStatus.OPTIMAL)


@pytest.fixture(scope="module", params=list(SCENARIOS))
def genuine(request):
    """A real cell certificate for each scenario, and that scenario."""
    sc = SCENARIOS[request.param]
    kp, kd = ((1.8, 2.2), (0.9, 1.1)) if request.param == "paper" else ((0.5, 0.7), (0.3, 0.4))
    cert = certify_cell(kp, kd, sc.actuator_box, sc.a_range, sc.a_rate_bound)
    assert cert.certified, cert.verify().reason
    return cert, sc


def test_the_forged_gains_are_frozen_unstable():
    """The forgery's gains must be worth forging: a corner has an unstable frozen member."""
    (t1, t2, z), a = PAPER.actuator_box, PAPER.a_range
    A = closed_loop_matrix(t1[0], t2[1], z[0], a[0], 60.0, 2.0)
    assert np.linalg.eigvals(A).real.max() > 0


@pytest.mark.parametrize("name", list(SCENARIOS))
@pytest.mark.parametrize("eps", [-1e12, -1e-6, 0.0])
@pytest.mark.parametrize("method", list(CellMethod))
def test_nonpositive_eps_with_p_minus_identity_fails(name, eps, method):
    sc = SCENARIOS[name]
    cert = _minus_identity(sc, eps, method)
    assert not cert.verify()
    assert not cert.verify(rigorous=True)
    assert "eps" in cert.verify().reason
    _fails_everywhere(cert, sc)
    assert not cert.certified


def test_the_forgery_inside_a_region_verifies_nothing():
    region = _region([_minus_identity(PAPER, -1e12)], PAPER)
    assert bool(region.contains(60.5, 2.02))    # contains() states the cells...
    assert not region.verify_all(rigorous=True)  # ...verify_all() whether they are proven


def test_genuine_certificate_passes_its_claim_in_and_out_of_a_region(genuine):
    cert, sc = genuine
    claim = BurnClaim.from_scenario(sc).for_cell(cert.kp, cert.kd)
    assert cert.verify(claim)
    assert _roundtrip(cert).verify(claim)
    assert _region([cert], sc).verify_all(scenario=sc)


@pytest.mark.parametrize("change", ["tau1", "tau2", "zeta", "a_lo", "a_hi", "rate0",
                                    "rate_half"])
def test_certificate_of_a_smaller_claim_fails_the_bigger_one(genuine, change):
    """A genuine certificate of a sub-box, a shorter a range or a lower rate."""
    cert, sc = genuine
    box = [list(b) for b in sc.actuator_box]
    a_lo, a_hi = sc.a_range
    rate = sc.a_rate_bound
    i = {"tau1": 0, "tau2": 1, "zeta": 2}.get(change)
    if i is not None:
        box[i][1] = box[i][0] + 0.5 * (box[i][1] - box[i][0])
    if change == "a_lo":
        a_lo = a_lo + 0.25 * (a_hi - a_lo)
    if change == "a_hi":
        a_hi = a_hi - 0.25 * (a_hi - a_lo)
    if change.startswith("rate"):
        rate = 0.0 if change == "rate0" else 0.5 * rate
    small = certify_cell(cert.kp, cert.kd, tuple(map(tuple, box)), (a_lo, a_hi), rate)
    assert small.verify()                       # a true proof of the smaller claim
    assert small.verify(small.claim)
    _fails_everywhere(small, sc)


@pytest.mark.parametrize("rate", [0.0, -1.0, "neg"])
def test_lowered_stored_rate_fails(genuine, rate):
    cert, sc = genuine
    rate = -sc.a_rate_bound if rate == "neg" else rate
    forged = dataclasses.replace(cert, a_rate=rate)
    if rate < 0:
        assert not forged.verify()              # a negative rate is no rate bound at all
    _fails_everywhere(forged, sc)


def test_region_claim_must_cover_the_scenario(genuine):
    cert, sc = genuine
    region = _region([cert], sc)
    shorter = dataclasses.replace(region, a_range=(sc.a_range[0], 0.5 * sum(sc.a_range)))
    assert shorter.verify_all()                 # true for its own (shorter) range...
    assert not shorter.verify_all(scenario=sc)  # ...but not the scenario's
    lower = dataclasses.replace(region, a_rate=0.0)
    assert not lower.verify_all(scenario=sc)


def test_wider_cell_or_overlapping_cells_fail(genuine):
    cert, sc = genuine
    wider = dataclasses.replace(cert, kp=(cert.kp[0], cert.kp[1] + 1.0))
    assert not wider.verify(BurnClaim.from_scenario(sc).for_cell(wider.kp, wider.kd))
    twice = _region([cert, cert], sc)          # the area would count it twice
    assert not twice.verify_all()


def test_nan_cell_bound_fails_instead_of_raising(genuine):
    cert, sc = genuine
    forged = dataclasses.replace(cert, kp=(float("nan"), cert.kp[1]))
    assert not forged.verify()
    assert not forged.verify(rigorous=True)
    with pytest.raises(CertificateError):
        dataclasses.replace(cert, kp=(cert.kp[1], cert.kp[0]))


def test_quadratic_certificate_reads_back_from_its_json():
    """Issue 16: a quadratic CellCertificate could not be read back from its own JSON."""
    sc = OTHER
    cert = certify_cell((0.5, 0.6), (0.3, 0.35), sc.actuator_box, sc.a_range, sc.a_rate_bound,
                        n_pieces=0)
    back = _roundtrip(cert)
    assert back.method is CellMethod.QUADRATIC and back.Q.shape == cert.Q.shape
    assert bool(back.verify()) == bool(cert.verify())

"""Forged finite-burn and per-gain time-varying certificates fail against their claim.

The claim is the scenario the bounds are used for: its actuator box, a range and rate
bound, burn window, bound on ``|M_z|`` and the vehicle's initial state. A genuine
certificate of a smaller claim (a sub-box, a shorter window, no disturbance) and the
forgeries of issue 16 (non-positive ``eps``, a rate lowered to 0 or made negative, a
negative ``mu``, a lowered stated bound) fail ``verify(scenario)`` and
``verify(scenario, rigorous=True)``, also after a JSON round trip. The rigorous
re-check proves the bounds in ball arithmetic. On two scenarios, neither the paper's
box-and-window pair.
"""

from __future__ import annotations

import dataclasses
import json

import pytest

from robustyaw.model.scenario import Scenario
from robustyaw.timevarying.certify import time_varying_certificate
from robustyaw.timevarying.claim import BurnClaim
from robustyaw.timevarying.finite_burn import FiniteBurnCertificate, finite_burn_certificate

GAINS = (0.2975, 0.825)
LAMBDAS = (0.0, 1.0)
#: the finite_burn docstring's small box, and the paper's box on another window
SMALL = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4), t=(0.55, 0.6),
                 name="small box")
WINDOW = dataclasses.replace(Scenario.paper(), t=(0.4, 0.6), name="paper box, t in [0.4, 0.6]")


def _rt(cert: FiniteBurnCertificate) -> FiniteBurnCertificate:
    return FiniteBurnCertificate.from_dict(json.loads(json.dumps(cert.to_dict())))


def _fails(cert: FiniteBurnCertificate, sc: Scenario) -> None:
    for c in (cert, _rt(cert)):
        assert not c.verify(sc)
        assert not c.verify(sc, rigorous=True)


@pytest.fixture(scope="module", params=["small", "window"])
def genuine(request):
    sc = SMALL if request.param == "small" else WINDOW
    cert = finite_burn_certificate(*GAINS, sc, lambdas=LAMBDAS)
    assert cert.verdict.value == "certified"
    return cert, sc


def test_genuine_certificate_is_proven_in_balls_and_survives_json(genuine):
    cert, sc = genuine
    for c in (cert, _rt(cert)):
        rep = c.verify(sc, rigorous=True)
        assert rep and rep.rigorous
        assert c.gamma == cert.gamma and c.delta_bound == cert.delta_bound


@pytest.mark.parametrize("forge", ["eps0", "eps_neg", "rate0", "rate_neg", "w0", "mu_neg",
                                   "gamma_low", "delta_low"])
def test_forgeries_fail(genuine, forge):
    cert, sc = genuine
    r = dataclasses.replace
    forged = {
        "eps0": lambda: r(cert, eps=0.0),
        "eps_neg": lambda: r(cert, eps=-1e12),
        "rate0": lambda: r(cert, a_rate=0.0),
        "rate_neg": lambda: r(cert, a_rate=-cert.a_rate),
        "w0": lambda: r(cert, w_max=0.0),
        "mu_neg": lambda: r(cert, peak=r(cert.peak, mu=-cert.peak.mu - 1.0)),
        "gamma_low": lambda: r(cert, growth=r(cert.growth, value=cert.gamma * (1 - 1e-6))),
        "delta_low": lambda: r(cert, peak=r(cert.peak, value=cert.delta_bound * (1 - 1e-6))),
    }[forge]()
    _fails(forged, sc)


def test_certificate_of_a_smaller_claim_fails_the_scenario():
    """A true certificate of a sub-box, a shorter window or no disturbance."""
    sc = SMALL
    (t1, t2, z) = sc.actuator_box
    sub = dataclasses.replace(sc, zeta=(z[0], 0.5 * (z[0] + z[1])))
    short = dataclasses.replace(sc, t=(sc.t[0], 0.5 * (sc.t[0] + sc.t[1])))
    for smaller, kw in ((sub, {}), (short, {}), (sc, {"disturbance": False})):
        cert = finite_burn_certificate(*GAINS, smaller, lambdas=LAMBDAS, **kw)
        assert cert.verify(smaller, rigorous=True) if not kw else cert.verify(rigorous=True)
        _fails(cert, sc)


def test_per_gain_time_varying_result_of_a_sub_box_fails_the_claim():
    """TimeVaryingResult: certified on a sub-box of the scenario, not the scenario."""
    sc = SMALL
    claim = BurnClaim.from_scenario(sc).for_cell((5.0, 5.0), (1.0, 1.0))
    whole = time_varying_certificate(5.0, 1.0, scenario=sc, vehicle=sc.vehicle)
    assert whole.verify(claim)
    part = time_varying_certificate(5.0, 1.0, sc.tau1, sc.tau2, (0.35, 0.36), t=sc.t,
                                    vehicle=sc.vehicle)
    assert part.verify()                        # true for its own sub-box
    assert not part.verify(claim)
    assert not part.verify(claim, rigorous=False)
    other_gain = BurnClaim.from_scenario(sc).for_cell((5.5, 5.5), (1.0, 1.0))
    assert not whole.verify(other_gain)
    slow = dataclasses.replace(whole, a_rate=0.0)
    assert not slow.verify(claim)


def test_forged_sub_box_certificate_fails_inside_its_result():
    """A sub-box certificate with eps < 0 and P = -I inside a TimeVaryingResult."""
    sc = SMALL
    whole = time_varying_certificate(5.0, 1.0, scenario=sc, vehicle=sc.vehicle)
    claim = BurnClaim.from_scenario(sc).for_cell((5.0, 5.0), (1.0, 1.0))
    assert whole.verify(claim)
    sub = whole.sub_boxes[0]
    forged = dataclasses.replace(sub.certificate, P=tuple(-p for p in sub.certificate.P))
    object.__setattr__(forged, "eps", -1e12)
    bad = dataclasses.replace(whole, sub_boxes=(dataclasses.replace(sub, certificate=forged),
                                                *whole.sub_boxes[1:]))
    assert not bad.verify(claim) and not bad.verify(claim, rigorous=False)
    assert not bad.verify()

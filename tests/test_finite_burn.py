"""Finite-burn guarantees (robustyaw.timevarying.finite_burn) against simulation.

Reference data: the paper's initial values psi = 0.044 rad, psi' = 0.044 rad/s (MODEL.md
section 4), the scenario box and burn window t in [0.3, 0.7] s (ANCHORS.md), the engine
limit 5 deg = 0.0873 rad. The certified peak |delta| must never be below the simulated
maximum over the box corners and a Monte Carlo of the box (same initial state at the
window's start, disturbances M_z(t) on), and the certified growth factor never below
the simulated one.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from robustyaw.model.scenario import Scenario
from robustyaw.sim.integrate import simulate_batch
from robustyaw.sim.montecarlo import box_draws
from robustyaw.timevarying.finite_burn import BurnVerdict, finite_burn_certificate

PAPER = Scenario.paper()
OTHER = Scenario(tau1=(0.002, 0.005), tau2=(0.015, 0.025), zeta=(0.2, 0.4), t=(0.4, 0.6),
                 name="other box")
RECOMMENDED = (0.2975, 0.825)
LAMBDAS = (-0.5, 0.0, 0.5, 1.0)


@pytest.fixture(scope="module")
def certs():
    return {name: finite_burn_certificate(*RECOMMENDED, sc, lambdas=LAMBDAS)
            for name, sc in (("paper", PAPER), ("other", OTHER))}


def _simulated(kp, kd, sc, n=200, seed=0, disturbances=True, x0=None):
    draws = box_draws(*sc.actuator_box, n, seed)        # box corners first, then uniform
    sim = simulate_batch(kp, kd, draws[:, 0], draws[:, 1], draws[:, 2], vehicle=sc.vehicle,
                         t0=sc.t[0], t_final=sc.t[1], dt=1e-4, disturbances=disturbances,
                         x0=x0, store_every=5)
    return draws, sim


@pytest.mark.parametrize("name", ["paper", "other"])
def test_peak_bound_never_below_simulation(certs, name):
    sc = PAPER if name == "paper" else OTHER
    cert = certs[name]
    assert cert.verdict is BurnVerdict.CERTIFIED and cert.certified
    _, sim = _simulated(*RECOMMENDED, sc)
    simulated = float(np.abs(sim.x[:, 4, :]).max())
    assert 0 < simulated <= cert.delta_bound
    json.dumps(cert.to_dict())


def test_growth_bound_never_below_simulation(certs):
    cert = certs["paper"]
    kp, kd = RECOMMENDED
    x0 = np.zeros(7)
    x0[2], x0[3] = 0.044, -0.3
    draws, sim = _simulated(kp, kd, PAPER, n=40, disturbances=False, x0=x0)
    tau1, tau2, zeta = draws.T

    def z(x):
        psi, dpsi, d, dd, ddd = x[:, 2], x[:, 3], x[:, 4], x[:, 5], x[:, 6]
        e = tau2**2 * ddd + 2 * zeta * tau2 * dd + d
        return np.stack([psi, dpsi, d, tau2 * dd, e - kp * psi - kd * dpsi], axis=1)

    ratio = np.linalg.norm(z(sim.x[:, :, -1]), axis=1) / np.linalg.norm(z(sim.x[:, :, 0]),
                                                                        axis=1)
    assert ratio.max() <= cert.gamma


def test_verify_falsy_when_tampered(certs):
    cert = certs["paper"]
    smaller = dataclasses.replace(cert.peak, value=0.5 * cert.peak.value)
    assert not dataclasses.replace(cert, peak=smaller).verify()
    bent = dataclasses.replace(cert.growth, Q0=cert.growth.Q0 * 0.0)
    assert not dataclasses.replace(cert, growth=bent).verify()
    assert not dataclasses.replace(cert, a_rate=30 * cert.a_rate).verify()
    assert not dataclasses.replace(cert, w_max=10 * cert.w_max + 1.0).verify()


def test_not_certified_with_reason():
    # (100, 0.1) has unstable frozen members (tests/test_timevarying.py): no bound
    cert = finite_burn_certificate(100.0, 0.1, PAPER, lambdas=(0.0,))
    assert cert.verdict is BurnVerdict.NOT_CERTIFIED and not cert.certified
    assert "not certified" in cert.reason
    assert "not certified" in cert.summary()


def test_recommended_gains_summary_states_degrees(certs):
    text = certs["paper"].summary()
    assert "deg" in text and "|delta(t)| <=" in text
    assert math.isfinite(certs["paper"].gamma)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "other"])
def test_peak_bound_against_thousand_run_monte_carlo(certs, name):
    # the check: box corners + 1,000-run Monte Carlo, paper initial values
    sc = PAPER if name == "paper" else OTHER
    _, sim = _simulated(*RECOMMENDED, sc, n=1000, seed=1)
    assert float(np.abs(sim.x[:, 4, :]).max()) <= certs[name].delta_bound

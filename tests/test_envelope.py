"""Tests of the certified finite-burn envelope (robustyaw.timevarying.envelope)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import scipy.linalg

from robustyaw.errors import CertificateError
from robustyaw.model.scenario import Scenario
from robustyaw.model.vehicle import PAPER_COEFFICIENTS, Vehicle
from robustyaw.sim.integrate import simulate_batch
from robustyaw.sim.worst import grid_worst
from robustyaw.timevarying import EnvelopeCertificate, EnvelopeClaim, burn_envelope
from robustyaw.timevarying.envelope_core import loop_matrix

GAINS = (1.33, 0.2)  # the paper's gains (section 6)
SMALL = Scenario(tau1=(0.002, 0.003), tau2=(0.02, 0.022), zeta=(0.3, 0.35), t=(0.5, 0.6),
                 name="a small box on the paper's vehicle")


@pytest.fixture(scope="module")
def small_env():
    return burn_envelope(SMALL, GAINS, max_boxes=4)


def _members(sc: Scenario, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    box = np.array(sc.actuator_box)
    corners = np.array(np.meshgrid(*box, indexing="ij")).reshape(3, -1).T
    draws = box[:, 0] + rng.random((n, 3)) * (box[:, 1] - box[:, 0])
    return np.concatenate([corners, draws])


def _check_sound(env: EnvelopeCertificate, sc: Scenario, members: np.ndarray) -> None:
    """No simulated member exceeds the certified envelope at any time (sim error 1e-5)."""
    kp, kd = env.claim.gains
    b = simulate_batch(kp, kd, members[:, 0], members[:, 1], members[:, 2], vehicle=sc.vehicle,
                       t0=sc.t[0], t_final=sc.t[1], dt=5e-5, store_every=1)
    nodes = env.nodes
    step = np.clip(np.searchsorted(nodes, b.t, side="right") - 1, 0, len(nodes) - 2)
    tol = 1e-5
    assert np.all(np.abs(b.x[:, 4, :]) <= env.envelope[0][step][None] + tol)
    assert np.all(np.abs(b.x[:, 5, :]) <= env.envelope[1][step][None] + 1e-3)
    assert np.abs(b.x[:, 4, :]).max() <= env.delta_peak_rad + tol
    assert np.abs(b.x[:, 5, :]).max() <= env.delta_rate_peak_rad_s + 1e-3
    assert np.abs(b.x[:, 2, -1]).max() <= env.psi_t1_rad + tol


def test_small_box_certified_and_sound(small_env):
    assert small_env.certified
    assert small_env.verify()
    assert small_env.verify(rigorous=True)
    assert small_env.t_span_s == (0.5, 0.6)
    _check_sound(small_env, SMALL, _members(SMALL, 60))


def test_exact_lti_solution():
    """Constant a, no disturbance, one steering machine: x(t) = expm(A (t - t0)) x0 exactly."""
    coeffs = dict(PAPER_COEFFICIENTS)
    coeffs["a_psidelta"] = (-2.0,)
    coeffs["M_z"] = (0.0,)
    veh = Vehicle(coefficients=coeffs, fit_window=(0.0, 1.0))
    sc = Scenario(tau1=(0.004, 0.004), tau2=(0.02, 0.02), zeta=(0.5, 0.5), t=(0.2, 0.5),
                  vehicle=veh)
    env = burn_envelope(sc, GAINS, max_boxes=1)
    assert env.certified and len(env.boxes) == 1
    A = loop_matrix(*GAINS, np.array([250.0, 50.0, 0.5]), -2.0)
    kp, kd = GAINS
    z0 = np.array([veh.psi0, veh.psi_rate0, 0.0, 0.0, -kp * veh.psi0 - kd * veh.psi_rate0])
    n = 30000
    step = scipy.linalg.expm(A * (0.3 / n))
    traj = np.empty((n + 1, 5))
    traj[0] = z0
    for k in range(n):
        traj[k + 1] = step @ traj[k]
    delta = np.abs(traj[:, 2]).max()
    rate = np.abs(50.0 * traj[:, 3]).max()
    psi1 = abs(traj[-1, 0])
    # the bound holds and, for a single member, is the exact value up to the numerics
    assert delta <= env.delta_peak_rad <= delta * (1 + 2e-5)
    assert rate <= env.delta_rate_peak_rad_s <= rate * (1 + 2e-4)
    assert psi1 <= env.psi_t1_rad <= psi1 * (1 + 3e-6)          # margin 1e-6


def _tampered(env: EnvelopeCertificate):
    claim = env.claim
    box = [list(b) for b in claim.box]
    smaller = ((box[0][0], 0.5 * (box[0][0] + box[0][1])),) + tuple(map(tuple, box[1:]))
    yield "sub-box removed", dataclasses.replace(
        env, boxes=env.boxes[1:], mu=env.mu[1:], bounds=env.bounds[1:])
    yield "smaller box", dataclasses.replace(env, claim=dataclasses.replace(claim, box=smaller),
                                             boxes=env.boxes[:1], mu=env.mu[:1],
                                             bounds=env.bounds[:1])
    yield "shortened window", dataclasses.replace(
        env, claim=dataclasses.replace(claim, window=(claim.window[0], claim.window[1] - 0.01)))
    yield "narrower a band", dataclasses.replace(
        env, claim=dataclasses.replace(claim, a_rel_error=0.0))
    yield "other gains", dataclasses.replace(
        env, claim=dataclasses.replace(claim, gains=(claim.gains[0] * 1.01, claim.gains[1])))
    yield "initial state", dataclasses.replace(
        env, claim=dataclasses.replace(claim, x0=(claim.x0[0] * 0.5, claim.x0[1])))
    low = env.bounds.copy()
    low[:, 0] *= 0.9
    yield "lowered bound", dataclasses.replace(env, bounds=low)
    low_env = env.envelope.copy()
    low_env[0] *= 0.9
    yield "lowered envelope", dataclasses.replace(env, envelope=low_env)
    yield "zero margin", dataclasses.replace(env, margin=0.0)
    yield "negative margin", dataclasses.replace(env, margin=-1e-3)
    yield "zero eps", dataclasses.replace(env, eps=0.0)
    yield "negative eps", dataclasses.replace(env, eps=-1.0)
    yield "forged mu", dataclasses.replace(env, mu=env.mu - 5.0)
    W = env.weight.copy()
    W[0, 0] *= 50.0
    yield "forged weight", dataclasses.replace(env, weight=W)
    Mz = env.metzler.copy()
    Mz[:, :, 1, 1] -= 1.0
    yield "forged comparison system", dataclasses.replace(env, metzler=Mz)
    Wm = env.modal.copy()
    Wm[:, 0, :] *= 3.0
    Wm[:, 1, :] += Wm[:, 2, :]
    yield "forged modal basis", dataclasses.replace(env, modal=Wm)
    blocks = env.blocks.copy()
    blocks[:] = np.arange(5)
    yield "forged blocks", dataclasses.replace(env, blocks=blocks)


@pytest.fixture(scope="module")
def banded_env():
    sc = dataclasses.replace(SMALL, a_rel_error=0.02)
    return sc, burn_envelope(sc, GAINS, max_boxes=2)


@pytest.mark.parametrize("rigorous", [False, True])
@pytest.mark.parametrize("roundtrip", [False, True])
def test_tampering_fails(banded_env, rigorous, roundtrip):
    sc, env = banded_env
    claim = EnvelopeClaim.of(sc, GAINS)
    assert env.verify(claim, rigorous=rigorous)
    for name, bad in _tampered(env):
        if roundtrip:
            bad = EnvelopeCertificate.from_dict(json.loads(json.dumps(bad.to_dict())))
        rep = bad.verify(claim, rigorous=rigorous)
        assert not rep, f"forgery {name!r} verified"
        assert rep.reason


def test_claim_mismatch_and_json(small_env):
    again = EnvelopeCertificate.from_dict(json.loads(json.dumps(small_env.to_dict())))
    assert again.verify(EnvelopeClaim.of(SMALL, GAINS))
    assert again.delta_peak_rad == small_env.delta_peak_rad
    assert not small_env.verify(EnvelopeClaim.of(SMALL, (1.0, 0.2)))
    wide = dataclasses.replace(SMALL, zeta=(0.3, 0.4))
    assert not small_env.verify(EnvelopeClaim.of(wide, GAINS))
    with pytest.raises(CertificateError, match="EnvelopeClaim"):
        small_env.verify(SMALL)
    with pytest.raises(CertificateError, match="malformed"):
        EnvelopeCertificate.from_dict({"grid": [1, 2]})
    with pytest.raises(CertificateError, match="max_boxes"):
        burn_envelope(SMALL, GAINS, max_boxes=0)


def test_summary_and_plot(small_env):
    import matplotlib

    matplotlib.use("Agg")
    assert "certified" in small_env.summary()
    ax = small_env.plot()
    assert ax.get_ylabel() == "|delta| [deg]"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("+-5 deg" in x for x in labels)         # the scenario's limit, 5 deg
    assert math.isfinite(small_env.delta_peak_rad)



def test_other_vehicle_small_box():
    """The other vehicle (7 deg limit, burn 1-3 s): a small box early in its burn."""
    base = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
    sc = Scenario.from_dict({**base.to_dict(), "tau1": [0.005, 0.006], "tau2": [0.02, 0.021],
                             "zeta": [0.5, 0.55], "t": [1.0, 1.2]})
    env = burn_envelope(sc, (1.645, 0.2623), max_boxes=2)
    assert env.certified and env.t_span_s == (1.0, 1.2)
    _check_sound(env, sc, _members(sc, 8))
    labels = [t.get_text() for t in env.plot().get_legend().get_texts()]
    assert any("+-7 deg" in x for x in labels)


@pytest.mark.slow
@pytest.mark.parametrize("which", ["paper", "other"])
def test_sound_on_scenarios(which):
    """200 random members and the corners stay under the envelope (paper and other vehicle)."""
    if which == "paper":
        sc, gains = Scenario.paper(), PAPER_GAINS
    else:
        sc, gains = Scenario.from_toml(OTHER_TOML), OTHER_GAINS
    env = burn_envelope(sc, gains, max_boxes=16)
    assert env.certified
    _check_sound(env, sc, _members(sc, 200, seed=1))


def _searched_worst(sc: Scenario, gains, seed: int = 0) -> np.ndarray:
    """Worst simulated (peak |delta|, peak |delta'|, |psi(t1)|): corners, random draws and
    shrinking refinements around the worst (sampled evidence, a lower bound of the truth)."""
    rng = np.random.default_rng(seed)
    box = np.array(sc.actuator_box)
    lo, hi = box[:, 0], box[:, 1]

    def figures(pts):
        b = simulate_batch(*gains, pts[:, 0], pts[:, 1], pts[:, 2], vehicle=sc.vehicle,
                           t0=sc.t[0], t_final=sc.t[1], dt=1e-4, store_every=1)
        return np.stack([np.abs(b.x[:, 4]).max(axis=1), np.abs(b.x[:, 5]).max(axis=1),
                         np.abs(b.x[:, 2, -1])], axis=1)

    pts = _members(sc, 64, seed)
    vals = figures(pts)
    scale = 0.25
    for _ in range(4):
        best = np.unique(np.concatenate([np.argsort(-vals[:, k])[:4] for k in range(3)]))
        new = pts[best][:, None] + scale * (hi - lo) * rng.standard_normal((len(best), 6, 3))
        new = np.clip(new.reshape(-1, 3), lo, hi)
        pts, vals = np.concatenate([pts, new]), np.concatenate([vals, figures(new)])
        scale *= 0.5
    return vals.max(axis=0)


# The gains the report recommends (`robustyaw report`, 10 % back-off from the deflection
# limit): (0.5806, 0.4322) on the paper's scenario (README), (1.3759, 0.4895) on
# examples/scenarios/other_vehicle.toml.
PAPER_GAINS = (0.5805691177424953, 0.432176864775)
OTHER_GAINS = (1.375943359375, 0.489501953125)
OTHER_TOML = "examples/scenarios/other_vehicle.toml"


def _tight_and_sound(sc: Scenario, gains, n_grid: int = 9) -> None:
    """Issue 15's target: every certified figure within 15 % of the worst member found (the
    search of _searched_worst and a brute-force grid), and no member above it."""
    env = burn_envelope(sc, gains)
    assert env.certified and env.verify(rigorous=True)
    # the search and a brute-force grid of the box (the worst members of both scenarios
    # are corners or box faces)
    worst = np.maximum(_searched_worst(sc, gains), grid_worst(*gains, sc, n_grid, span=sc.t))
    bounds = np.array([env.delta_peak_rad, env.delta_rate_peak_rad_s, env.psi_t1_rad])
    assert np.all(bounds >= worst * (1 - 1e-5)), bounds / worst
    assert np.all(bounds <= 1.15 * worst), bounds / worst


@pytest.mark.slow
def test_tightness_paper():
    """Paper scenario, recommended gains; and the gains of issue 15's finding."""
    sc = Scenario.paper()
    # issue 15: |delta| reaches 0.0920 rad at tau1 = 0.00108 s, tau2 = 0.03 s, zeta = 0.1
    assert _searched_worst(sc, (0.9428, 0.2253))[0] >= 0.0919
    _tight_and_sound(sc, PAPER_GAINS)


@pytest.mark.slow
def test_tightness_other_vehicle():
    """The other vehicle (burn 1-3 s, |psi(t1)| only ~1.4e-3 rad), its recommended gains."""
    _tight_and_sound(Scenario.from_toml(OTHER_TOML), OTHER_GAINS)


@pytest.mark.slow
def test_tightness_third_scenario():
    """Neither scenario's box nor window: the other vehicle, a narrower actuator, mid-burn."""
    base = Scenario.from_toml(OTHER_TOML)
    sc = Scenario.from_dict({**base.to_dict(), "tau1": [0.004, 0.01], "tau2": [0.02, 0.035],
                             "zeta": [0.4, 0.6], "t": [1.5, 2.5]})
    _tight_and_sound(sc, OTHER_GAINS)


def _ulp_claims(claim: EnvelopeClaim):
    """Claims that each ask one ulp more than ``claim`` (or another number) in one field."""
    up, r = math.nextafter, dataclasses.replace
    for i in range(3):
        lo, hi = claim.box[i]
        for iv in ((up(lo, 0.0), hi), (lo, up(hi, 1.0))):
            box = claim.box[:i] + (iv,) + claim.box[i + 1:]
            yield f"box[{i}] {iv}", r(claim, box=box)
    t0, t1 = claim.window
    yield "earlier t0", r(claim, window=(up(t0, 0.0), t1))
    yield "later t1", r(claim, window=(t0, up(t1, 1.0)))
    yield "shorter window", r(claim, window=(t0, up(t1, 0.0)))
    yield "wider a band", r(claim, a_rel_error=up(claim.a_rel_error, 1.0))
    kp, kd = claim.gains
    yield "Kp", r(claim, gains=(up(kp, 2.0), kd))
    yield "Kd", r(claim, gains=(kp, up(kd, 0.0)))
    yield "psi0", r(claim, x0=(up(claim.x0[0], 1.0), claim.x0[1]))
    yield "psi'0", r(claim, x0=(claim.x0[0], up(claim.x0[1], 0.0)))
    for name in ("a_coefficients", "mz_coefficients"):
        c = list(getattr(claim, name))
        c[-1] = up(c[-1], math.inf)
        yield name, r(claim, **{name: tuple(c)})


def test_envelope_claim_one_ulp_beyond_fails(banded_env):
    """Every field of the claim is compared: one ulp more box, window, a band, another
    gain, initial state or vehicle coefficient fails, the exact claim and a sub-box
    claim with a narrower band pass (claim checks, then the whole re-check)."""
    sc, env = banded_env
    claim = EnvelopeClaim.of(sc, GAINS)
    assert claim == env.claim and all(c.passed for c in claim.covered_by(env.claim))
    inner = dataclasses.replace(
        claim, box=tuple((lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo)) for lo, hi in claim.box),
        a_rel_error=0.5 * claim.a_rel_error)
    assert all(c.passed for c in inner.covered_by(env.claim)) and env.verify(inner)
    for name, wider in _ulp_claims(claim):
        checks = wider.covered_by(env.claim)
        assert [c.passed for c in checks].count(False) == 1, name
        rep = env.verify(wider)
        assert not rep and not env.verify(wider, rigorous=True), name
        assert rep.failed and rep.failed[0].name.startswith("claim: "), name

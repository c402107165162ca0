"""Time-varying simulation (paper eq. 20) against the published result and across integrators."""

import numpy as np
import pytest

from robustyaw import ModelError, Scenario
from robustyaw.reproduction.paper import PAPER_SIM_SPAN
from robustyaw.sim.integrate import limit_label, simulate, simulate_batch
from robustyaw.sim.montecarlo import box_draws, monte_carlo

#: The paper's own simulation set-up (section 6): 0 to 0.7 s from t = 0.
PAPER = {"t0": PAPER_SIM_SPAN[0], "t_final": PAPER_SIM_SPAN[1]}
#: The burn window of the paper's scenario, where its coefficients were fitted.
BURN = {"t0": 0.3, "t_final": 0.7}


@pytest.fixture(scope="module")
def paper_run():
    # Paper section 6: Kp = 1.33, Kd = 0.2, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4,
    # psi(0) = 0.044 rad, psi'(0) = 0.044 rad/s, t in [0, 0.7] s, disturbances included.
    return simulate(1.33, 0.2, 0.001, 0.02, 0.4, **PAPER)


def test_delta_range_matches_published_within_0_002(paper_run):
    # Paper Fig. 16: delta stays between -0.015 and 0.081 rad.
    assert paper_run.delta_min == pytest.approx(-0.015, abs=0.002)
    assert paper_run.delta_max == pytest.approx(0.081, abs=0.002)
    assert paper_run.within_limit


def test_psi_decays_toward_zero(paper_run):
    # Paper Fig. 15: psi and psi' tend toward zero (from 0.044 rad / 0.044 rad/s).
    psi = np.abs(paper_run.psi)
    assert psi[-1] < 0.1 * psi[0]
    assert np.abs(paper_run.psi_rate[-100:]).max() < 2 * 0.044


def test_initial_command_and_dc_behaviour(paper_run):
    # delta starts at 0 and heads for the PD command u_c(0) = (Kp + Kd) * 0.044 = 0.0673 rad
    assert paper_run.delta[0] == 0.0
    assert paper_run.delta_max > (1.33 + 0.2) * 0.044


def test_batch_trapezoidal_matches_radau(paper_run):
    ref = simulate(1.33, 0.2, 0.001, 0.02, 0.4, n_out=701, **PAPER)
    b = simulate_batch(1.33, 0.2, 0.001, 0.02, 0.4, dt=1e-4, store_every=10, **PAPER)
    assert np.allclose(b.t, ref.t)
    assert np.abs(b.x[0, 4] - ref.delta).max() < 1e-5
    assert np.abs(b.x[0, 2] - ref.psi).max() < 1e-6


def test_batch_exact_for_constant_coefficient_decay():
    # Frozen coefficients, no disturbances, zero gains: psi'' = a * delta with delta = 0 gives
    # psi(t) = psi0 + psi0' t exactly (the trapezoidal rule is exact on linear motion).
    b = simulate_batch(0.0, 0.0, 0.005, 0.02, 0.3, freeze_at=0.5, disturbances=False, dt=1e-3,
                       t0=0.3, t_final=0.7)
    t = b.t - 0.3  # the initial state applies at t0
    assert np.allclose(b.x[0, 2], 0.044 + 0.044 * t, atol=1e-12)


@pytest.mark.parametrize("disturbances", [False, True])
def test_frozen_simulation_exact_flow_matches_radau_and_the_batch_rule(disturbances):
    # A frozen member is time-invariant: simulate() uses the exact matrix-exponential flow;
    # two independent integrators of the same system (Radau IIA at tight tolerance, the
    # fixed-step trapezoidal batch rule) agree with it.
    from scipy.integrate import solve_ivp

    from robustyaw.model.vehicle import Vehicle
    from robustyaw.sim.integrate import _forcing, _initial_state, _system

    kp, kd, tau1, tau2, zeta, at = 2.0, 0.1, 0.05, 0.02, 0.1, 0.4  # an unstable member
    r = simulate(kp, kd, tau1, tau2, zeta, freeze_at=at, t0=0.3, t_final=1.3,
                 disturbances=disturbances, n_out=201)
    v = Vehicle.paper()
    a, f = _system(v, tau1, tau2, zeta, kp, kd, 0.0, at), _forcing(v, 0.0, at, disturbances)
    ref = solve_ivp(lambda t, y: a @ y + f, (0.3, 1.3), _initial_state(v, None),
                    method="Radau", jac=lambda t, y: a, t_eval=r.t, rtol=1e-10, atol=1e-13)
    scale = np.max(np.abs(ref.y))
    assert np.max(np.abs(r.x - ref.y)) <= 1e-8 * scale
    b = simulate_batch(kp, kd, tau1, tau2, zeta, freeze_at=at, disturbances=disturbances,
                       dt=1e-4, t0=0.3, t_final=1.3, store_every=50)
    assert np.max(np.abs(b.x[0, 2] - np.interp(b.t, r.t, r.x[2]))) <= 1e-4 * scale
    assert r.params["integrator"].startswith("matrix exponential")


def test_monte_carlo_includes_corners_and_is_seeded():
    sc = Scenario.paper()
    a = monte_carlo(1.33, 0.2, sc, n=12, seed=3, dt=5e-4)
    b = monte_carlo(1.33, 0.2, sc, n=12, seed=3, dt=5e-4)
    assert a.t_span == (0.3, 0.7) and a.t[0] == 0.3      # the scenario's burn window
    assert np.array_equal(a.samples, b.samples)
    assert a.delta_abs_max == b.delta_abs_max
    corners = box_draws((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), 8)
    assert np.array_equal(a.samples[:8], corners)
    # the envelope contains every run's delta, including the worst one
    assert a.upper[4].max() >= a.delta_abs_max or -a.lower[4].min() >= a.delta_abs_max


def test_lightly_damped_fast_actuator_exceeds_engine_limit_with_paper_gains():
    # With zeta = 0.1 the actuator overshoots its step command (Kp + Kd) * psi0 = 0.0673 rad by
    # roughly exp(-pi zeta / sqrt(1 - zeta^2)) = 73 %, past the 0.0873 rad limit; zeta = 0.4
    # (the paper's case) overshoots by far less.
    fast_light = simulate(1.33, 0.2, 0.001, 0.01, 0.1, **BURN)
    assert fast_light.delta_max > np.radians(5)
    assert simulate(1.33, 0.2, 0.001, 0.01, 0.4, **BURN).delta_max < np.radians(5)


def test_bad_arguments_named():
    with pytest.raises(ModelError, match="`tau1`"):
        simulate(1.0, 0.1, 0.0, 0.02, 0.4, **BURN)
    with pytest.raises(ModelError, match="`t_final`"):
        simulate(1.0, 0.1, 0.001, 0.02, 0.4, t0=0.3, t_final=-1.0)
    with pytest.raises(ModelError, match="`kp`"):
        simulate(float("nan"), 0.1, 0.001, 0.02, 0.4, **BURN)
    with pytest.raises(ModelError, match="`n`"):
        monte_carlo(1.0, 0.1, Scenario.paper(), n=3)
    with pytest.raises(TypeError, match="t0"):      # no default span: it must be given
        simulate(1.0, 0.1, 0.001, 0.02, 0.4)


def test_initial_state_applies_at_the_span_start():
    # psi(t0) = psi0 and psi'(t0) = psi_rate0 at t0 = 0.3 s, the burn window's start
    r = simulate(1.33, 0.2, 0.001, 0.02, 0.4, **BURN)
    assert r.t[0] == 0.3 and r.psi[0] == 0.044 and r.psi_rate[0] == 0.044
    assert r.to_dict()["t_span_s"] == [0.3, 0.7]


def test_limit_labels_follow_the_limit():
    assert limit_label(np.radians(5.0)) == "engine limit +-5 deg"
    assert limit_label(0.1222) == "engine limit +-7 deg"


def test_a_error_scales_the_control_effectiveness():
    # a(t)(1 + e): with zero gains and no disturbances psi'' = a delta = 0, so only a run with
    # gains sees e; a constant e equals a vehicle whose a_psidelta is scaled by (1 + e)
    from dataclasses import replace

    from robustyaw.model.vehicle import PAPER_COEFFICIENTS, Vehicle
    scaled = dict(PAPER_COEFFICIENTS)
    scaled["a_psidelta"] = tuple(1.2 * c for c in scaled["a_psidelta"])
    v2 = replace(Vehicle.paper(), coefficients=scaled)
    a = simulate_batch(1.0, 0.3, 0.004, 0.02, 0.3, a_error=[0.2], dt=5e-4, **BURN)
    b = simulate_batch(1.0, 0.3, 0.004, 0.02, 0.3, vehicle=v2, dt=5e-4, **BURN)
    assert np.allclose(a.x, b.x, rtol=1e-10, atol=1e-14)
    with pytest.raises(ModelError, match="`a_error`"):
        simulate_batch(1.0, 0.3, 0.004, 0.02, 0.3, a_error=[1.5], **BURN)

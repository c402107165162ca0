"""Simulations of the yaw loop with a loop delay (the PD command applied T late).

Three independent integrators of the delay-differential equation are compared: the
fixed-step trapezoidal rule with a history line (``simulate_batch``), the method of steps
with Radau IIA (``simulate(..., loop_delay=T)``) and, written here, Radau on the loop with
four Pade approximations of order 4 of ``exp(-sT / 4)`` in series (python-control's
``pade``; at the loop's frequencies, below about 100 rad/s, the chain's phase error at
T = 0.05 s is below 1e-6 rad).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from robustyaw.errors import ModelError
from robustyaw.model.scenario import Scenario
from robustyaw.sim.delayed import DelayLine, delayed_step_count, loop_delay_of
from robustyaw.sim.integrate import _forcing, _system, simulate, simulate_batch, simulate_extremes

PAPER = (1.33, 0.2, 0.001, 0.02, 0.4)          # the paper's gains and nominal actuator
SPAN = {"t0": 0.3, "t_final": 0.7}             # Scenario.paper().simulation_span


def _pade_chain(T, sections=4, order=4):
    """State space of ``exp(-sT)``: ``sections`` Pade(order) approximations of
    ``exp(-sT / sections)`` in series (well conditioned, unlike one Pade of high order)."""
    import control
    from scipy.signal import tf2ss

    num, den = control.pade(T / sections, order)
    a, b, c, d = (np.atleast_2d(m) for m in tf2ss(num, den))
    b, c, d = b[:, 0], c[0], float(d[0, 0])
    A, B, C, D = a, b, c, d
    for _ in range(sections - 1):          # in series: the next section is driven by y
        n, m = A.shape[0], a.shape[0]
        A = np.block([[A, np.zeros((n, m))], [np.outer(b, C), a]])
        B = np.concatenate([B, b * D])
        C = np.concatenate([d * C, c])
        D = d * D
    return A, B, C, D


def _pade_run(vehicle, kp, kd, tau1, tau2, zeta, t0, t1, T, t_eval):
    """Radau on eq. (20) with the command through the Pade chain, started in the chain's
    steady state (the constant initial history)."""
    Ap, Bp, Cp, Dp = _pade_chain(T)
    n = Ap.shape[0]
    x0 = np.zeros(7)
    x0[2], x0[3] = vehicle.psi0, vehicle.psi_rate0

    def matrix(t):
        A = _system(vehicle, tau1, tau2, zeta, kp, kd, t, None)
        M = np.zeros((7 + n, 7 + n))
        M[:7, :7] = A
        M[6, 2:4] = Dp * A[6, 2:4]              # u = Cp xp + Dp c, c = cmd . (psi, psi')
        M[6, 7:] = Cp
        M[7:, 2:4] = np.outer(Bp, A[6, 2:4])
        M[7:, 7:] = Ap
        return M

    cmd0 = _system(vehicle, tau1, tau2, zeta, kp, kd, t0, None)[6, 2:4]
    xp0 = -np.linalg.solve(Ap, Bp * (cmd0 @ x0[2:4]))

    def rhs(t, y):
        f = np.zeros(7 + n)
        f[:7] = _forcing(vehicle, t, None, True)
        return matrix(t) @ y + f

    sol = solve_ivp(rhs, (t0, t1), np.concatenate([x0, xp0]), method="Radau", t_eval=t_eval,
                    jac=lambda t, y: matrix(t), rtol=1e-9, atol=1e-12)
    assert sol.success
    return sol.y[:7]


def test_zero_delay_is_the_undelayed_loop():
    a = simulate_batch(*PAPER, **SPAN)
    b = simulate_batch(*PAPER, **SPAN, loop_delay=0.0)
    assert np.array_equal(a.x, b.x)
    e0, e1 = simulate_extremes(*PAPER, **SPAN), simulate_extremes(*PAPER, **SPAN, loop_delay=0)
    assert np.array_equal(e0.delta_abs_max, e1.delta_abs_max)
    s0, s1 = simulate(*PAPER, **SPAN, n_out=101), simulate(*PAPER, **SPAN, n_out=101,
                                                          loop_delay=0.0)
    assert np.array_equal(s0.x, s1.x)


def test_small_delay_converges_to_the_undelayed_loop():
    base = simulate_batch(*PAPER, **SPAN, dt=5e-5).x[0, 4]
    d = [np.abs(simulate_batch(*PAPER, **SPAN, dt=5e-5, loop_delay=T).x[0, 4] - base).max()
         for T in (4e-4, 2e-4, 1e-4)]
    # first order in T (the command lags by T): halving T halves the change
    assert d[0] > d[1] > d[2] > 0
    assert 1.8 < d[0] / d[1] < 2.2 and 1.8 < d[1] / d[2] < 2.2
    assert d[2] < 1e-5


@pytest.mark.parametrize("which, T", [("paper", 0.02), ("other", 0.05)])
def test_three_integrators_agree(which, T):
    if which == "paper":
        sc, gains = Scenario.paper(), (1.33, 0.2)
    else:
        sc, gains = Scenario.from_toml("examples/scenarios/other_vehicle.toml"), (2.0, 0.5)
    t0, t1 = sc.simulation_span
    act = tuple(float(np.mean(r)) for r in (sc.tau1, sc.tau2, sc.zeta))
    v = sc.vehicle
    steps = simulate(*gains, *act, vehicle=v, t0=t0, t_final=t1, n_out=201, rtol=1e-8,
                     atol=1e-11, loop_delay=T)
    pade = _pade_run(v, *gains, *act, t0, t1, T, steps.t)
    batch = simulate_batch(*gains, *act, vehicle=v, t0=t0, t_final=t1, dt=5e-5,
                           loop_delay=T, store_every=1)
    on = np.interp(steps.t, batch.t, batch.x[0, 4])
    scale = np.abs(pade[4]).max()
    assert np.abs(steps.x[4] - pade[4]).max() < 1e-5 * scale
    assert np.abs(on - pade[4]).max() < 1e-4 * scale
    # the delay matters at this size: the delayed and undelayed runs differ
    und = simulate(*gains, *act, vehicle=v, t0=t0, t_final=t1, n_out=201, rtol=1e-8,
                   atol=1e-11)
    assert np.abs(und.x[4] - pade[4]).max() > 100 * np.abs(steps.x[4] - pade[4]).max()


def test_frozen_loop_beyond_its_delay_margin_grows():
    """One frozen member's delay margin from its loop response, ``T* = PM / w_c`` (the
    Nyquist criterion: the delay turns the crossover by ``w_c T``): a frozen run decays
    at 0.8 T* and grows at 1.2 T* (the delayed simulation against the frequency domain)."""
    from robustyaw.design.margins import loop_response
    from robustyaw.model.vehicle import Vehicle

    t0 = 0.5
    w = np.logspace(-1, 3, 100001)
    L = np.ravel(loop_response(0.001, 0.02, 0.4, Vehicle.paper().a_psidelta(t0), 1.33,
                               0.2, w))
    i = np.nonzero(np.diff(np.sign(np.abs(L) - 1.0)))[0]
    assert i.size == 1
    t_star = np.angle(-L[i[0]]) / w[i[0]]
    assert 0.1 < t_star < 0.2
    peaks = []
    for f in (0.8, 1.2):
        r = simulate_batch(1.33, 0.2, 0.001, 0.02, 0.4, t0=t0, t_final=t0 + 30.0, dt=2e-3,
                           freeze_at=t0, disturbances=False, loop_delay=f * t_star)
        n = r.t.size // 4
        peaks.append((np.abs(r.x[0, 2, n:2 * n]).max(), np.abs(r.x[0, 2, -n:]).max()))
    assert peaks[0][1] < 0.8 * peaks[0][0]          # decays
    assert peaks[1][1] > 1.25 * peaks[1][0]         # grows


def test_delay_line_and_bad_delays():
    h, T = 0.01, 0.025
    line = DelayLine(T, h, np.array([[1.0], [2.0]]))
    for k in range(1, 6):
        line.push(k, np.array([[1.0 + k], [2.0]]))
    # t_5 - T = t_2.5: halfway between steps 2 and 3 (values 3 and 4)
    assert line.at(5)[0, 0] == pytest.approx(3.5)
    assert line.at(2)[0, 0] == 1.0                       # before t0: the initial value
    assert delayed_step_count(0.4, 1e-4, 0.0) == 4000
    assert 0.4 / delayed_step_count(0.4, 0.1, 0.03) <= 0.03
    assert loop_delay_of(Scenario.paper()) == 0.0
    for bad in (-0.01, float("nan"), "x"):
        with pytest.raises(ModelError, match="loop_delay"):
            simulate_batch(*PAPER, **SPAN, loop_delay=bad)


def test_monte_carlo_and_search_run_the_delayed_loop():
    """The scenario's loop delay reaches the Monte Carlo and the worst-case search: their
    runs are the delayed ones (the same integrator called directly)."""
    from robustyaw.sim.montecarlo import monte_carlo
    from robustyaw.sim.worst import _figures

    sc = Scenario.from_toml("examples/scenarios/other_vehicle_delay.toml")
    assert loop_delay_of(sc) == 0.03
    t0, t1 = sc.simulation_span
    mc = monte_carlo(2.0, 0.5, sc, n=8, dt=1e-3)
    d = mc.samples
    direct = simulate_batch(2.0, 0.5, d[:, 0], d[:, 1], d[:, 2], vehicle=sc.vehicle, t0=t0,
                            t_final=t1, dt=1e-3, loop_delay=0.03)
    assert np.array_equal(mc.delta_abs_max_per_run, np.abs(direct.x[:, 4, :]).max(axis=1))
    assert mc.to_dict()["loop_delay_s"] == 0.03
    plain = simulate_batch(2.0, 0.5, d[:, 0], d[:, 1], d[:, 2], vehicle=sc.vehicle, t0=t0,
                           t_final=t1, dt=1e-3)
    assert not np.allclose(mc.delta_abs_max_per_run, np.abs(plain.x[:, 4, :]).max(axis=1))
    members = np.column_stack([d[:2], np.zeros((2, 2))])
    fig = _figures(2.0, 0.5, members, sc, (t0, t1), 1e-3)
    ext = simulate_extremes(2.0, 0.5, d[:2, 0], d[:2, 1], d[:2, 2], vehicle=sc.vehicle, t0=t0,
                            t_final=t1, dt=1e-3, loop_delay=0.03)
    assert np.array_equal(fig[:, 0], ext.delta_abs_max)

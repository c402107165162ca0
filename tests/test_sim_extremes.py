"""The chain back-substitution of the trapezoidal step against a dense 7 x 7 solve, and
simulate_extremes against simulate_batch and Radau."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw import ModelError
from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.model.vehicle import Vehicle
from robustyaw.sim.integrate import simulate, simulate_batch, simulate_extremes


def dense_trapezoid(kp, kd, tau1, tau2, zeta, dt, t_final=0.7, vehicle=None):
    """The textbook rule (I - h/2 A_{k+1}) x_{k+1} = (I + h/2 A_k) x_k + h/2 (f_k + f_{k+1})
    with numpy's dense solve, A(t) assembled here from eq. (20) (psi-delta block from the
    family, z channel written out)."""
    v = vehicle or Vehicle.paper()

    def A(t):
        M = np.zeros((7, 7))
        M[2:, 2:] = closed_loop_matrix(tau1, tau2, zeta, v.a_psidelta(t), kp, kd)
        M[0, 1] = 1.0
        M[1, 2] = v.a_zpsi(t)
        M[1, 4] = v.a_zdelta(t)
        return M

    def f(t):
        out = np.zeros(7)
        out[1], out[3] = v.F_z(t), v.M_z(t)
        return out

    n = int(round(t_final / dt))
    h = t_final / n
    x = np.zeros(7)
    x[2], x[3] = v.psi0, v.psi_rate0
    xs = [x]
    for k in range(n):
        t, tn = k * h, (k + 1) * h
        rhs = x + 0.5 * h * (A(t) @ x + f(t) + f(tn))
        x = np.linalg.solve(np.eye(7) - 0.5 * h * A(tn), rhs)
        xs.append(x)
    return np.array(xs).T


@settings(max_examples=8, deadline=None)
@given(kp=st.floats(0.0, 20.0), kd=st.floats(0.0, 3.0), tau1=st.floats(0.001, 0.05),
       tau2=st.floats(0.005, 0.06), zeta=st.floats(0.05, 0.9))
def test_chain_step_equals_dense_solve(kp, kd, tau1, tau2, zeta):
    ref = dense_trapezoid(kp, kd, tau1, tau2, zeta, dt=2e-3)
    b = simulate_batch(kp, kd, tau1, tau2, zeta, dt=2e-3, store_every=1, t0=0.0, t_final=0.7)
    scale = np.abs(ref).max(axis=1, keepdims=True) + 1e-300
    assert np.all(np.abs(b.x[0] - ref) <= 1e-9 * scale)


def test_extremes_equal_batch_trajectory_figures():
    args = ([1.33, 1.0, 5.0], [0.2, 0.1, 1.5], [0.001, 0.01, 0.004], [0.02, 0.01, 0.03],
            [0.4, 0.1, 0.2])
    b = simulate_batch(*args, dt=2e-4, store_every=1, t0=0.3, t_final=0.7)
    e = simulate_extremes(*args, dt=2e-4, t0=0.3, t_final=0.7)
    assert np.allclose(e.delta_rate_abs_max, np.abs(b.x[:, 5]).max(axis=1), rtol=0, atol=1e-15)
    assert np.allclose(e.delta_abs_max, np.abs(b.x[:, 4]).max(axis=1), rtol=0, atol=1e-15)
    assert np.allclose(e.psi_final, b.x[:, 2, -1], rtol=0, atol=1e-15)
    iae = np.trapezoid(np.abs(b.x[:, 2]), b.t, axis=1)
    assert np.allclose(e.psi_abs_integral, iae, rtol=1e-12)


def test_extremes_match_radau_on_the_paper_case():
    # Paper section 6 case; Radau IIA at tight tolerance, dense output every 0.1 ms.
    ref = simulate(1.33, 0.2, 0.001, 0.02, 0.4, n_out=7001, t0=0.0, t_final=0.7)
    e = simulate_extremes(1.33, 0.2, 0.001, 0.02, 0.4, dt=1e-4, t0=0.0, t_final=0.7)
    assert e.delta_abs_max[0] == pytest.approx(np.abs(ref.delta).max(), abs=1e-5)
    assert e.psi_final[0] == pytest.approx(ref.psi[-1], abs=1e-6)


def test_extremes_reject_bad_actuator():
    with pytest.raises(ModelError, match="tau1"):
        simulate_extremes(1.0, 0.1, -0.001, 0.02, 0.4, t0=0.3, t_final=0.7)

"""Time-varying simulation of the yaw plane with the steering machine (paper eq. 20).

State ``x = (z, z', psi, psi', delta, delta', delta'')`` (m, m/s, rad, rad/s, rad,
rad/s, rad/s^2)::

    z''  = a_zpsi(t) psi + a_zdelta(t) delta + F_z(t)
    psi'' = a_psidelta(t) delta + M_z(t)
    tau1 tau2^2 delta''' + (2 zeta tau1 tau2 + tau2^2) delta'' + (tau1 + 2 zeta tau2) delta'
        + delta = Kp psi + Kd psi'

The coefficients are the polynomials of eq. (15). Every function takes its span
``[t0, t_final]`` explicitly (no default): the study passes the scenario's
:attr:`~robustyaw.model.scenario.Scenario.simulation_span` (the burn window, where the
coefficients were fitted), with the vehicle's initial state applied at ``t0``. The paper's
own set-up (0 to 0.7 s from t = 0, which extrapolates the fit before 0.3 s) is
reproduced only in :mod:`robustyaw.reproduction.paper`. Two integrators:

* :func:`simulate`: one run with SciPy's implicit Radau IIA (stiff-capable; the
  actuator pole at -1/tau1 reaches -1000 1/s) with tight tolerances;
* :func:`simulate_batch`: many runs at once with the A-stable implicit trapezoidal
  rule on a fixed step, all runs at once, each step's implicit solve done by
  back-substitution along the loop matrix's chain structure (the
  Monte Carlo engine). Cross-checked against :func:`simulate` in the tests.

References
----------
Source paper, section 6, eq. (20), Figs. 15-16 (published: delta in [-0.015, 0.081]
rad for Kp = 1.33, Kd = 0.2, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from robustyaw.errors import ModelError
from robustyaw.family.frozen import (
    actuator_coefficients,
    check_actuator_arrays,
    closed_loop_matrix,
    closed_loop_matrix_of,
)
from robustyaw.model.vehicle import Vehicle
from robustyaw.sim.delayed import DelayLine, check_loop_delay, delayed_step_count, simulate_steps
from robustyaw.sim.result import STATES, SimulationResult, limit_label
from robustyaw.validation import finite_float, positive_float

__all__ = ["SimulationResult", "STATES", "limit_label", "simulate", "simulate_batch",
           "BatchSimulation", "simulate_extremes", "BatchExtremes"]

def _system(vehicle: Vehicle, tau1, tau2, zeta, kp, kd, t, freeze_at, q=None):
    """A(t) (..., 7, 7) of eq. (20) for arrays of runs (``q``: the actuator coefficients
    of :func:`robustyaw.family.frozen.actuator_coefficients`, when already computed).

    The (psi, psi', delta, delta', delta'') block is the frozen-time closed loop of
    :func:`robustyaw.family.frozen.closed_loop_matrix` at a = a_psidelta(t); the z channel is a
    double integrator driven by psi and delta.
    """
    tt = t if freeze_at is None else freeze_at
    if q is None:
        q = actuator_coefficients(tau1, tau2, zeta)
    loop = closed_loop_matrix_of(q, vehicle.a_psidelta(tt), kp, kd)
    A = np.zeros(loop.shape[:-2] + (7, 7))
    A[..., 2:, 2:] = loop
    A[..., 0, 1] = 1.0
    A[..., 1, 2] = vehicle.a_zpsi(tt)
    A[..., 1, 4] = vehicle.a_zdelta(tt)
    return A


def _forcing(vehicle: Vehicle, t, freeze_at, disturbances: bool) -> np.ndarray:
    f = np.zeros(7)
    if disturbances:
        tt = t if freeze_at is None else freeze_at
        f[1] = vehicle.F_z(tt)
        f[3] = vehicle.M_z(tt)
    return f


def _initial_state(vehicle: Vehicle, x0) -> np.ndarray:
    if x0 is None:
        x = np.zeros(7)
        x[2] = vehicle.psi0
        x[3] = vehicle.psi_rate0
        return x
    x = np.asarray(x0, dtype=float)
    if x.shape != (7,) or not np.all(np.isfinite(x)):
        raise ModelError(f"`x0` must be 7 finite numbers {STATES}, got {x0!r}")
    return x


def _check_common(kp, kd, t_final, t0):
    kp = finite_float(kp, "kp")
    kd = finite_float(kd, "kd")
    t0 = finite_float(t0, "t0")
    t_final = finite_float(t_final, "t_final")
    if t_final <= t0:
        raise ModelError(f"`t_final` must be > `t0` = {t0}, got {t_final}")
    return kp, kd, t_final, t0


def simulate(
    kp: float,
    kd: float,
    tau1: float,
    tau2: float,
    zeta: float,
    *,
    vehicle: Vehicle | None = None,
    t0: float,
    t_final: float,
    disturbances: bool = True,
    x0=None,
    freeze_at: float | None = None,
    delta_limit: float | None = None,
    n_out: int = 1401,
    rtol: float = 1e-8,
    atol: float = 1e-11,
    loop_delay: float = 0.0,
) -> SimulationResult:
    """Simulate eq. (20) for one gain pair and one steering machine (Radau IIA).

    Parameters
    ----------
    kp, kd : float
        PD gains (rad/rad, rad/(rad/s)).
    tau1, tau2 : float
        Steering-machine time constants (s), > 0.
    zeta : float
        Steering-machine damping, > 0.
    vehicle : Vehicle, optional
        Defaults to :meth:`Vehicle.paper`.
    t0, t_final : float
        Time span (s), no default: the scenario's ``simulation_span``.
    disturbances : bool
        Include F_z(t), M_z(t).
    x0 : array_like of 7, optional
        Initial state at ``t0``; default the vehicle's (psi0, psi_rate0, all else 0).
    freeze_at : float, optional
        Evaluate every coefficient at this fixed instant instead (frozen-time LTI
        simulation, used to display a frozen-time witness): solved exactly by the
        matrix exponential, ``rtol`` and ``atol`` unused.
    delta_limit : float, optional
        Limit (rad) drawn and checked; default the vehicle's.
    n_out : int
        Number of output samples.
    loop_delay : float
        The flight computer's latency ``T`` (s): the PD command applied ``T`` late, a
        delay-differential equation solved by the method of steps
        (:func:`robustyaw.sim.delayed.simulate_steps`, also with ``freeze_at``); 0: the
        undelayed loop.

    Examples
    --------
    The paper's gains and actuator on its burn window (the paper's own 0-0.7 s run is in
    :mod:`robustyaw.reproduction.paper`):

    >>> t0, t1 = (0.3, 0.7)                       # Scenario.paper().simulation_span
    >>> r = simulate(1.33, 0.2, 0.001, 0.02, 0.4, t0=t0, t_final=t1)
    >>> r.t_span, bool(0.07 < r.delta_max < 0.09)
    ((0.3, 0.7), True)
    """
    vehicle = vehicle or Vehicle.paper()
    kp, kd, t_final, t0 = _check_common(kp, kd, t_final, t0)
    check_actuator_arrays(tau1, tau2, zeta)
    x = _initial_state(vehicle, x0)
    q = actuator_coefficients(tau1, tau2, zeta)    # once, not at every right-hand side

    def rhs(t, y):
        return _system(vehicle, tau1, tau2, zeta, kp, kd, t, freeze_at, q) @ y + _forcing(
            vehicle, t, freeze_at, disturbances)

    def jac(t, y):
        return _system(vehicle, tau1, tau2, zeta, kp, kd, t, freeze_at, q)

    t_eval = np.linspace(t0, t_final, int(n_out))
    delay = check_loop_delay(loop_delay)
    if delay > 0.0:
        y = simulate_steps(lambda t: _system(vehicle, tau1, tau2, zeta, kp, kd, t, freeze_at, q),
                           lambda t: _forcing(vehicle, t, freeze_at, disturbances), x, t0,
                           t_final, delay, t_eval, rtol=rtol, atol=atol)
        t_out, integrator = t_eval, "scipy Radau IIA, method of steps (delayed command)"
    elif freeze_at is not None:  # time-invariant: the exact flow, no integrator
        t_out, y = t_eval, _frozen_flow(_system(vehicle, tau1, tau2, zeta, kp, kd, t0,
                                                freeze_at),
                                        _forcing(vehicle, t0, freeze_at, disturbances), x,
                                        t_eval)
        integrator = "matrix exponential (exact flow of the frozen system)"
    else:
        sol = solve_ivp(rhs, (t0, t_final), x, method="Radau", jac=jac, t_eval=t_eval,
                        rtol=rtol, atol=atol)
        if not sol.success:
            raise ModelError(f"integration failed: {sol.message}")
        t_out, y, integrator = sol.t, sol.y, "scipy Radau IIA"
    params = {"kp": kp, "kd": kd, "tau1": float(tau1), "tau2": float(tau2),
              "zeta": float(zeta), "disturbances": disturbances, "freeze_at": freeze_at,
              "integrator": integrator, "rtol": rtol, "atol": atol, "loop_delay": delay}
    limit = vehicle.delta_limit if delta_limit is None else positive_float(delta_limit,
                                                                             "delta_limit")
    return SimulationResult(t_out, y, params, limit)


def _frozen_flow(A: np.ndarray, f: np.ndarray, x0: np.ndarray, t: np.ndarray) -> np.ndarray:
    """States (7, n) of x' = A x + f (constant A, f) at the equally spaced times ``t``.

    The augmented matrix [[A, f], [0, 0]] has the exact one-step flow expm(h M); the
    samples are its powers applied to (x0, 1), one 8 x 8 product per sample.
    """
    from scipy.linalg import expm

    m = np.zeros((8, 8))
    m[:7, :7], m[:7, 7] = A, f
    step = expm(m * ((t[-1] - t[0]) / max(len(t) - 1, 1)))
    y = np.empty((8, len(t)))
    y[:, 0] = np.append(x0, 1.0)
    for k in range(1, len(t)):
        y[:, k] = step @ y[:, k - 1]
    return y[:7]


@dataclass(frozen=True)
class BatchSimulation:
    """Many runs of eq. (20) on one time grid: ``x`` has shape (n_runs, 7, n_t)."""

    t: np.ndarray
    x: np.ndarray
    params: np.ndarray  # (n_runs, 5): kp, kd, tau1, tau2, zeta
    info: dict[str, Any] = field(default_factory=dict)


def simulate_batch(
    kp,
    kd,
    tau1,
    tau2,
    zeta,
    *,
    vehicle: Vehicle | None = None,
    t0: float,
    t_final: float,
    dt: float = 1e-4,
    disturbances: bool = True,
    x0=None,
    freeze_at: float | None = None,
    a_error=None,
    store_every: int = 10,
    progress=None,
    loop_delay: float = 0.0,
) -> BatchSimulation:
    """Simulate many runs of eq. (20) at once (implicit trapezoidal rule, fixed step).

    The rule ``(I - h/2 A_{k+1}) x_{k+1} = (I + h/2 A_k) x_k + h/2 (f_k + f_{k+1})`` is
    A-stable, so the step is set by accuracy, not by the fast actuator pole; all runs
    share each step, solved by back-substitution (see ``_trapezoid_blocks``). Arguments
    broadcast to ``(n_runs,)``.

    Parameters
    ----------
    t0, t_final : float
        Time span (s), no default: the scenario's ``simulation_span``.
    dt : float
        Step (s). 1e-4 s keeps the engine-angle error below 1e-5 rad against Radau on
        the paper's case (tested).
    a_error : array_like, optional
        Relative error of a_psidelta per run, ``a(t) (1 + e(t))``: shape ``(n_runs,)``
        (constant) or ``(n_runs, 2)`` (``e`` linear from ``t0`` to ``t_final``).
    store_every : int
        Keep every ``store_every``-th step in the output.
    progress : callable, optional
        Called as ``progress(fraction_done)`` about a hundred times.
    loop_delay : float
        The PD command applied ``T`` (s) late (:class:`robustyaw.sim.delayed.DelayLine`;
        the step is then at most ``T``); 0: the undelayed loop.

    Examples
    --------
    >>> t0, t1 = (0.3, 0.7)                       # Scenario.paper().simulation_span
    >>> b = simulate_batch([1.33, 1.33], 0.2, [0.001, 0.01], 0.02, 0.4, t0=t0, t_final=t1)
    >>> b.x.shape[:2], b.info["t_span"]
    ((2, 7), (0.3, 0.7))
    """
    vehicle = vehicle or Vehicle.paper()
    blocks = _trapezoid_blocks(vehicle, kp, kd, tau1, tau2, zeta, t0, t_final, dt,
                               disturbances, x0, freeze_at, a_error, loop_delay)
    n_steps, h, kp, kd, tau1, tau2, zeta = next(blocks)
    store = list(range(0, n_steps + 1, max(1, int(store_every))))
    if store[-1] != n_steps:
        store.append(n_steps)
    kept = np.array(store)
    out = np.empty((kp.shape[0], 7, len(store)))
    out[:, :, 0] = next(blocks).T
    tick = max(1, n_steps // 100)
    for k0, xs in blocks:
        m = xs.shape[0]
        sel = np.flatnonzero((kept >= k0) & (kept < k0 + m))
        if sel.size:
            out[:, :, sel] = xs[kept[sel] - k0].transpose(2, 1, 0)
        if progress is not None:
            for k in range(k0 + (-k0) % tick, k0 + m, tick):
                progress(k / n_steps)
    t_out = t0 + np.array(store) * h
    params = np.stack([kp, kd, tau1, tau2, zeta], axis=1)
    return BatchSimulation(t_out, out, params,
                           {"integrator": "implicit trapezoidal", "dt": h,
                            "t_span": (float(t0), float(t_final)),
                            "disturbances": disturbances, "freeze_at": freeze_at,
                            "loop_delay": float(loop_delay)})


def _a_error(a_error, n: int, ts, t0: float, t_final: float):
    """Per-run factor ``1 + e(t)`` of a_psidelta, shape (n_steps + 1, n), or None."""
    if a_error is None:
        return None
    e = np.asarray(a_error, dtype=float)
    if e.ndim == 1:
        e = np.stack([e, e], axis=1)
    if e.shape != (n, 2) or not np.all(np.isfinite(e)) or np.any(np.abs(e) >= 1.0):
        raise ModelError(f"`a_error` must have shape ({n},) or ({n}, 2) with |e| < 1, "
                         f"got shape {e.shape}")
    s = ((ts - t0) / (t_final - t0))[:, None]
    return 1.0 + e[:, 0] * (1.0 - s) + e[:, 1] * s


def _trapezoid_blocks(vehicle, kp, kd, tau1, tau2, zeta, t0, t_final, dt, disturbances, x0,
                      freeze_at, a_error=None, loop_delay=0.0, z_channel=True):
    """Validate, then yield ``(n_steps, h, kp, kd, tau1, tau2, zeta)``, the initial state
    ``x_0`` (7, n_runs) and blocks ``(k, xs)``: ``xs[j]`` (7, n_runs) is ``x_{k+j}``.

    The implicit trapezoidal rule shared by :func:`simulate_batch` and
    :func:`simulate_extremes`. The psi-delta loop matrix (from
    :func:`robustyaw.family.frozen.closed_loop_matrix`) is a chain: row i < 4 has one
    entry, at column i + 1, and only ``a_psidelta(t)`` changes in time, so each step's
    solve ``(I - h/2 A_{k+1}) x_{k+1} = r`` is one back-substitution along the chain,
    O(n_runs). The z channel does not feed back and is the trapezoidal rule on
    ``z'' = a_zpsi psi + a_zdelta delta + F_z``, explicit once psi and delta are known:
    it is filled in per block, over all its steps at once (NaN with ``z_channel=False``).
    The result is the rule's exact solution (it equals the dense 7 x 7 solve to rounding).
    With a loop delay ``T`` the command terms of the last row (psi, psi') are read from a
    :class:`~robustyaw.sim.delayed.DelayLine` at ``t - T`` (known before the step, as the
    step is at most ``T``), so they leave the implicit solve and its pivot.

    Each step is a fixed sequence of in-place operations on preallocated rows (the
    products of the explicit half stacked over the chain), every sum in the order of
    the rule's formula, so the blocks do not change a single rounding. The yielded block
    is a buffer reused by the next one: read it before asking for more.
    """
    _, _, t_final, t0 = _check_common(0.0, 0.0, t_final, t0)
    h = positive_float(dt, "dt")
    kp, kd, tau1, tau2, zeta = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(v, dtype=float)) for v in (kp, kd, tau1, tau2, zeta)))
    if not (np.all(np.isfinite(kp)) and np.all(np.isfinite(kd))):
        raise ModelError("`kp` and `kd` must be finite")
    check_actuator_arrays(tau1, tau2, zeta)
    delay = check_loop_delay(loop_delay)
    n_steps = delayed_step_count(t_final - t0, h, delay)
    h = (t_final - t0) / n_steps
    yield n_steps, h, kp, kd, tau1, tau2, zeta
    c = 0.5 * h
    n = kp.shape[0]
    x_init = np.broadcast_to(_initial_state(vehicle, x0), (n, 7)).T.copy()
    yield x_init
    sup, last = _chain_rows(vehicle, tau1, tau2, zeta, kp, kd, t0 if freeze_at is None
                            else freeze_at)
    sup, last = sup.T, last.T  # (4, n), (5, n); only sup[1] = a(t) varies in time

    ts = t0 + h * np.arange(n_steps + 1)
    tt = ts if freeze_at is None else np.full_like(ts, freeze_at)
    a_t, azp_t, azd_t = (np.broadcast_to(f(tt), ts.shape)
                         for f in (vehicle.a_psidelta, vehicle.a_zpsi, vehicle.a_zdelta))
    factor = _a_error(a_error, n, ts, t0, t_final)
    a_t = a_t[:, None] * factor if factor is not None else a_t[:, None]  # (n_steps + 1, 1|n)
    zero = np.zeros_like(ts)
    fz_t = np.broadcast_to(vehicle.F_z(tt), ts.shape) if disturbances else zero
    mz_t = np.broadcast_to(vehicle.M_z(tt), ts.shape) if disturbances else zero
    # step-independent products: c * (chain entries), c * (last row), and the pivot
    # 1 - c A44 - sum_i c A4i G_i with G_3 = c A34, G_2 = c A23 G_3, G_1 = c a G_2,
    # G_0 = c A01 G_1 = pivot_const - a * pivot_a
    s0, s2, s3 = c * sup[0], c * sup[2], c * sup[3]
    lrow = c * last
    l0, l1, l2, l3, l4 = lrow
    g3 = s3
    g2 = s2 * g3
    pivot_const = 1.0 - l4 - l3 * g3 - l2 * g2
    pivot_a = c * g2 * (l1 + l0 * s0)
    line = DelayLine(delay, h, x_init[2:4]) if delay > 0.0 else None
    if line is not None:            # the command is explicit: not in the implicit solve
        pivot_a = np.zeros_like(pivot_a)
    ca_t = c * a_t                                   # c a(t_k), (n_steps + 1, 1|n)
    cm_t = c * (mz_t[:-1] + mz_t[1:])                # c (M_z(t_{k-1}) + M_z(t_k)), step k
    # preallocated rows: x (chain state), e = (r0, r1, r2, r3, R2, R1, R0), products
    e = np.empty((7, n))
    scale = np.empty((4, n))                         # (s0, c a_{k-1}, s2, s3)
    scale[0], scale[2], scale[3] = s0, s2, s3
    prod4, terms, sums, tmp = np.empty((4, n)), np.empty((10, n)), np.empty((10, n)), np.empty(n)
    num = sums[9]
    few = n <= 64
    lrev = np.stack([l3, l2, l1, l0])                # multiplies (r3, R2, R1, R0) = e[3:]
    r0, r1, r2, r3, big_r2, big_r1, big_r0 = e
    e_lo, e_hi, t_first, t_mid, t_last = e[:4], e[3:], terms[0], terms[1:6], terms[6:]
    scale_a = scale[1]
    block = max(1, min(256, (1 << 17) // (7 * n)))  # a block of states stays in cache
    xs = np.full((block, 7, n), np.nan)

    def views(X):   # the rows and slices a step reads or writes, made once per buffer
        return X, X[1:], X[:4], X[4], X[3], X[2], X[1], X[0]

    rows = [views(xs[j, 2:]) for j in range(block)]
    carry = x_init[2:].copy()                        # the chain state before the block
    cur = views(carry)
    ca_rows, cm_list = list(ca_t), cm_t.tolist()
    z = x_init[:2].copy()                            # (z, z') at the step before the block
    prev_psi, prev_delta = x_init[2].copy(), x_init[4].copy()
    for k0 in range(1, n_steps + 1, block):
        m = min(block, n_steps + 1 - k0)
        piv = list(pivot_const - a_t[k0:k0 + m] * pivot_a)     # (m, n)
        for j in range(m):
            k = k0 + j
            x, x_hi, x_lo, d_acc = cur[:4]
            y, _, _, y4, y3, y2, y1, y0 = nxt = rows[j]
            ca_n = ca_rows[k]
            # explicit half of the loop: r = x + c (A_k x + f_k + f_n)
            scale_a[...] = ca_rows[k - 1]
            np.multiply(scale, x_hi, out=prod4)
            np.add(x_lo, prod4, out=e_lo)
            np.add(r1, cm_list[k - 1], out=r1)
            np.multiply(s2, r3, out=tmp)
            np.add(r2, tmp, out=big_r2)
            if line is None:
                # num = r4 + l3 r3 + l2 R2 + l1 R1 + l0 R0 (y_i = R_i + G_i y_4) with
                # r4 = d_acc + l0 p + l1 p' + l2 d + l3 d' + l4 d'': the ten terms summed
                # left to right (add.accumulate is sequential)
                np.copyto(t_first, d_acc)
                np.multiply(lrow, x, out=t_mid)
                np.multiply(ca_n, big_r2, out=tmp)
                np.add(r1, tmp, out=big_r1)
                np.multiply(s0, big_r1, out=tmp)
                np.add(r0, tmp, out=big_r0)
                np.multiply(lrev, e_hi, out=t_last)
                if few:             # one call for the running sum (slow for wide rows)
                    np.add.accumulate(terms, axis=0, out=sums)
                else:
                    np.add(terms[0], terms[1], out=num)
                    for i in range(2, 10):
                        np.add(num, terms[i], out=num)
            else:                   # the command at t_{k-1} - T and t_k - T, both known
                (pk, rk), (pn, rn) = line.at(k - 1), line.at(k)
                d, d_rate = x[2], x[3]
                num[:] = (d_acc + l0 * (pk + pn) + l1 * (rk + rn) + l2 * d + l3 * d_rate
                          + l4 * d_acc + l3 * r3 + l2 * big_r2)
            np.divide(num, piv[j], out=y4)
            np.multiply(s3, y4, out=tmp)
            np.add(r3, tmp, out=y3)
            np.multiply(s2, y3, out=tmp)
            np.add(r2, tmp, out=y2)
            np.multiply(ca_n, y2, out=tmp)
            np.add(r1, tmp, out=y1)
            np.multiply(s0, y1, out=tmp)
            np.add(r0, tmp, out=y0)
            cur = nxt
            if line is not None:
                line.push(k, y[:2])
        np.copyto(carry, xs[m - 1, 2:])
        cur = views(carry)
        if z_channel:   # z'' = a_zpsi psi + a_zdelta delta + F_z (trapezoidal, explicit)
            psi = np.concatenate([prev_psi[None], xs[:m, 2]])
            delta = np.concatenate([prev_delta[None], xs[:m, 4]])
            sl = slice(k0 - 1, k0 + m)
            acc = azp_t[sl, None] * psi + azd_t[sl, None] * delta + fz_t[sl, None]
            inc = c * (acc[:-1] + acc[1:])
            np.add(z[1], inc[0], out=xs[0, 1])
            for j in range(1, m):
                np.add(xs[j - 1, 1], inc[j], out=xs[j, 1])
            inc = c * (np.concatenate([z[1][None], xs[:m - 1, 1]]) + xs[:m, 1])
            np.add(z[0], inc[0], out=xs[0, 0])
            for j in range(1, m):
                np.add(xs[j - 1, 0], inc[j], out=xs[j, 0])
            z = xs[m - 1, :2].copy()
            prev_psi, prev_delta = xs[m - 1, 2].copy(), xs[m - 1, 4].copy()
        yield k0, xs[:m]


@dataclass(frozen=True)
class BatchExtremes:
    """Figures of many runs without their trajectories (for design searches).

    Attributes
    ----------
    delta_abs_max : numpy.ndarray, shape (n_runs,)
        max over every step of |delta| (rad).
    psi_final : numpy.ndarray, shape (n_runs,)
        psi at ``t_final`` (rad).
    delta_rate_abs_max : numpy.ndarray, shape (n_runs,)
        max over every step of |delta'| (rad/s).
    psi_abs_integral : numpy.ndarray, shape (n_runs,)
        Integral of |psi| over the span (rad s), trapezoidal.
    params : numpy.ndarray, shape (n_runs, 5)
        kp, kd, tau1, tau2, zeta.
    info : dict
        Integrator, step and span.
    """

    delta_abs_max: np.ndarray
    psi_final: np.ndarray
    psi_abs_integral: np.ndarray
    params: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)
    delta_rate_abs_max: np.ndarray | None = None


def _chain_rows(vehicle, tau1, tau2, zeta, kp, kd, t):
    """Entries of the psi-delta loop matrix: super-diagonal (n, 4) and last row (n, 5).

    Taken from :func:`robustyaw.family.frozen.closed_loop_matrix`; its chain structure
    (row i < 4 has one entry, at column i + 1) is checked, not assumed.
    """
    A = closed_loop_matrix(tau1, tau2, zeta, vehicle.a_psidelta(t), kp, kd)
    sup = np.stack([A[:, i, i + 1] for i in range(4)], axis=1)
    mask = np.zeros((5, 5), bool)
    mask[np.arange(4), np.arange(1, 5)] = True
    mask[4] = True
    if np.any(A[:, ~mask] != 0.0):
        raise ModelError("internal: the closed-loop matrix lost its chain structure")
    return sup, A[:, 4, :].copy()


def simulate_extremes(
    kp,
    kd,
    tau1,
    tau2,
    zeta,
    *,
    vehicle: Vehicle | None = None,
    t0: float,
    t_final: float,
    dt: float = 2e-4,
    disturbances: bool = True,
    x0=None,
    a_error=None,
    loop_delay: float = 0.0,
) -> BatchExtremes:
    """Peak |delta| and |delta'| (every step), final psi and integral of |psi| of many runs.

    The same integrator as :func:`simulate_batch` (the trajectories agree step by step),
    but only running figures are kept, so tens of thousands of runs fit in memory.
    Arguments broadcast to ``(n_runs,)``; ``t0``, ``t_final``, ``a_error`` and
    ``loop_delay`` as in :func:`simulate_batch`.

    Examples
    --------
    >>> t0, t1 = (0.3, 0.7)                       # Scenario.paper().simulation_span
    >>> e = simulate_extremes(1.33, 0.2, 0.001, 0.02, 0.4, t0=t0, t_final=t1)
    >>> bool(0.07 < e.delta_abs_max[0] < 0.09), e.info["t_span"]
    (True, (0.3, 0.7))
    """
    vehicle = vehicle or Vehicle.paper()
    blocks = _trapezoid_blocks(vehicle, kp, kd, tau1, tau2, zeta, t0, t_final, dt,
                               disturbances, x0, None, a_error, loop_delay, z_channel=False)
    n_steps, h, kp, kd, tau1, tau2, zeta = next(blocks)
    x = next(blocks)
    peak = np.abs(x[4])
    rate = np.abs(x[5])
    psi_prev = np.abs(x[2])
    integral = np.zeros_like(peak)
    half = 0.5 * h
    psi_final = x[2].copy()
    for _, xs in blocks:         # maxima in any order; the integral step by step, in order
        np.maximum(peak, np.abs(xs[:, 4]).max(axis=0), out=peak)
        np.maximum(rate, np.abs(xs[:, 5]).max(axis=0), out=rate)
        psi = np.abs(xs[:, 2])
        terms = half * (np.concatenate([psi_prev[None], psi[:-1]]) + psi)
        for term in terms:
            integral += term
        psi_prev = psi[-1]
        psi_final = xs[-1, 2].copy()
    return BatchExtremes(peak, psi_final, integral,
                         np.stack([kp, kd, tau1, tau2, zeta], axis=1),
                         {"integrator": "implicit trapezoidal", "dt": h,
                          "t_span": (float(t0), float(t_final)),
                          "disturbances": disturbances, "loop_delay": float(loop_delay)},
                         rate)

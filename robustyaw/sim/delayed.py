"""The yaw loop with the flight computer's latency: the PD command applied ``T`` late.

With a loop delay ``T`` the steering machine is driven by the command of ``T`` seconds
ago, ``u(t) = Kp psi(t - T) + Kd psi'(t - T)``: eq. (20) becomes a delay-differential
equation (retarded, one constant delay). Before the span's start the state is the
initial one (the constant initial function ``x(t) = x(t0)`` for ``t <= t0``: the
vehicle held at its initial attitude and rate, so the command starts at its initial value).

Two integrators, both exact methods for the delay equation, not a rational approximation:

* :func:`simulate_steps`: the **method of steps** with SciPy's Radau IIA: the span is cut
  at ``t0 + T, t0 + 2T, ...`` (where the solution's derivatives may jump), and on each
  piece the delayed command is read from the previous piece's dense output, so every
  piece is an ordinary differential equation solved to the tolerances;
* :class:`DelayLine`: the history of ``(psi, psi')`` on the fixed step of the implicit
  trapezoidal rule of :func:`robustyaw.sim.integrate.simulate_batch`, read at ``t - T``
  by linear interpolation (second order, like the rule). The step is at most ``T``, so
  the delayed command of a step is known before the step (explicit in the rule).

Cross-checked in ``tests/test_delay_sim.py``: ``T = 0`` gives the undelayed runs, a
small ``T`` converges to them, and both integrators agree with each other and with a
Radau run of the loop with a Pade approximation of order 8 of the delay.

References
----------
Bellen and Zennaro, *Numerical Methods for Delay Differential Equations*, Oxford
University Press, 2003 (the method of steps, ch. 3; continuous extensions, ch. 4).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from robustyaw.errors import ModelError

__all__ = ["loop_delay_of", "check_loop_delay", "DelayLine", "simulate_steps",
           "delayed_step_count"]


def loop_delay_of(scenario) -> float:
    """The loop delay a scenario's simulations and sampled margins use (s): the upper end
    of its ``loop_delay`` interval (the worst latency), 0 without one.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> loop_delay_of(Scenario.paper())
    0.0
    """
    d = getattr(scenario, "loop_delay", None)
    return 0.0 if d is None else float(d[1])


def check_loop_delay(loop_delay) -> float:
    """A loop delay (s) as a float >= 0, or a ModelError naming it."""
    try:
        t = float(loop_delay)
    except (TypeError, ValueError):
        raise ModelError(f"`loop_delay` must be a number of seconds >= 0, got "
                         f"{loop_delay!r}") from None
    if not np.isfinite(t) or t < 0.0:
        raise ModelError(f"`loop_delay` must be a finite number of seconds >= 0, got {t!r}")
    return t


def delayed_step_count(span: float, dt: float, loop_delay: float) -> int:
    """Steps of the fixed-step rule over ``span``: the step is at most ``dt`` and, with a
    delay, at most ``loop_delay`` (so the delayed command of a step is already known)."""
    n = int(np.ceil(span / dt - 1e-9))
    if loop_delay > 0.0:
        n = max(n, int(np.ceil(span / loop_delay - 1e-9)))
        while loop_delay / (span / n) < 1.0:      # rounding: keep T / h >= 1 exactly
            n += 1
    return max(n, 1)


class DelayLine:
    """History of ``(psi, psi')`` per run on the step grid, read ``T`` back.

    ``at(k)`` is the value at ``t_k - T`` (``t_k = t0 + k h``), interpolated linearly
    between the stored steps, the initial value before ``t0``. Only the last
    ``floor(T / h) + 3`` steps are kept (a ring buffer), so memory does not grow with
    the span. Requires ``T >= h``: ``at(k)`` then needs steps up to ``k - 1`` only.
    """

    def __init__(self, delay: float, h: float, initial: np.ndarray):
        self.lag = float(delay) / float(h)
        if self.lag < 1.0:
            raise ModelError(f"internal: the step {h!r} s exceeds the loop delay {delay!r} s")
        self.initial = np.array(initial, dtype=float)         # (2, n_runs)
        self.size = int(np.floor(self.lag)) + 3
        self.buf = np.empty((self.size,) + self.initial.shape)
        self.buf[0] = self.initial
        self.newest = 0
        i = int(np.floor(-self.lag + 1e-12))
        self.offset, self.weight = i, max(-self.lag - i, 0.0)   # s_k = k + offset + weight

    def push(self, k: int, value: np.ndarray) -> None:
        """Store the value ``(psi, psi')`` of step ``k`` (steps in order)."""
        self.buf[k % self.size] = value
        self.newest = k

    def _value(self, i: int) -> np.ndarray:
        if i <= 0:
            return self.initial
        if i > self.newest or self.newest - i >= self.size:
            raise ModelError(f"internal: step {i} is not in the delay line")
        return self.buf[i % self.size]

    def at(self, k: int) -> np.ndarray:
        """``(psi, psi')`` at ``t_k - T``, shape (2, n_runs)."""
        i = k + self.offset
        if self.weight <= 1e-12:
            return self._value(i)
        return (1.0 - self.weight) * self._value(i) + self.weight * self._value(i + 1)


def simulate_steps(system, forcing, x0: np.ndarray, t0: float, t_final: float,
                   loop_delay: float, t_eval: np.ndarray, *, rtol: float, atol: float):
    """The delayed loop by the method of steps (Radau IIA on each piece of length ``T``).

    Parameters
    ----------
    system : callable
        ``system(t)``: the (7, 7) matrix of eq. (20) at ``t``, the command included.
    forcing : callable
        ``forcing(t)``: the (7,) disturbance vector.
    x0, t0, t_final, t_eval : initial state, span and output times.
    loop_delay : float
        ``T > 0`` (s).

    Returns
    -------
    numpy.ndarray, shape (7, len(t_eval))
    """
    T = float(loop_delay)
    x0 = np.asarray(x0, dtype=float)

    def split(t):
        A = system(t)
        cmd = A[6, 2:4].copy()          # the command's psi, psi' entries (delta'' row)
        A = A.copy()
        A[6, 2:4] = 0.0
        return A, cmd

    pieces: list = []                   # dense solutions of the pieces done
    ends: list = []                     # their right ends

    def history(t):
        if t <= t0:
            return x0[2:4]
        # t - T lies in a finished piece (the pieces are at most T long); a point past
        # the last end by rounding is read at that end
        i = min(int(np.searchsorted(ends, t)), len(ends) - 1)
        return pieces[i](min(t, ends[-1]))[2:4]

    n_pieces = int(np.ceil((t_final - t0) / T - 1e-9))
    a, x = t0, x0
    for j in range(n_pieces):
        b = t_final if j == n_pieces - 1 else min(t0 + (j + 1) * T, t_final)

        def rhs(t, y):
            A, cmd = split(t)
            return A @ y + forcing(t) + np.r_[np.zeros(6), cmd @ history(t - T)]

        sol = solve_ivp(rhs, (a, b), x, method="Radau", jac=lambda t, y: split(t)[0],
                        dense_output=True, rtol=rtol, atol=atol)
        if not sol.success:
            raise ModelError(f"integration failed on [{a:g}, {b:g}] s: {sol.message}")
        pieces.append(sol.sol)
        ends.append(b)
        a, x = b, sol.y[:, -1]
    t_eval = np.asarray(t_eval, dtype=float)
    which = np.minimum(np.searchsorted(ends, t_eval), len(ends) - 1)
    out = np.empty((x0.size, t_eval.size))
    for i in np.unique(which):
        sel = which == i
        out[:, sel] = pieces[i](t_eval[sel])
    return out

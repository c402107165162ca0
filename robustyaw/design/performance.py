"""Worst-case time-domain figures of gain pairs over a set of steering machines.

For each gain pair ``(Kp, Kd)`` and each actuator ``(tau1, tau2, zeta)`` of a *design
set* (the 8 box corners, plus any actuator a Monte Carlo found worse), the time-varying
model of eq. (20) is simulated over the scenario's span from the vehicle's initial state
(applied at the span's start) and three figures are kept:

- the attitude-correction ratio ``|psi(t1)| / |psi(0)|`` (below 1: the yaw error was
  reduced over the span; above 1: it grew);
- the peak engine deflection ``max_t |delta(t)|`` (rad), to compare with the engine limit;
- the peak deflection rate ``max_t |delta'(t)|`` (rad/s).

The worst case over the design set is returned for every pair. Sampled evidence: the
figures hold for the simulated actuators, not for the whole box.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.sim.integrate import simulate_extremes

__all__ = ["WorstCase", "worst_case_performance"]


@dataclass(frozen=True)
class WorstCase:
    """Worst-case figures of gain pairs over a design set (arrays of shape (n_pairs,)).

    Attributes
    ----------
    kp, kd : numpy.ndarray
        The gain pairs.
    peak : numpy.ndarray
        max over the design set of max_t |delta(t)| (rad).
    ratio : numpy.ndarray
        max over the design set of |psi(t1)| / |psi(0)|.
    iae : numpy.ndarray
        max over the design set of the integral of |psi| over the span (rad s).
    peak_actuator, ratio_actuator : numpy.ndarray, shape (n_pairs, 5)
        (tau1, tau2, zeta, e0, e1) of the member that sets ``peak`` and ``ratio``
        (``e0``, ``e1``: relative error of a_psidelta at the span's ends).
    rate : numpy.ndarray
        max over the design set of max_t |delta'(t)| (rad/s).
    """

    kp: np.ndarray
    kd: np.ndarray
    peak: np.ndarray
    ratio: np.ndarray
    iae: np.ndarray
    peak_actuator: np.ndarray
    ratio_actuator: np.ndarray
    rate: np.ndarray

    def __len__(self) -> int:
        return int(self.kp.size)

    def concat(self, other: WorstCase) -> WorstCase:
        """Both sets of pairs in one (no de-duplication)."""
        return WorstCase(*(np.concatenate([getattr(self, f), getattr(other, f)])
                           for f in ("kp", "kd", "peak", "ratio", "iae", "peak_actuator",
                                     "ratio_actuator", "rate")))

    def take(self, index) -> WorstCase:
        """The pairs at ``index``."""
        return WorstCase(*(getattr(self, f)[index]
                           for f in ("kp", "kd", "peak", "ratio", "iae", "peak_actuator",
                                     "ratio_actuator", "rate")))


def worst_case_performance(
    kp,
    kd,
    actuators,
    *,
    vehicle,
    t_span: tuple[float, float],
    dt: float = 5e-4,
    max_runs: int = 20000,
    loop_delay: float = 0.0,
) -> WorstCase:
    """Worst-case correction ratio and peak |delta| of gain pairs over ``actuators``.

    Parameters
    ----------
    kp, kd : array_like
        Gain pairs (broadcast to one dimension).
    actuators : array_like, shape (m, 3) or (m, 5)
        (tau1, tau2, zeta) of the design set, optionally with the relative errors
        ``(e0, e1)`` of a_psidelta at the span's ends.
    vehicle : Vehicle
        Coefficients and initial values (``psi0`` must be non-zero).
    t_span : (float, float)
        Simulated span (s), no default: the scenario's ``simulation_span``.
    dt : float
        Integrator step (s); 5e-4 s keeps |delta| within about 1e-5 rad of the 1e-4 s
        result on the paper's case.
    loop_delay : float
        The PD command applied this late (s); the scenario's worst loop delay
        (:func:`robustyaw.sim.delayed.loop_delay_of`), 0 without one.
    max_runs : int
        Runs per batch (memory bound).

    Examples
    --------
    >>> from robustyaw.model.vehicle import Vehicle
    >>> w = worst_case_performance(1.33, 0.2, [[0.001, 0.02, 0.4]], vehicle=Vehicle.paper(),
    ...                            t_span=(0.3, 0.7))
    >>> bool(0.07 < w.peak[0] < 0.09 and w.rate[0] > 0)
    True
    """
    kp, kd = np.broadcast_arrays(np.atleast_1d(np.asarray(kp, float)).ravel(),
                                 np.atleast_1d(np.asarray(kd, float)).ravel())
    act = np.asarray(actuators, dtype=float)
    if act.ndim != 2 or act.shape[1] not in (3, 5) or act.shape[0] == 0:
        raise ModelError(f"`actuators` must have shape (m, 3) or (m, 5) with m >= 1, "
                         f"got {act.shape}")
    if act.shape[1] == 3:
        act = np.column_stack([act, np.zeros((act.shape[0], 2))])
    errs = act[:, 3:5] if np.any(act[:, 3:5]) else None
    if vehicle.psi0 == 0.0:
        raise ModelError("`vehicle.psi0` must be non-zero: the correction ratio "
                         "|psi(t1)| / |psi(0)| is undefined for a zero initial yaw error")
    n, m = kp.size, act.shape[0]
    peak = np.empty((n, m))
    ratio = np.empty((n, m))
    iae = np.empty((n, m))
    rate = np.empty((n, m))
    per = max(1, int(max_runs) // m)
    for s in range(0, n, per):
        p, d = kp[s:s + per], kd[s:s + per]
        k = p.size
        e = simulate_extremes(np.repeat(p, m), np.repeat(d, m), np.tile(act[:, 0], k),
                              np.tile(act[:, 1], k), np.tile(act[:, 2], k), vehicle=vehicle,
                              t0=t_span[0], t_final=t_span[1], dt=dt,
                              a_error=None if errs is None else np.tile(errs, (k, 1)),
                              loop_delay=loop_delay)
        peak[s:s + k] = e.delta_abs_max.reshape(k, m)
        ratio[s:s + k] = np.abs(e.psi_final).reshape(k, m) / abs(vehicle.psi0)
        iae[s:s + k] = e.psi_abs_integral.reshape(k, m)
        rate[s:s + k] = e.delta_rate_abs_max.reshape(k, m)
    ip, ir = peak.argmax(axis=1), ratio.argmax(axis=1)
    return WorstCase(kp.copy(), kd.copy(), peak.max(axis=1), ratio.max(axis=1),
                     iae.max(axis=1), act[ip], act[ir], rate.max(axis=1))

"""Worst-case dominant-mode damping of gain pairs over a sample of the frozen-time family.

Sampled evidence (box corners, an interior grid, instants across the burn and the
extremes of ``a_psidelta``), not a bound.
"""

from __future__ import annotations

import numpy as np

from robustyaw.analyses.polynomials import roots
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients

__all__ = ["worst_case_damping", "damping_map", "screening_damping"]


def _family_polys(scenario, n_grid: int = 3, n_times: int = 9):
    params = np.unique(np.vstack([
        actuator_samples(scenario.tau1, scenario.tau2, scenario.zeta, "vertices"),
        actuator_samples(scenario.tau1, scenario.tau2, scenario.zeta, "grid", n_grid),
    ]), axis=0)
    times = np.linspace(scenario.t[0], scenario.t[1], n_times)
    a = np.asarray(scenario.vehicle.a_psidelta(times))
    lo, hi = scenario.a_range
    a = np.unique(np.concatenate([a, [lo, hi]]))  # the extremes of a over the window
    p0, p1, p2 = characteristic_coefficients(params[None, :, 0], params[None, :, 1],
                                             params[None, :, 2], a[:, None])
    return p0, p1, p2


def worst_case_damping(scenario, kp, kd, *, n_grid: int = 3, n_times: int = 9):
    """Sampled worst-case dominant-mode damping and spectral abscissa for gains (vectorised).

    Returns ``(zeta_min, abscissa_max)`` arrays shaped like ``broadcast(kp, kd)``.
    For every sampled member (box corners, an ``n_grid``^3 grid, ``n_times`` instants
    plus the extremes of a) the *dominant* mode is the root with the largest real part;
    ``zeta_min`` is the smallest damping ratio ``-Re(s)/|s|`` of those dominant modes
    (the yaw mode; the actuator's own fast modes are excluded, their damping is the
    actuator's, not the controller's), ``abscissa_max`` the largest real part over all
    roots. Sampled evidence, not a bound.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> z, a = worst_case_damping(Scenario.paper(), 1.33, 0.2)
    >>> bool(0.0 < z < 0.1 and a < 0)
    True
    """
    kp, kd = np.broadcast_arrays(np.asarray(kp, float), np.asarray(kd, float))
    p0, p1, p2 = _family_polys(scenario, n_grid, n_times)
    shape = kp.shape
    flat_kp, flat_kd = kp.ravel(), kd.ravel()
    zmin = np.empty(flat_kp.size)
    amax = np.empty(flat_kp.size)
    chunk = max(1, 200000 // max(1, p0[..., 0].size))
    for s in range(0, flat_kp.size, chunk):
        k1 = flat_kp[s:s + chunk, None, None, None]
        k2 = flat_kd[s:s + chunk, None, None, None]
        r = roots(p0 + k1 * p1 + k2 * p2)
        i = np.argmax(r.real, axis=-1)[..., None]
        dom = np.take_along_axis(r, i, axis=-1)[..., 0]
        mag = np.abs(dom)
        damp = np.where(mag > 0, -dom.real / np.where(mag > 0, mag, 1.0), 1.0)
        zmin[s:s + chunk] = damp.min(axis=(1, 2))
        amax[s:s + chunk] = r.real.max(axis=(1, 2, 3))
    return zmin.reshape(shape), amax.reshape(shape)


def damping_map(scenario, n: int = 81, kp_range=None, kd_range=None, **kw):
    """Worst-case dominant damping and abscissa on an ``n`` x ``n`` grid of a gain window."""
    kp = np.linspace(*(kp_range or scenario.kp_range), n)
    kd = np.linspace(*(kd_range or scenario.kd_range), n)
    KP, KD = np.meshgrid(kp, kd)
    zmin, amax = worst_case_damping(scenario, KP, KD, **kw)
    return KP, KD, zmin, amax


def screening_damping(scenario, kp, kd) -> np.ndarray:
    """Worst dominant damping for design searches (the ``zeta_min`` of
    :func:`worst_case_damping` with a 3^3 actuator grid and a at the window's ends, middle
    and extremes).

    On 2,000 random pairs of the paper scenario it equals the 9-instant figure exactly
    (the worst damping sits at an extreme of a).
    """
    return worst_case_damping(scenario, kp, kd, n_grid=3, n_times=3)[0]

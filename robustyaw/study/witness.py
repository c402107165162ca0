"""A counter-example to robust stability: the nearest clearly unstable gain pair.

:func:`find_witness` searches a gain grid for a pair with a frozen member (box corner or
grid point at one instant of the burn) whose largest real part reaches a bound; the
report shows it outside the certified region, checked by its roots.
"""

from __future__ import annotations

import numpy as np

from robustyaw.analyses.polynomials import roots
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients

__all__ = ["find_witness"]

_CHUNK = 64  # gain pairs per batch of roots


def find_witness(scenario, kp_grid: np.ndarray, kd_grid: np.ndarray, *,
                 reference: tuple[float, float], min_abscissa: float = 1.0,
                 n_times: int = 9) -> dict | None:
    """Nearest gain pair to ``reference`` with a frozen member of spectral abscissa >= bound.

    Members: the actuator box corners and a 3-point grid, at ``n_times`` instants of the
    burn window. Gains on the window's lower edges are skipped (for the paper's window,
    Kp = 0 puts a root at s = 0 and Kd = 0 removes the rate feedback: trivial
    witnesses). Returns the gains, the member (t, tau1, tau2, zeta, a) and its roots, or
    ``None`` when every grid gain is stable for every member examined.

    Examples
    --------
    >>> from robustyaw.model.scenario import Scenario
    >>> w = find_witness(Scenario.paper(), np.linspace(0, 70, 15), np.linspace(0, 3, 7),
    ...                  reference=(1.33, 0.2))
    >>> w["abscissa"] >= 1.0
    True
    """
    params = np.unique(np.vstack([
        actuator_samples(*scenario.actuator_box, kind="vertices"),
        actuator_samples(*scenario.actuator_box, kind="grid", n=3)]), axis=0)
    times = np.linspace(scenario.t[0], scenario.t[1], n_times)
    a = np.asarray(scenario.vehicle.a_psidelta(times), dtype=float)
    p0, p1, p2 = characteristic_coefficients(params[None, :, 0], params[None, :, 1],
                                             params[None, :, 2], a[:, None])
    KP, KD = (x.ravel() for x in np.meshgrid(kp_grid, kd_grid, indexing="ij"))
    # the window's lower edges (Kp = 0 or Kd = 0 for the paper) are trivially unstable
    # (a root at s = 0, or no rate feedback): look for a witness inside the window
    interior = np.flatnonzero((KP > kp_grid.min()) & (KD > kd_grid.min()))
    span = np.array([np.ptp(kp_grid) or 1.0, np.ptp(kd_grid) or 1.0])
    dist = np.hypot((KP[interior] - reference[0]) / span[0],
                    (KD[interior] - reference[1]) / span[1])
    # nearest first (ties by grid index, as an argmin over the grid): the roots of the
    # gains beyond the first witness are never needed, so they are not computed
    order = interior[np.argsort(dist, kind="stable")]
    g = None
    for s in range(0, order.size, _CHUNK):
        idx = order[s:s + _CHUNK]
        polys = p0 + KP[idx, None, None, None] * p1 + KD[idx, None, None, None] * p2
        absc = roots(polys).real.max(axis=-1)  # (chunk, n_t, n_p)
        hit = np.flatnonzero(absc.reshape(idx.size, -1).max(axis=1) >= min_abscissa)
        if hit.size:
            g, polys_g, absc_g = int(idx[hit[0]]), polys[hit[0]], absc[hit[0]]
            break
    if g is None:
        return None
    i_t, i_p = np.unravel_index(int(np.argmax(absc_g)), absc_g.shape)
    r = roots(polys_g[i_t, i_p])
    return {"kp": float(KP[g]), "kd": float(KD[g]), "t": float(times[i_t]),
            "tau1": float(params[i_p, 0]), "tau2": float(params[i_p, 1]),
            "zeta": float(params[i_p, 2]), "a_psidelta": float(a[i_t]),
            "abscissa": float(r.real.max()), "roots": np.sort_complex(r)}

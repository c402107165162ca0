"""Sampled gain region of the delayed yaw loop (evidence): D-partition of delayed members.

For one member ``(tau1, tau2, zeta, b, T)`` of ``s^2 D(s) + b exp(-s T) (Kp + Kd s)``
a root crosses the imaginary axis at ``s = jw`` exactly when

    Kp + j w Kd = w^2 D(jw) exp(j w T) / b,

one point of the gain plane per frequency (and the line ``Kp = 0`` for ``w = 0``). The
curve and that line cut the window into faces; one root count per face (argument
principle, :func:`robustyaw.analyses.quasipolynomial.unstable_root_count`) marks the
stable ones. The sampled region is the intersection over the sampled members: the
actuator box's vertices and centre, both ends of ``b``, and the delay's ends and middle.
An outer estimate (sampled evidence, never proof); the certified part comes from
:class:`~robustyaw.region.yaw_delay_oracle.YawDelayOracle`.

References
----------
Source paper section 5 (D-partition of the yaw loop); J. Neimark (1948) and
G. Stepan, *Retarded Dynamical Systems*, Longman 1989, ch. 2 (D-subdivision for
retarded equations).
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely

from robustyaw.analyses.quasipolynomial import unstable_root_count
from robustyaw.family.delay import DelayFamily

__all__ = ["delayed_sampled_region", "delayed_members", "delayed_problem"]


def delayed_members(family: DelayFamily) -> np.ndarray:
    """Members ``(K, 5)`` of ``(tau1, tau2, zeta, b, T)``: vertices and centre of the
    actuator box, both ends of ``b``, the delay's ends and middle."""
    lo, hi = family.lower, family.upper
    act = [np.array(v) for v in itertools.product(*zip(lo[:3], hi[:3], strict=True))]
    act.append(0.5 * (lo[:3] + hi[:3]))
    ts = np.unique([lo[4], 0.5 * (lo[4] + hi[4]), hi[4]])
    return np.array([[*a, b, t] for a in act for b in np.unique([lo[3], hi[3]])
                     for t in ts])


def _member_region(m, window, n_freq: int):
    """Stable faces of one member in the gain window (a shapely geometry)."""
    t1, t2, z, b, T = m
    (k0, k1), (d0, d1) = window
    # beyond w_max: |w^2 D(jw)| > b |Kp + j w Kd| for every gain of the window
    kp = max(abs(k0), abs(k1))
    kd = max(abs(d0), abs(d1))
    w = np.geomspace(1e-4, 1e6, 64)
    dd = np.abs(1 + 1j * w * t1) * np.abs(1 - (w * t2) ** 2 + 2j * z * w * t2)
    far = w * w * dd > 2 * b * np.hypot(kp, w * kd)
    w_max = w[np.argmax(far)] if far.any() else w[-1]
    w = np.geomspace(1e-4, w_max, n_freq)
    if T > 0:           # resolve the delay's phase too
        w = np.union1d(w, np.linspace(0.0, w_max, int(min(4 * n_freq, 8 * w_max * T + 2))))
        w = w[w > 0]
    s = 1j * w
    q = (w * w * (1 + t1 * s) * (1 + 2 * z * t2 * s + (t2 * s) ** 2)
         * np.exp(1j * w * T) / b)
    # the curve starts at the origin (w -> 0: Kp = w^2 Re(...) / b, Kd = O(w))
    pts = np.concatenate([[[0.0, 0.0]], np.stack([q.real, q.imag / w], axis=1)])
    lines = [shapely.LineString(pts), shapely.LineString([(0.0, d0 - 1), (0.0, d1 + 1)])]
    frame = shapely.box(k0, d0, k1, d1)
    pieces = [g for g in shapely.get_parts(shapely.intersection(
        shapely.MultiLineString(lines), frame)) if isinstance(g, shapely.LineString)]
    noded = shapely.node(shapely.MultiLineString(pieces + [frame.exterior]))
    faces = [f for f in shapely.get_parts(shapely.polygonize(list(shapely.get_parts(noded))))
             if f.area > 1e-12 * frame.area]
    if not faces:
        return shapely.Polygon()
    reps = np.array([f.representative_point().coords[0] for f in faces])
    coeffs = np.zeros((len(faces), 2, 6))
    coeffs[:, 0] = [t1 * t2 * t2, t2 * t2 + 2 * z * t1 * t2, t1 + 2 * z * t2, 1, 0, 0]
    coeffs[:, 1, 4] = b * reps[:, 1]
    coeffs[:, 1, 5] = b * reps[:, 0]
    delays = np.zeros((len(faces), 2))
    delays[:, 1] = T
    good = unstable_root_count(coeffs, delays) == 0
    stable = [f for f, g in zip(faces, good, strict=True) if g]
    return shapely.union_all(stable) if stable else shapely.Polygon()


def delayed_sampled_region(family: DelayFamily, window, *, n_freq: int = 3000):
    """Sampled region of the delayed yaw family in the gain ``window`` (a shapely
    geometry): the intersection of the members' D-partition regions (evidence).

    Examples
    --------
    >>> from robustyaw.family.yaw import yaw_delay_family
    >>> fam = yaw_delay_family((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), (1.0, 2.8),
    ...                        (0, 0.02))
    >>> g = delayed_sampled_region(fam, ((0, 70), (0, 3)))
    >>> g.contains(shapely.Point(1.33, 0.2))
    True
    """
    geom = shapely.box(window[0][0], window[1][0], window[0][1], window[1][1])
    for m in delayed_members(family):
        geom = shapely.intersection(geom, _member_region(m, window, n_freq))
        if geom.is_empty:
            break
    return geom


def delayed_problem(scenario, *, exact: bool = True):
    """A scenario with a loop delay ``[T_lo, T_hi]``: ``(family, oracle, sampled)``, the
    delayed yaw family over ``[0, T_hi]`` (it covers the scenario's interval; the zero-delay
    member is the stable one), its oracle (:class:`~robustyaw.region.yaw_delay_oracle.
    YawDelayOracle`, or the generic delay oracle with ``exact=False``) and its sampled
    region in the scenario's gain window."""
    from robustyaw.family.yaw import yaw_delay_family
    from robustyaw.region.delay_oracle import DelayOracle
    from robustyaw.region.yaw_delay_oracle import YawDelayOracle

    family = yaw_delay_family(scenario.tau1, scenario.tau2, scenario.zeta, scenario.b_range,
                              (0.0, scenario.loop_delay[1]),
                              name=f"{scenario.name} (loop delay)")
    oracle = YawDelayOracle(family) if exact else DelayOracle(family)
    return family, oracle, delayed_sampled_region(family, (scenario.kp_range,
                                                            scenario.kd_range))

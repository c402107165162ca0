"""The attitude-correction / engine-deflection trade-off over the certified gain region.

Two worst-case figures of a gain pair ``k = (Kp, Kd)``, over a design set of steering
machines ``A`` (the 8 corners of the actuator box, plus any actuator a Monte Carlo found
worse; see :mod:`robustyaw.design.performance`), from the paper's initial values over
the scenario's simulation span ``[t0, t1]`` (the burn window unless the scenario states
another; the vehicle's initial state applied at ``t0``):

- ``J(k) = max_A |psi(t1)| / |psi(0)|``, the attitude-correction ratio (lower is better);
- ``P(k) = max_A max_t |delta(t)|``, the peak engine deflection (rad).

:func:`pareto_front` maps the non-dominated pairs of ``(P, J)`` among certified gain
pairs (a coarse grid refined adaptively around the front), both over all certified pairs
and over those whose worst dominant yaw-mode damping reaches a floor.
:func:`robustyaw.design.tradeoff.pareto_design` adds the recommendation and its criterion.

Certified: region membership (robust frozen-time stability). Sampled evidence: every
``J`` and ``P`` figure (simulations of finitely many actuators).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robustyaw.design.damping import screening_damping
from robustyaw.design.performance import WorstCase, worst_case_performance
from robustyaw.errors import RegionError
from robustyaw.sim.delayed import loop_delay_of
from robustyaw.sim.montecarlo import box_draws
from robustyaw.validation import positive_float

__all__ = ["ParetoFront", "pareto_front", "nondominated"]


def nondominated(peak, ratio) -> np.ndarray:
    """Indices of the points not dominated in (minimise ``peak``, minimise ``ratio``).

    Sorted by increasing ``peak`` (so ``ratio`` decreases along them).

    Examples
    --------
    >>> nondominated([1, 2, 3, 2.5], [3, 1, 0.5, 2]).tolist()
    [0, 1, 2]
    """
    peak, ratio = np.asarray(peak, float), np.asarray(ratio, float)
    order = np.lexsort((ratio, peak))
    best = np.minimum.accumulate(ratio[order])
    prev = np.concatenate([[np.inf], best[:-1]])
    return order[ratio[order] < prev]


@dataclass(frozen=True)
class ParetoFront:
    """Evaluated certified gain pairs and their non-dominated subset.

    Attributes
    ----------
    candidates : WorstCase
        Every pair evaluated (all certified), over ``design_set``.
    front : numpy.ndarray
        Indices into ``candidates`` of the non-dominated pairs, by increasing peak.
    design_set : numpy.ndarray, shape (m, 3)
        The actuators (tau1, tau2, zeta) of the worst case.
    t_span : (float, float)
    step : (float, float)
        Final (Kp, Kd) resolution of the refinement around the front.
    """

    candidates: WorstCase
    damping: np.ndarray
    min_damping: float
    design_set: np.ndarray
    t_span: tuple[float, float]
    step: tuple[float, float]
    dt: float

    @property
    def front(self) -> np.ndarray:
        """Non-dominated pairs among all evaluated certified pairs."""
        return nondominated(self.candidates.peak, self.candidates.ratio)

    @property
    def front_damped(self) -> np.ndarray:
        """Non-dominated pairs among those with worst damping >= ``min_damping``."""
        ok = np.flatnonzero(self.damping >= self.min_damping)
        return ok[nondominated(self.candidates.peak[ok], self.candidates.ratio[ok])]

    @property
    def points(self) -> WorstCase:
        """The non-dominated pairs (all certified pairs)."""
        return self.candidates.take(self.front)

    def best_within(self, limit: float, min_damping: float = 0.0) -> int:
        """Index of the lowest ratio with peak <= ``limit`` and damping >= ``min_damping``.

        -1 when no evaluated pair qualifies.
        """
        ok = (self.candidates.peak <= limit) & (self.damping >= min_damping)
        if not ok.any():
            return -1
        return int(np.argmin(np.where(ok, self.candidates.ratio, np.inf)))


def _neighbours(kp, kd, sp, sd):
    off = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)])
    return ((kp[:, None] + sp * off[:, 0]).ravel(), (kd[:, None] + sd * off[:, 1]).ravel())


def _fresh(kp, kd, seen: set, certified, window):
    (p0, p1), (d0, d1) = window
    keys = np.round(np.stack([kp, kd], 1), 10)
    keep = []
    for i, key in enumerate(map(tuple, keys)):
        if key not in seen and p0 <= key[0] <= p1 and d0 <= key[1] <= d1:
            seen.add(key)
            keep.append(i)
    keep = np.array(keep, dtype=int)
    if keep.size == 0:
        return keep, keep
    kp, kd = keys[keep, 0], keys[keep, 1]
    ok = np.asarray(certified(kp, kd), bool)
    return kp[ok], kd[ok]


def _extent_grid(region, window, n: int, cap: float, v):
    """An ``n`` x ``n`` grid over the certified region's extent within ``window`` (and its
    steps), for a region that the window's grid misses; empty when nothing is certified."""
    ext = list((getattr(region.certified, "extents", None) or {}).values())
    (kp0, kp1), (kd0, kd1) = window
    if len(ext) != 2 or any(e is None for e in ext):
        return np.empty(0), np.empty(0), 0.0, 0.0
    (ep0, ep1), (ed0, ed1) = ext
    ep0, ep1, ed0, ed1 = max(ep0, kp0), min(ep1, kp1), max(ed0, kd0), min(ed1, kd1)
    if ep0 > ep1 or ed0 > ed1:
        return np.empty(0), np.empty(0), 0.0, 0.0
    kp, kd = (g.ravel() for g in np.meshgrid(np.linspace(ep0, ep1, n),
                                              np.linspace(ed0, ed1, n)))
    keep = np.abs(kp * v.psi0 + kd * v.psi_rate0) <= cap
    return kp[keep], kd[keep], (ep1 - ep0) / (n - 1), (ed1 - ed0) / (n - 1)


def pareto_front(
    region,
    scenario,
    *,
    design_set=None,
    n_grid: int = 25,
    levels: int = 4,
    peak_cap: float = 3.0,
    dt: float = 1e-3,
    min_damping: float = 0.1,
    max_refine: int = 200,
) -> ParetoFront:
    """Pareto front of (worst peak |delta|, worst |psi(t1)|/|psi(0)|) over certified pairs.

    Every pair is simulated over ``scenario.simulation_span``. A ``n_grid`` x ``n_grid``
    grid of the gain window, cut to where the ignition command ``|Kp psi0 + Kd psi0'|``
    is at most ``peak_cap`` times the engine limit (beyond it every actuator overshoots
    the limit by that factor at ignition), plus one as fine over the corner where the
    command is at most 1.5 times the limit, keeps its certified points; then ``levels``
    times the step is halved and the 8 neighbours of every front point (of both fronts:
    all pairs, and pairs whose worst dominant-mode damping over the sampled frozen-time
    family is at least ``min_damping``) are evaluated, at most ``max_refine`` front
    points per level (evenly along the front). The fronts are exact for the evaluated
    pairs; between them they are resolved to the final step where every front point was
    refined.

    Examples
    --------
    >>> from robustyaw import Scenario, robust_gain_region
    >>> sc = Scenario.paper()
    >>> f = pareto_front(robust_gain_region(sc), sc, n_grid=9, levels=1)
    >>> bool(np.all(np.diff(f.points.ratio) < 0))
    True
    """
    v = scenario.vehicle
    t_span = scenario.simulation_span
    acts = (box_draws(scenario.tau1, scenario.tau2, scenario.zeta, 8) if design_set is None
            else np.asarray(design_set, float))
    limit = scenario.delta_limit
    cap = positive_float(peak_cap, "peak_cap") * limit
    (kp0, kp1), (kd0, kd1) = scenario.kp_range, scenario.kd_range
    kp1 = min(kp1, max(kp0, cap / abs(v.psi0))) if v.psi0 else kp1
    kd1 = min(kd1, max(kd0, cap / abs(v.psi_rate0))) if v.psi_rate0 else kd1
    window = ((kp0, kp1), (kd0, kd1))
    n = int(n_grid)
    if n < 3:
        raise RegionError(f"`n_grid` must be >= 3, got {n_grid}")
    # the window's grid, and one as fine over the corner where the ignition command is
    # at most 1.5x the limit (where the engine limit is met or nearly)
    zp = min(kp1, max(kp0, 1.5 * limit / abs(v.psi0))) if v.psi0 else kp1
    zd = min(kd1, max(kd0, 1.5 * limit / abs(v.psi_rate0))) if v.psi_rate0 else kd1
    grids = [np.meshgrid(np.linspace(kp0, kp1, n), np.linspace(kd0, kd1, n)),
             np.meshgrid(np.linspace(kp0, zp, n), np.linspace(kd0, zd, n))]
    kp = np.concatenate([g[0].ravel() for g in grids])
    kd = np.concatenate([g[1].ravel() for g in grids])
    kp, kd = kp[np.abs(kp * v.psi0 + kd * v.psi_rate0) <= cap], kd[
        np.abs(kp * v.psi0 + kd * v.psi_rate0) <= cap]
    seen: set = set()
    kp, kd = _fresh(kp, kd, seen, region.certified.contains, window)
    sp, sd = (kp1 - kp0) / (n - 1), (kd1 - kd0) / (n - 1)
    if kp.size == 0:  # a certified region smaller than the grid step (a sliver): its extent
        kp, kd, sp, sd = _extent_grid(region, window, n, cap, v)
        kp, kd = _fresh(kp, kd, seen, region.certified.contains, window)
    if kp.size == 0:
        raise RegionError("the certified region contains no gain pair of the design window "
                          f"Kp in [{kp0:.4g}, {kp1:.4g}], Kd in [{kd0:.4g}, {kd1:.4g}]")

    def evaluate(p, d):
        return worst_case_performance(p, d, acts, vehicle=v, t_span=t_span, dt=dt,
                                      loop_delay=loop_delay_of(scenario))

    cand = evaluate(kp, kd)
    damp = screening_damping(scenario, kp, kd)
    for _ in range(int(levels)):
        sp, sd = sp / 2, sd / 2
        pf = ParetoFront(cand, damp, float(min_damping), acts, tuple(t_span), (sp, sd), dt)
        front = np.union1d(pf.front, pf.front_damped)
        front = front[cand.peak[front] <= cap]
        if front.size > max_refine:        # evenly along the front, by peak
            front = front[np.argsort(cand.peak[front])]
            front = front[np.linspace(0, front.size - 1, int(max_refine)).round().astype(int)]
        p, d = _neighbours(cand.kp[front], cand.kd[front], sp, sd)
        p, d = _fresh(p, d, seen, region.certified.contains, window)
        if p.size:
            cand = cand.concat(evaluate(p, d))
            damp = np.concatenate([damp, screening_damping(scenario, p, d)])
    return ParetoFront(cand, damp, float(min_damping), acts, tuple(t_span), (sp, sd), dt)

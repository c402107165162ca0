"""Design help: a recommended gain pair inside the certified region.

The recommendation maximises the worst-case closed-loop damping over a sample of the
frozen-time family (box corners, an interior grid and a time grid across the burn)
among gain pairs that are (i) inside the **certified** robust region and (ii) keep the
engine deflection within its limit in a Monte Carlo of the time-varying model. The
stability of the recommended pair is certified (region membership); its damping
figure and the engine-limit check are **sampled evidence**, and are labelled so.

The trade-off is real: the PD command at ignition is about ``(Kp + Kd) * 0.044`` rad,
and a lightly damped steering machine (zeta = 0.1) overshoots it by up to ~70 %, so
the engine limit (0.0873 rad) bounds the gains, while damping wants larger gains.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.polynomials import roots
from robustyaw.errors import RegionError
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients
from robustyaw.sim.integrate import simulate_batch
from robustyaw.sim.montecarlo import box_draws, monte_carlo

__all__ = ["Design", "worst_case_damping", "recommend_gains", "damping_map"]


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


@dataclass(frozen=True)
class Design:
    """A recommended gain pair, its figures and the comparison with the paper's choice.

    Attributes
    ----------
    recommended, paper : (float, float)
        (Kp, Kd) pairs.
    table : list of dict
        One row per pair: certified (region membership), worst dominant damping and
        abscissa (sampled), Monte Carlo max|delta| (sampled), fragility radius (distance
        to the certified region's boundary in the gain plane).
    candidates : dict
        The screened candidates (Kp, Kd, damping, corner max|delta|).
    damping_grid : tuple
        (KP, KD, zeta_min, abscissa_max) on a zoomed window around both pairs.
    monte_carlo_runs : dict
        The Monte Carlo results behind the table, keyed by (Kp, Kd), for reuse.
    """

    recommended: tuple[float, float]
    paper: tuple[float, float]
    table: list[dict[str, Any]]
    candidates: dict[str, np.ndarray] = field(repr=False)
    damping_grid: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] = field(repr=False)
    notes: list[str] = field(default_factory=list)
    monte_carlo_runs: dict[tuple[float, float], Any] = field(default_factory=dict, repr=False)

    def summary(self) -> str:
        """The comparison table as text."""
        lines = ["gain pair           certified  worst zeta  worst Re(s)  max|delta| [rad]  "
                 "fragility radius"]
        for row in self.table:
            lines.append(
                f"{row['label']:<18s}  {str(row['certified']):<9s}  {row['worst_damping']:10.3f}  "
                f"{row['worst_abscissa']:11.3f}  {row['delta_abs_max']:16.4f}  "
                f"{row['fragility_radius']:.3f}")
        return "\n".join(lines + self.notes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {"recommended": list(self.recommended), "paper": list(self.paper),
                "table": self.table, "notes": list(self.notes),
                "kind": {"certified": "region membership (certified)",
                         "worst_damping": "sampled evidence (dominant mode, frozen-time)",
                         "delta_abs_max":
                         "sampled evidence (Monte Carlo of the time-varying model)"}}

    def plot(self, ax=None, region=None):
        """Nested worst-case damping contours (Gamma-stability levels) with both gain pairs."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.8))
        KP, KD, zmin, _ = self.damping_grid
        if region is not None:
            for poly in region.certified.polygons:
                ax.plot(poly[:, 0], poly[:, 1], color="C2", lw=1.5)
        levels = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0]
        cf = ax.contourf(KP, KD, np.clip(zmin, 0.0, 1.0), levels=levels, cmap="RdYlGn",
                         alpha=0.55)
        ax.figure.colorbar(cf, ax=ax, label="worst-case dominant damping ratio")
        cs = ax.contour(KP, KD, zmin, levels=[0.1, 0.3], colors="k", linewidths=0.8)
        ax.clabel(cs, fmt="zeta=%.1f", fontsize=7)
        limit = self.candidates.get("limit_line")
        if limit is not None:
            ax.plot(limit[0], limit[1], "C3--", lw=1,
                    label="Kp psi0 + Kd psi0' = engine limit")
        ax.plot(*self.paper, "r*", ms=13, label=f"paper gains {tuple(self.paper)}")
        ax.plot(*self.recommended, "bD", ms=8,
                label=f"recommended ({self.recommended[0]:.3g}, {self.recommended[1]:.3g})")
        ax.set_xlim(KP.min(), KP.max())
        ax.set_ylim(KD.min(), KD.max())
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd")
        ax.set_title("Worst-case dominant-mode damping over the family (contours: zeta levels,\n"
                     "sampled evidence); certified region outlined in green", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
        return ax


def _fragility(region, kp: float, kd: float) -> float:
    from shapely.geometry import Point

    geom = region.certified.geometry
    if geom.is_empty or not geom.covers(Point(kp, kd)):
        return 0.0
    return float(geom.boundary.distance(Point(kp, kd)))


def _candidates(region, scenario, n_grid: int):
    """Certified grid points: a grid of the whole window plus a fine one at small gains."""
    v = scenario.vehicle
    (kp0, kp1), (kd0, kd1) = scenario.kp_range, scenario.kd_range
    # the PD command at ignition is Kp psi0 + Kd psi0'; beyond 2x the limit no run can stay
    # within it, so the fine grid covers that corner of the window.
    cap_p = min(kp1, max(kp0, 2 * v.delta_limit / max(abs(v.psi0), 1e-12)))
    cap_d = min(kd1, max(kd0, 2 * v.delta_limit / max(abs(v.psi_rate0), 1e-12)))
    grids = [np.meshgrid(np.linspace(kp0, kp1, n_grid), np.linspace(kd0, kd1, n_grid)),
             np.meshgrid(np.linspace(kp0, cap_p, n_grid), np.linspace(kd0, cap_d, n_grid))]
    ckp = np.concatenate([g[0].ravel() for g in grids])
    ckd = np.concatenate([g[1].ravel() for g in grids])
    inside = np.asarray(region.certified.contains(ckp, ckd), bool)
    return ckp[inside], ckd[inside], (cap_p, cap_d)


def recommend_gains(
    region,
    scenario,
    *,
    paper_gains: tuple[float, float] = (1.33, 0.2),
    n_grid: int = 41,
    n_screen: int = 5,
    n_mc: int = 1000,
    min_damping: float = 0.3,
    seed: int = 0,
    progress=None,
) -> Design:
    """Recommend a gain pair inside ``region.certified`` (see the module docstring).

    Candidates are certified grid points (a grid of the window and a finer one at small
    gains, where the engine limit allows a solution). Those whose ignition command
    ``Kp psi0 + Kd psi0'`` exceeds 1.2x the engine limit are skipped; the rest are
    simulated (time-varying model) against the 8 corners of the actuator box in one
    batch. Among those whose corner runs keep |delta| within the limit and whose
    worst-case dominant-mode damping is at least ``min_damping`` (default 0.3: damping
    alone favours sluggish, overdamped gains near Kp = 0, decay alone lightly damped
    ones), the one with the largest worst-case decay rate ``-max Re(s)`` is confirmed by
    a Monte Carlo of ``n_mc`` runs (corners included); up to ``n_screen`` candidates
    are tried in order.

    Raises
    ------
    RegionError
        When the certified region is empty (no gain pair can be recommended).
    """
    ckp, ckd, (cap_p, cap_d) = _candidates(region, scenario, n_grid)
    if ckp.size == 0:
        raise RegionError("the certified region contains no candidate gain pair; "
                          "no recommendation can be made")
    v = scenario.vehicle
    limit = v.delta_limit
    # Prefilter: the PD command at ignition, Kp psi0 + Kd psi0', is followed by the
    # actuator (with overshoot); candidates commanding more than 1.2x the limit are skipped.
    command = np.abs(ckp * v.psi0 + ckd * v.psi_rate0)
    keep = command <= 1.2 * limit
    if not keep.any():
        keep = command <= command.min()
    ckp, ckd = ckp[keep], ckd[keep]
    zmin, amax = worst_case_damping(scenario, ckp, ckd)
    # Screen every remaining candidate against the 8 box corners in one batch.
    corners = box_draws(scenario.tau1, scenario.tau2, scenario.zeta, 8)
    c = np.tile(corners, (ckp.size, 1))
    batch = simulate_batch(np.repeat(ckp, 8), np.repeat(ckd, 8), c[:, 0], c[:, 1], c[:, 2],
                           vehicle=v, t_final=0.7, dt=2e-4, store_every=5)
    corner_max = np.abs(batch.x[:, 4, :]).max(axis=1).reshape(ckp.size, 8).max(axis=1)
    # Objective: worst-case decay rate (-abscissa) among candidates whose worst dominant
    # damping reaches `min_damping` and whose corner runs keep the limit.
    feasible = corner_max <= limit
    good = feasible & (zmin >= min_damping)
    notes: list[str] = []
    if good.any():
        score = np.where(good, -amax, -np.inf)
    elif feasible.any():
        score = np.where(feasible, zmin, -np.inf)
        notes.append(f"no candidate within the engine limit reaches worst-case damping "
                     f"{min_damping}; ranked by damping")
    else:
        score = -corner_max
        notes.append("no candidate keeps |delta| within the engine limit at the box corners; "
                     "the one with the smallest deflection is shown")
    order = np.argsort(-score)[:n_screen]
    rec = None
    rec_mc = None
    for i in order[:5]:
        if not np.isfinite(score[i]):
            break
        mc = monte_carlo(ckp[i], ckd[i], scenario, n=n_mc, seed=seed, progress=progress)
        if mc.delta_abs_max <= limit or not feasible.any():
            rec, rec_mc = (float(ckp[i]), float(ckd[i])), mc
            break
    if rec is None:
        i = order[0]
        rec = (float(ckp[i]), float(ckd[i]))
        rec_mc = monte_carlo(rec[0], rec[1], scenario, n=n_mc, seed=seed, progress=progress)
        notes.append("the Monte Carlo of the screened candidates exceeded the engine limit; "
                     "the best-ranked candidate is shown")
    rows = []
    runs: dict[tuple[float, float], Any] = {}
    for label, (gp, gd) in (("paper (1.33, 0.2)", paper_gains), ("recommended", rec)):
        mc = rec_mc if (gp, gd) == rec else monte_carlo(gp, gd, scenario, n=n_mc, seed=seed,
                                                         progress=progress)
        runs[(float(gp), float(gd))] = mc
        z, a = worst_case_damping(scenario, gp, gd)
        rows.append({
            "label": label, "kp": float(gp), "kd": float(gd),
            "certified": bool(region.certified.contains(gp, gd)),
            "worst_damping": float(z), "worst_abscissa": float(a),
            "delta_abs_max": mc.delta_abs_max,
            "within_engine_limit": bool(mc.delta_abs_max <= limit),
            "monte_carlo_runs": int(len(mc.samples)),
            "fragility_radius": _fragility(region, gp, gd),
        })
    zoom_p = (0.0, max(cap_p, 1.5 * max(paper_gains[0], rec[0])))
    zoom_d = (0.0, max(cap_d, 1.5 * max(paper_gains[1], rec[1])))
    grid = damping_map(scenario, n=61, kp_range=zoom_p, kd_range=zoom_d)
    line_kp = np.linspace(0.0, limit / max(abs(v.psi0), 1e-12), 2)
    line = (line_kp, (limit - line_kp * v.psi0) / max(abs(v.psi_rate0), 1e-12))
    cand = {"kp": ckp, "kd": ckd, "worst_damping": zmin, "worst_abscissa": amax,
            "corner_delta_abs_max": corner_max, "limit_line": line}
    return Design(rec, tuple(paper_gains), rows, cand, grid, notes, runs)

"""Design help: the recommended gains, the requirements they meet and what each one costs.

The recommendation is the solution of the criterion of :mod:`robustyaw.design.tradeoff`:
among gain pairs of the **certified** region, the best worst-case attitude correction
``|psi(t1)| / |psi(t0)|`` over the scenario's simulation span (the burn window unless the
scenario states another; the vehicle's initial state applied at ``t0``) whose worst-case
figures meet the scenario's ``[requirements]`` (deflection limit with back-off, deflection
rate, phase / gain / disk margins, damping floor, attitude target). The worst cases are
found by a global search of the box (:mod:`robustyaw.sim.worst`), seeded by a Monte
Carlo. The pair is then checked requirement by requirement
(:func:`robustyaw.design.check.check_requirements`); the certified finite-burn bound is
added by the study from its certificate. Stability of the pair is certified (region
membership), and so is its delay margin (``certified_delay``, a bisection of engine
proofs re-checked in ball arithmetic); every other time-domain, margin and damping figure
is **sampled evidence**.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.design.check import RequirementCheck, check_requirements
from robustyaw.design.damping import damping_map, worst_case_damping
from robustyaw.design.margins import box_margins, certified_delay
from robustyaw.design.spec import zeta_spec as find_zeta_spec
from robustyaw.design.tradeoff import pareto_design
from robustyaw.errors import RegionError
from robustyaw.family.yaw import YawFamily
from robustyaw.sim.montecarlo import monte_carlo
from robustyaw.sim.worst import worst_case_search

__all__ = ["Design", "worst_case_damping", "recommend_gains", "damping_map", "dominant_damping_of",
           "decay_of"]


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
    tradeoff : ParetoDesign
        The Pareto front, criterion and marks behind the recommendation.
    zeta_spec : ZetaSpec or None
        The damping specification that would make the paper's gains meet the limit.
    margins : dict
        :class:`~robustyaw.design.margins.BoxMargins` of both pairs, keyed by (Kp, Kd).
    requirements : dict
        :class:`~robustyaw.design.check.RequirementCheck` of each pair, keyed by (Kp, Kd)
        (the certified finite-burn row not yet filled: the study adds it).
    searches : dict
        :class:`~robustyaw.sim.worst.WorstCaseSearch` of each pair, keyed by (Kp, Kd).
    """

    recommended: tuple[float, float]
    paper: tuple[float, float]
    table: list[dict[str, Any]]
    candidates: dict[str, np.ndarray] = field(repr=False)
    damping_grid: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] = field(repr=False)
    notes: list[str] = field(default_factory=list)
    monte_carlo_runs: dict[tuple[float, float], Any] = field(default_factory=dict, repr=False)
    tradeoff: Any = field(default=None, repr=False)
    zeta_spec: Any = field(default=None, repr=False)
    margins: dict[tuple[float, float], Any] = field(default_factory=dict, repr=False)
    requirements: dict[tuple[float, float], RequirementCheck] = field(default_factory=dict,
                                                                      repr=False)
    searches: dict[tuple[float, float], Any] = field(default_factory=dict, repr=False)

    def requirements_by_label(self) -> dict[str, RequirementCheck]:
        """The requirement checks keyed by ``"recommended"`` / ``"paper"``."""
        out = {}
        for row in self.table:
            label = "paper" if str(row["label"]).startswith("paper") else row["label"]
            chk = self.requirements.get((float(row["kp"]), float(row["kd"])))
            if chk is not None:
                out[label] = chk
        return out

    @property
    def feasible(self) -> bool:
        """Some certified pair met every requirement over the design set."""
        return self.tradeoff is None or bool(self.tradeoff.feasible)

    def summary(self) -> str:
        """The comparison table as text."""
        lines = ["gain pair           certified  worst zeta  worst Re(s)  max|delta| [rad]  "
                 "|psi(t1)|/|psi(t0)|  fragility radius"]
        for row in self.table:
            lines.append(
                f"{row['label']:<18s}  {str(row['certified']):<9s}  {row['worst_damping']:10.3f}  "
                f"{row['worst_abscissa']:11.3f}  {row['delta_abs_max']:16.4f}  "
                f"{row['worst_psi_ratio']:14.4f}  {row['fragility_radius']:.3f}")
        for row in self.table:
            if "worst_pm" in row:
                f = {k: "inf" if row[k] is None else f"{row[k]:.4g}"
                     for k in ("worst_pm", "worst_gm_upper", "worst_delay", "worst_disk_alpha")}
                lines.append(f"{row['label']}: worst margins over the box (sampled): phase "
                             f"{f['worst_pm']} deg, upper gain {f['worst_gm_upper']}x, delay "
                             f"{f['worst_delay']} s, disk {f['worst_disk_alpha']}")
        if self.tradeoff is not None:
            lines.append(self.tradeoff.criterion)
        for chk in self.requirements.values():
            lines.append(chk.summary())
        if self.zeta_spec is not None:
            lines.append(self.zeta_spec.summary())
        return "\n".join(lines + self.notes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {"recommended": list(self.recommended), "paper": list(self.paper),
                "table": self.table, "notes": list(self.notes),
                "criterion": None if self.tradeoff is None else self.tradeoff.criterion,
                "tradeoff": None if self.tradeoff is None else self.tradeoff.to_dict(),
                "zeta_spec": None if self.zeta_spec is None else self.zeta_spec.to_dict(),
                "margins": [m.to_dict() for m in self.margins.values()],
                "feasible": self.feasible,
                "requirements": [c.to_dict() for c in self.requirements.values()],
                "searches": [w.to_dict() for w in self.searches.values()],
                "kind": {"certified": "region membership (certified)",
                         "worst_damping": "sampled evidence (dominant mode, frozen-time)",
                         "certified_decay_rate":
                         "certified (every root of every member has Re s < -value, 1/s)",
                         "certified_dominant_damping":
                         "certified (every mode slower than the separation, every member "
                         "of the frozen family; decides the damping requirement)",
                         "delta_abs_max":
                         "sampled evidence (global worst-case search of the time-varying "
                         "model, seeded by corners and the Monte Carlo)",
                         "worst_psi_ratio":
                         "sampled evidence (Monte Carlo of the time-varying model)",
                         "worst_gm_upper, worst_pm, worst_delay, worst_disk_alpha":
                         "sampled evidence (margins over sampled members, loop broken at "
                         "the actuator input)"}}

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


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _fragility(region, kp: float, kd: float) -> float:
    from shapely.geometry import Point

    geom = region.certified.geometry
    if geom.is_empty or not geom.covers(Point(kp, kd)):
        return 0.0
    return float(geom.boundary.distance(Point(kp, kd)))


def dominant_damping_of(scenario, gains, *, sampled: float = float("nan"),
                        max_steps: int = 8):
    """Certified dominant damping of ``gains`` over the scenario's frozen family
    (:func:`robustyaw.region.dominant.certified_dominant_damping`): the floor of the
    requirements tried first, then a bisection of ``max_steps`` proofs (below the floor
    when the floor is not certified, unless ``max_steps`` is 0: the floor's proof alone
    decides pass or fail); None when the roots show no separation between the dominant
    modes and the actuator's."""
    from robustyaw.region.dominant import certified_dominant_damping, dominant_separation

    fam = YawFamily.from_scenario(scenario)
    sep = dominant_separation(fam, gains)
    if sep is None:
        return None
    floor = scenario.requirements.damping_min
    kw = {"separation": sep, "sampled": sampled, "max_steps": max_steps}
    if floor and 0.0 < floor < 1.0:
        b = certified_dominant_damping(fam, gains, lowest=floor, **kw)
        if b.certified or max_steps == 0:
            return b
    return certified_dominant_damping(fam, gains, lowest=0.001, **kw)


def decay_of(scenario, gains, abscissa: float, *, max_steps: int = 7) -> float | None:
    """Certified decay rate of ``gains`` over the frozen family: every root of every member
    has ``Re s < -value`` (:func:`robustyaw.region.gamma.certified_decay`, bisection of
    ``max_steps`` proofs up to twice the sampled ``-abscissa``); None when the sampled
    members are not all stable or nothing is certified."""
    from robustyaw.region.gamma import certified_decay

    if not (np.isfinite(abscissa) and abscissa < 0):
        return None
    fam = YawFamily.from_scenario(scenario)
    b = certified_decay(fam, gains, upper=-2.0 * abscissa, tol=0.005, max_steps=max_steps)
    return float(b.value) if np.isfinite(b.value) and b.verify(fam, gains) else None


def _damping_notes(scenario, check) -> list[str]:
    """What the design says when the recommended pair's damping floor is not certified:
    the candidates are screened by the sampled damping, so the pick can fail the proof
    (then it is reported as not met, never as certified); with a loop delay the damping
    figures are of the loop without the delay."""
    out = []
    if check is None:
        return out
    row = check.row("damping")
    if check.loop_delay:
        out.append(f"Loop delay {check.loop_delay:g} s: the dominant damping (sampled in the "
                   "candidate screening, certified for the recommended pair) is of the loop "
                   "without the delay; the damping requirement is not certified with the "
                   "loop delay.")
    elif row.required and row.verdict.value != "met":
        got = (f"certified {row.achieved:.4g}" if row.evidence == "certified"
               and row.achieved is not None else "not certified")
        out.append(f"The recommended pair's damping floor {row.required:g} is not certified "
                   f"({got}; the candidates were screened by the sampled damping): the "
                   f"design reports its damping requirement as {row.verdict.value} and "
                   "does not move on to another pair; the sampled value is evidence only.")
    return out


def recommend_gains(
    region,
    scenario,
    *,
    paper_gains: tuple[float, float] | None = None,
    n_grid: int = 25,
    n_screen: int = 4,
    n_mc: int = 1000,
    spec: bool = True,
    seed: int = 0,
    search_iter: int = 30,
    progress=None,
) -> Design:
    """Recommend a gain pair inside ``region.certified`` (criterion in the module docstring).

    Parameters
    ----------
    region : GainRegion
    scenario : Scenario
        Box, vehicle, simulation span and ``requirements``.
    paper_gains : (float, float), optional
        A reference pair compared beside the recommendation (the source paper's, for its
        scenario).
    n_grid : int
        Coarse grid of the Pareto front (:func:`robustyaw.design.pareto.pareto_front`).
    n_screen : int
        Refinement levels of the front around its non-dominated pairs.
    n_mc : int
        Monte Carlo runs (the 8 box corners included) seeding the worst-case searches and
        filling the table; also the size of the damping-specification check.
    spec : bool
        Also compute the zeta specification that makes ``paper_gains`` fit the limit.
    search_iter : int
        Rounds of each worst-case search (the work budget).

    Raises
    ------
    RegionError
        When the certified region is empty (no gain pair can be recommended).
    """
    cb = progress or (lambda fraction: None)
    cb(0.0)
    try:
        trade = pareto_design(region, scenario, n_grid=n_grid, levels=n_screen, n_mc=n_mc,
                              seed=seed, paper_gains=paper_gains, search_iter=search_iter)
    except RegionError as exc:
        raise RegionError(f"the certified region contains no candidate gain pair; no "
                          f"recommendation can be made ({exc})") from None
    cb(0.5)
    rec = trade.recommended
    zspec = find_zeta_spec(scenario, paper_gains, n_mc=n_mc, seed=seed) \
        if spec and paper_gains is not None else None
    cb(0.7)
    v = scenario.vehicle
    limit = scenario.delta_limit
    rows = []
    runs: dict[tuple[float, float], Any] = {}
    margins: dict[tuple[float, float], Any] = {}
    checks: dict[tuple[float, float], RequirementCheck] = {}
    searches: dict[tuple[float, float], Any] = {}
    pairs = [("recommended", rec)]
    if paper_gains is not None:
        pairs.insert(0, (f"paper ({paper_gains[0]:g}, {paper_gains[1]:g})", paper_gains))
    for label, (gp, gd) in pairs:
        key = (float(gp), float(gd))
        mc = monte_carlo(gp, gd, scenario, n=n_mc, seed=seed)
        runs[key] = mc
        if label == "recommended" and trade.search is not None:
            search = trade.search
        else:
            search = worst_case_search(gp, gd, scenario, seeds=mc.samples, max_iter=search_iter)
        searches[key] = search
        z, a = worst_case_damping(scenario, gp, gd)
        bm = box_margins(scenario, gp, gd, n_grid=3, n_times=9)
        margins[key] = bm
        cdm = certified_delay(scenario, gp, gd)
        frag = _fragility(region, gp, gd)
        cert = bool(region.certified.contains(gp, gd))
        # certified damping and decay: a bisection for the recommended pair, only the
        # floor's proof (pass or fail) for the comparison pair (the report's CPU budget)
        main = label == "recommended"
        dom = dominant_damping_of(scenario, key, sampled=float(z), max_steps=8 if main else 0)
        dec = decay_of(scenario, key, float(a)) if main else None
        checks[key] = check_requirements(scenario, key, certified=cert, fragility=frag,
                                         search=search, margins=bm, damping=float(z))
        if dom is not None:
            checks[key] = checks[key].with_dominant_damping(
                dom, YawFamily.from_scenario(scenario))
        peak = max(search.value("peak_delta"), mc.delta_abs_max)
        rows.append({
            "label": label, "kp": float(gp), "kd": float(gd),
            "certified": cert,
            "worst_damping": float(z), "worst_abscissa": float(a),
            "certified_dominant_damping": None if dom is None else dom.to_dict(),
            "certified_decay_rate": dec,
            "delta_abs_max": peak,
            "delta_rate_abs_max": search.value("peak_delta_rate"),
            "within_engine_limit": bool(peak <= limit),
            "worst_psi_ratio": float(max(search.value("psi_t1"),
                                         mc.psi_abs_final_per_run.max()) / abs(v.psi0)),
            "monte_carlo_delta_abs_max": mc.delta_abs_max,
            "monte_carlo_runs": int(len(mc.samples)),
            "fragility_radius": frag,
            "all_requirements_met": checks[key].all_met,
            **{f"worst_{k}": _finite_or_none(bm.worst(k)[0])
               for k in ("gm_upper", "pm", "delay", "disk_alpha")},
            # the proof; worst_delay above is the sampled PM / w_c (evidence)
            "certified_delay": cdm["certified_s"],
            "margins_loop_delay_s": bm.loop_delay,
            "certified_delay_not_certified": cdm["not_certified_s"],
        })
    cb(0.9)
    gains = [rec] + ([] if paper_gains is None else [paper_gains])
    cap_p = 2 * limit / max(abs(v.psi0), 1e-12)
    cap_d = 2 * limit / max(abs(v.psi_rate0), 1e-12)
    zoom_p = (0.0, max(cap_p, 1.5 * max(g[0] for g in gains)))
    zoom_d = (0.0, max(cap_d, 1.5 * max(g[1] for g in gains)))
    grid = damping_map(scenario, n=41, kp_range=zoom_p, kd_range=zoom_d, n_times=3)
    line_kp = np.linspace(0.0, limit / max(abs(v.psi0), 1e-12), 2)
    line = (line_kp, (limit - line_kp * v.psi0) / max(abs(v.psi_rate0), 1e-12))
    c = trade.front.candidates
    cand = {"kp": c.kp, "kd": c.kd, "worst_damping": trade.front.damping,
            "corner_delta_abs_max": c.peak, "corner_psi_ratio": c.ratio, "limit_line": line}
    notes = list(trade.notes) + _damping_notes(scenario, checks.get(tuple(map(float, rec))))
    cb(1.0)
    return Design(rec, tuple(paper_gains) if paper_gains is not None else None, rows, cand,
                  grid, notes, runs, trade, zspec, margins, checks, searches)

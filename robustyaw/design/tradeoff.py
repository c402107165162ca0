"""The recommended gains on the trade-off front: the pair that best meets the requirements.

The criterion (stated in :attr:`ParetoDesign.criterion`), over the scenario's simulation
span ``[t0, t1]`` (the burn window unless the scenario states another) with the vehicle's
initial state applied at ``t0``::

    minimise J(k) = max_A |psi(t1)| / |psi(t0)|
    subject to max_A max_t |delta(t)| <= limit - backoff,
               every other stated requirement of the scenario (deflection rate, worst
               phase / gain / disk margin, damping floor, attitude target),
               k = (Kp, Kd) in the certified region,

over the design set ``A`` (the 8 box corners, grown by the worst members that the global
search :func:`robustyaw.sim.worst.worst_case_search` finds at the solution). It is solved
by a shrinking-pattern search from the best feasible pairs of the front of
:func:`robustyaw.design.pareto.pareto_front`. When no pair meets every requirement, the
fewest requirements to relax are named (:attr:`ParetoDesign.binding`,
:meth:`Constraints.relaxation`) and the pair returned meets every other one: when the
attitude target alone binds, the best correction meeting the rest (the same search);
otherwise the pair that misses the relaxed ones least. :meth:`Constraints.costs` says
what each requirement costs in correction.

Certified: region membership. Sampled evidence: every J, peak, margin and damping figure.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.design.constraints import REQUIREMENT_LABELS, Constraints, Screen, screen_pairs
from robustyaw.design.damping import screening_damping
from robustyaw.design.pareto import ParetoFront, pareto_front
from robustyaw.design.performance import worst_case_performance
from robustyaw.sim.delayed import loop_delay_of
from robustyaw.sim.integrate import limit_label, simulate_extremes
from robustyaw.sim.montecarlo import box_draws
from robustyaw.sim.worst import WorstCaseSearch, worst_case_search

__all__ = ["Mark", "ParetoDesign", "pareto_design"]


@dataclass(frozen=True)
class Mark:
    """A named gain pair on the trade-off plot, with its design-set and Monte Carlo figures."""

    label: str
    kp: float
    kd: float
    certified: bool
    damping: float
    peak: float
    ratio: float
    mc_peak: float
    mc_ratio: float
    mc_worst_peak_actuator: tuple[float, float, float]
    mc_worst_ratio_actuator: tuple[float, float, float]
    rate: float = float("nan")
    mc_rate: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {"label": self.label, "kp": self.kp, "kd": self.kd, "certified": self.certified,
                "worst_damping": self.damping,
                "design_set_peak_delta": self.peak, "design_set_psi_ratio": self.ratio,
                "monte_carlo_peak_delta": self.mc_peak,
                "monte_carlo_psi_ratio": self.mc_ratio,
                "monte_carlo_worst_peak_actuator": list(self.mc_worst_peak_actuator),
                "monte_carlo_worst_ratio_actuator": list(self.mc_worst_ratio_actuator),
                "design_set_peak_delta_rate": self.rate,
                "monte_carlo_peak_delta_rate": self.mc_rate}


@dataclass(frozen=True)
class ParetoDesign:
    """The trade-off front, the recommended gains and the criterion behind them.

    Attributes
    ----------
    recommended : (float, float)
        (Kp, Kd) minimising the worst correction ratio under the requirements (or, when
        ``feasible`` is False, the pair meeting every requirement outside ``binding`` that
        misses those least; see the module docstring).
    limit, backoff : float
        Engine limit (rad) and the safety back-off of the constraint (rad).
    criterion : str
        The optimisation problem solved, in words.
    front : ParetoFront
    marks : tuple of Mark
        Recommended and paper gains (and any extra pairs), with Monte Carlo figures.
    n_mc, seed : int
        Monte Carlo size (corners included) and seed.
    notes : tuple of str
    feasible : bool
        Some certified pair met every stated requirement over the design set.
    binding : tuple of str
        When not feasible: the fewest requirements to relax for a feasible pair (the
        returned pair meets every other stated requirement over the design set).
    constraints : Constraints
    screen : Screen
        Figures of every evaluated front pair (for the costs and the margin front).
    search : WorstCaseSearch
        The global worst-case search at the recommendation.
    design_set : numpy.ndarray, shape (m, 5)
    """

    recommended: tuple[float, float]
    limit: float
    backoff: float
    criterion: str
    front: ParetoFront
    marks: tuple[Mark, ...]
    n_mc: int
    seed: int
    gain_tol: float
    min_damping: float
    notes: tuple[str, ...] = ()
    zeta_spec: Any = field(default=None, repr=False)
    feasible: bool = True
    binding: tuple[str, ...] = ()
    constraints: Constraints | None = field(default=None, repr=False)
    screen: Screen | None = field(default=None, repr=False)
    search: WorstCaseSearch | None = field(default=None, repr=False)
    design_set: np.ndarray | None = field(default=None, repr=False)

    def costs(self) -> list[dict[str, Any]]:
        """Best correction with and without each stated requirement (over the front pairs)."""
        return [] if self.constraints is None else self.constraints.costs(self.screen)

    def margin_front(self) -> list[dict[str, Any]]:
        """Best correction for each worst-phase-margin floor (other requirements held)."""
        return [] if self.constraints is None else self.constraints.margin_front(self.screen)

    def mark(self, label: str) -> Mark:
        """The mark with this label."""
        for m in self.marks:
            if m.label == label:
                return m
        raise KeyError(f"no mark {label!r}; marks: {[m.label for m in self.marks]}")

    def summary(self) -> str:
        """Criterion, marks and notes as text."""
        lines = [f"Trade-off over the certified region [sampled evidence]: {self.criterion}",
                 "all requirements met over the design set" if self.feasible else
                 "NOT FEASIBLE: binding " + ", ".join(self.binding),
                 f"front: {len(self.front.front)} non-dominated pairs of "
                 f"{len(self.front.candidates)} evaluated; design set "
                 f"{len(self.front.design_set)} actuators; Monte Carlo {self.n_mc} runs, "
                 f"seed {self.seed}",
                 "gain pair                Kp       Kd     certified  damping  peak|delta| rad  "
                 "|psi(t1)|/psi0   (Monte Carlo: peak, ratio)"]
        for m in self.marks:
            lines.append(f"{m.label:<24s} {m.kp:8.4f} {m.kd:8.4f}  {str(m.certified):<9s}  "
                         f"{m.damping:7.4f}  {m.peak:14.5f}  {m.ratio:14.4f}   "
                         f"({m.mc_peak:.5f}, {m.mc_ratio:.4f})")
        if self.zeta_spec is not None:
            lines.append(self.zeta_spec.summary())
        return "\n".join(lines + list(self.notes))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures (the front as lists)."""
        pts = self.front.points
        dmp = self.front.candidates.take(self.front.front_damped)
        return {
            "kind": "certified region membership; every peak and ratio is sampled evidence",
            "criterion": self.criterion, "recommended": list(self.recommended),
            "limit": self.limit, "backoff": self.backoff, "gain_tol": self.gain_tol,
            "t_span_s": list(self.front.t_span), "n_mc": self.n_mc, "seed": self.seed,
            "design_set": (self.front.design_set if self.design_set is None
                           else self.design_set).tolist(),
            "feasible": self.feasible, "binding": list(self.binding),
            "constraints": None if self.constraints is None else self.constraints.to_dict(),
            "costs": self.costs(), "margin_front": self.margin_front(),
            "search": None if self.search is None else self.search.to_dict(),
            "min_damping": self.min_damping,
            "front": {"kp": pts.kp.tolist(), "kd": pts.kd.tolist(),
                      "peak_delta": pts.peak.tolist(), "psi_ratio": pts.ratio.tolist()},
            "front_damped": {k: v.tolist() for k, v in (
                ("kp", dmp.kp), ("kd", dmp.kd), ("peak_delta", dmp.peak),
                ("psi_ratio", dmp.ratio))},
            "n_evaluated": len(self.front.candidates),
            "marks": [m.to_dict() for m in self.marks], "notes": list(self.notes),
            "zeta_spec": None if self.zeta_spec is None else self.zeta_spec.to_dict(),
        }

    def plot(self, ax=None):
        """Worst ratio against worst peak |delta|: candidates, front, limit, marks."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.8))
        c, pts = self.front.candidates, self.front.points
        ax.plot(c.peak, c.ratio, ".", color="0.75", ms=3,
                label=f"certified pairs evaluated ({len(c)})")
        ax.plot(pts.peak, pts.ratio, "--", color="C9", lw=1.0,
                label="Pareto front, all certified pairs")
        dmp = c.take(self.front.front_damped)
        ax.plot(dmp.peak, dmp.ratio, "-", color="C0", lw=1.6,
                label=f"Pareto front, worst damping >= {self.min_damping:g}")
        ax.axvline(self.limit, color="C3", ls="--", lw=1, label=limit_label(self.limit))
        styles = {"recommended": ("D", "blue", 8), "paper (1.33, 0.2)": ("*", "red", 13)}
        for i, m in enumerate(self.marks):
            marker, color, ms = styles.get(m.label, ("s", f"C{i + 4}", 7))
            ax.plot(m.peak, m.ratio, marker, color=color, ms=ms, ls="none",
                    label=f"{m.label} ({m.kp:.3g}, {m.kd:.3g})")
        top = max(1.2, float(np.max([m.ratio for m in self.marks] + [1.0])) * 1.1)
        ax.set_ylim(0.0, top)
        ax.set_xlim(0.0, min(float(c.peak.max()), 3.2 * self.limit))
        ax.set_xlabel("worst peak |delta| over the design set [rad]")
        t0, t1 = self.front.t_span
        ax.set_ylabel(f"worst |psi({t1:g} s)| / |psi({t0:g} s)|")
        ax.set_title("Attitude correction vs engine deflection over the certified region\n"
                     "(sampled evidence: box corners + Monte Carlo actuators)", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
        return ax


def _screen(region, scenario, acts, kp, kd, dt, cap) -> Screen | None:
    """Screen of the certified pairs among ``(kp, kd)`` (None when none is certified)."""
    ok = (kp >= scenario.kp_range[0]) & (kd >= scenario.kd_range[0])
    ok &= np.asarray(region.certified.contains(kp, kd), bool)
    if not ok.any():
        return None
    w = worst_case_performance(kp[ok], kd[ok], acts, vehicle=scenario.vehicle,
                               t_span=scenario.simulation_span, dt=dt,
                               loop_delay=loop_delay_of(scenario))
    return screen_pairs(scenario, w, peak_cap=cap)


def _zoom(region, scenario, acts, start, step, cons: Constraints, *, dt, gain_tol,
          dt_coarse=None, n=7, n_dense=21, drop=()):
    """Shrinking-pattern search: the smallest ratio among pairs meeting the constraints."""
    kp, kd = start
    best = None
    sp, sd = step[0] / 4, step[1] / 4
    size = n_dense
    while True:
        off = np.arange(size) - size // 2
        size = n
        P, D = np.meshgrid(kp + sp * off, kd + sd * off)
        coarse = dt_coarse is not None and max(sp, sd) > 16 * gain_tol
        s = _screen(region, scenario, acts, P.ravel(), D.ravel(), dt_coarse if coarse else dt,
                    cons.bound)
        feas = np.zeros(0, bool) if s is None else cons.feasible(s, drop)
        if feas.any():
            i = int(np.argmin(np.where(feas, s.ratio, np.inf)))
            best = s.take(np.array([i]))
            kp, kd = float(s.kp[i]), float(s.kd[i])
        elif best is None and max(sp, sd) > gain_tol:
            sp, sd = sp / 2, sd / 2
            continue
        elif best is None:
            return None
        if max(sp, sd) <= gain_tol:
            return best
        sp, sd = sp / 2, sd / 2


def _starts(s: Screen, feas: np.ndarray, step, n: int):
    """The ``n`` best feasible pairs, each at least 4 front steps from the others."""
    ok = np.flatnonzero(feas)
    ok = ok[np.argsort(s.ratio[ok])]
    sp, sd = step
    out: list[tuple[float, float]] = []
    for i in ok:
        if all(abs(s.kp[i] - p) > 4 * sp or abs(s.kd[i] - d) > 4 * sd for p, d in out):
            out.append((float(s.kp[i]), float(s.kd[i])))
        if len(out) >= n:
            break
    return out


def _mark(label, kp, kd, region, scenario, acts, draws, dt, dt_check) -> Mark:
    span = scenario.simulation_span
    w = worst_case_performance(kp, kd, acts, vehicle=scenario.vehicle, t_span=span, dt=dt,
                               loop_delay=loop_delay_of(scenario))
    e = simulate_extremes(kp, kd, draws[:, 0], draws[:, 1], draws[:, 2],
                          vehicle=scenario.vehicle, t0=span[0], t_final=span[1], dt=dt_check,
                          loop_delay=loop_delay_of(scenario))
    peak, ratio = e.delta_abs_max, np.abs(e.psi_final) / abs(scenario.vehicle.psi0)
    return Mark(label, float(kp), float(kd), bool(region.certified.contains(kp, kd)),
                float(screening_damping(scenario, kp, kd)), float(w.peak[0]), float(w.ratio[0]),
                float(peak.max()), float(ratio.max()),
                tuple(map(float, draws[np.argmax(peak)])),
                tuple(map(float, draws[np.argmax(ratio)])),
                float(w.rate[0]), float(e.delta_rate_abs_max.max()))


def pareto_design(
    region,
    scenario,
    *,
    n_grid: int = 25,
    levels: int = 4,
    n_mc: int = 1000,
    seed: int = 0,
    gain_tol: float = 2e-4,
    dt_screen: float = 1e-3,
    dt_fine: float = 5e-4,
    dt_check: float = 1e-4,
    paper_gains: tuple[float, float] | None = None,
    extra_marks: dict[str, tuple[float, float]] | None = None,
    max_rounds: int = 2,
    n_starts: int = 2,
    search_iter: int = 30,
) -> ParetoDesign:
    """Pareto front and the gains that best meet the scenario's requirements.

    Parameters
    ----------
    region : GainRegion
        Its ``certified.contains(kp, kd)`` defines the admissible pairs.
    scenario : Scenario
        Actuator box, gain window, vehicle (initial state), simulation span (every
        figure is over ``scenario.simulation_span``) and requirements.
    n_grid, levels : int
        Coarse grid and refinement levels of :func:`pareto_front`.
    n_mc, seed : int
        Monte Carlo of the time-varying model at the recommendation: ``n_mc`` actuators
        (the 8 corners first), seeded draws; they seed the worst-case search.
    gain_tol : float
        Final spacing of the pattern search in both gains.
    dt_screen, dt_fine, dt_check : float
        Integrator steps (s) of the front, the pattern search and the Monte Carlo.
    max_rounds : int
        Times the design set may grow by the worst members the search finds (then the
        problem is solved again).
    n_starts : int
        Pattern searches started from the best feasible front pairs.
    search_iter : int
        Rounds of each worst-case search (:func:`robustyaw.sim.worst.worst_case_search`).

    Raises
    ------
    RegionError
        When no certified pair of the design window exists.
    """
    v = scenario.vehicle
    cons = Constraints.of(scenario)
    draws = box_draws(scenario.tau1, scenario.tau2, scenario.zeta, int(n_mc), seed)
    acts = np.column_stack([draws[:8], np.zeros((8, 2))])
    notes: list[str] = []
    rec = None
    start = None
    search = None
    drop: tuple[str, ...] = ()
    for _ in range(int(max_rounds) + 1):
        front = pareto_front(region, scenario, design_set=acts, n_grid=n_grid, levels=levels,
                             dt=dt_screen, min_damping=cons.damping or 0.0)
        screen = screen_pairs(scenario, front.candidates, front.damping,
                              peak_cap=1.5 * cons.bound)
        feas = cons.feasible(screen, drop)
        if not feas.any() and not drop and cons.ratio is not None:
            # the attitude target is the criterion's own quantity: when it alone cannot be
            # met, the best correction meeting every other requirement is the answer
            alt = cons.feasible(screen, ("attitude",))
            if alt.any():
                drop, feas = ("attitude",), alt
        if not feas.any():
            rec = None
            break
        cands = _starts(screen, feas, front.step, n_starts)
        if start is not None:
            cands.append(start)
        best = None
        for c in cands:
            b = _zoom(region, scenario, acts, c, front.step, cons, dt=dt_fine,
                      gain_tol=gain_tol, dt_coarse=dt_screen, drop=drop)
            if b is not None and (best is None or b.ratio[0] < best.ratio[0]):
                best = b
        if best is None:
            i = int(np.flatnonzero(feas)[np.argmin(screen.ratio[feas])])
            rec = (float(screen.kp[i]), float(screen.kd[i]))
            break
        rec = start = (float(best.kp[0]), float(best.kd[0]))
        mc = simulate_extremes(rec[0], rec[1], draws[:, 0], draws[:, 1], draws[:, 2],
                               vehicle=v, t0=scenario.simulation_span[0],
                               t_final=scenario.simulation_span[1], dt=dt_fine,
                               loop_delay=loop_delay_of(scenario))
        vals = np.stack([mc.delta_abs_max, mc.delta_rate_abs_max, np.abs(mc.psi_final)], 1)
        search = worst_case_search(rec[0], rec[1], scenario, seeds=draws, seed_values=vals,
                                   max_iter=search_iter)
        worse = []
        if search.value("peak_delta") > cons.bound:
            worse.append(search.worst["peak_delta"])
        if cons.rate is not None and search.value("peak_delta_rate") > cons.rate:
            worse.append(search.worst["peak_delta_rate"])
        if search.value("psi_t1") / abs(v.psi0) > best.ratio[0] + 1e-4:
            worse.append(search.worst["psi_t1"])
        new = [np.array([w.member[k] for k in ("tau1", "tau2", "zeta", "a_error_t0",
                                              "a_error_t1")]) for w in worse]
        known = {tuple(np.round(a, 12)) for a in acts}
        new = [a for a in new if tuple(np.round(a, 12)) not in known]
        if not new:
            break
        acts = np.unique(np.vstack([acts, *new]), axis=0)
        notes.append(f"the worst-case search found {len(new)} member(s) worse than the design "
                     f"set at ({rec[0]:.4f}, {rec[1]:.4f}); added to the design set, re-solved")
    fallback = rec is None
    feasible = not fallback and not drop
    binding: tuple[str, ...] = () if fallback else drop
    if fallback:
        i0 = cons.least_violating(screen)
        binding, i = cons.relaxation(screen)
        rec = (float(screen.kp[i]), float(screen.kd[i]))
        viol = {k: float(x[i]) for k, x in cons.violations(screen).items()}
        notes.append("no certified pair meets every requirement over the design set; the "
                     "fewest to relax: " + ", ".join(REQUIREMENT_LABELS[k][0] for k in binding)
                     + ". The pair shown meets every other requirement over the design set "
                     "and misses these the least ("
                     + ", ".join(f"{REQUIREMENT_LABELS[k][0]} by {max(viol[k], 0.0):.4g} "
                                 f"{REQUIREMENT_LABELS[k][1]}" for k in binding) + ")"
                     + ("" if i == i0 else
                        f"; the pair with the smallest largest relative violation, "
                        f"({screen.kp[i0]:.4g}, {screen.kd[i0]:.4g}), misses "
                        f"{sum(int(v[0] > 0) for v in cons.violations(screen.take([i0])).values())}"
                        " requirements instead"))
        search = worst_case_search(rec[0], rec[1], scenario, seeds=draws, max_iter=search_iter)
    marks = [_mark("recommended", rec[0], rec[1], region, scenario, acts, draws, dt_fine,
                   dt_check)]
    if paper_gains is not None:
        marks.append(_mark(f"paper ({paper_gains[0]:g}, {paper_gains[1]:g})", *paper_gains,
                           region, scenario, acts, draws, dt_fine, dt_check))
    for label, (p, d) in dict(extra_marks or {}).items():
        marks.append(_mark(label, p, d, region, scenario, acts, draws, dt_fine, dt_check))
    t0, t1 = scenario.simulation_span
    if drop and not fallback:
        notes.append(f"the attitude target |psi({t1:g} s)|/|psi({t0:g} s)| <= {cons.ratio:g} "
                     "cannot be met by a certified pair meeting every other requirement over "
                     f"the design set: the best such pair achieves {marks[0].ratio:.4g} (short "
                     f"by {marks[0].ratio - cons.ratio:.4g}); it is shown, meeting the others")
    if feasible and marks[0].ratio >= 1.0:
        notes.append(f"within the requirements no certified pair reduces the yaw error over "
                     f"[{t0:g}, {t1:g}] s for every actuator: the best worst "
                     f"|psi(t1)|/|psi(t0)| is {marks[0].ratio:.3f} (the span is too short "
                     "for the correction the engine travel allows)")
    crit = (f"minimise the worst |psi({t1:g} s)|/|psi({t0:g} s)| over the design set "
            f"(simulated from t0 = {t0:g} s with the vehicle's initial state) subject to "
            + "; ".join(REQUIREMENT_LABELS[k][0] for k in cons.stated())
            + f" (bound {cons.bound:.4g} rad = limit {cons.limit:.4g} - back-off "
            f"{cons.backoff:.3g} rad) and (Kp, Kd) in the certified region; pattern search to "
            f"{gain_tol:g} in the gains from the {n_starts} best front pairs; the design set "
            "(box corners) grown by the worst members a global search finds "
            f"(seeded by a {int(n_mc)}-run Monte Carlo, seed {seed})")
    return ParetoDesign(rec, cons.limit, cons.backoff, crit, front, tuple(marks), int(n_mc),
                        int(seed), float(gain_tol), float(cons.damping or 0.0), tuple(notes),
                        feasible=feasible, binding=binding, constraints=cons, screen=screen,
                        search=search, design_set=acts)

"""The recommended gains on the trade-off front: criterion, search and confirmation.

The criterion (stated in :attr:`ParetoDesign.criterion`)::

    minimise J(k) = max_A |psi(t1)| / |psi(0)|
    subject to P(k) = max_A max_t |delta(t)| <= limit - backoff,
               worst dominant yaw-mode damping >= min_damping,
               k = (Kp, Kd) in the certified region,

over the design set ``A`` (the 8 box corners, grown by any Monte Carlo actuator found
worse). It is solved by a shrinking-pattern search (a 7 x 7 grid of spacing halved down to
``gain_tol``) from the best pair of the front of :func:`robustyaw.design.pareto.pareto_front`
and confirmed by a seeded Monte Carlo over the box (every integrator step checked).

Certified: region membership. Sampled evidence: every J, P and damping figure.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.design.damping import screening_damping
from robustyaw.design.pareto import ParetoFront, pareto_front
from robustyaw.design.performance import worst_case_performance
from robustyaw.errors import RegionError
from robustyaw.model.published import PAPER_GAINS
from robustyaw.sim.integrate import simulate_extremes
from robustyaw.sim.montecarlo import box_draws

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

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {"label": self.label, "kp": self.kp, "kd": self.kd, "certified": self.certified,
                "worst_damping": self.damping,
                "design_set_peak_delta": self.peak, "design_set_psi_ratio": self.ratio,
                "monte_carlo_peak_delta": self.mc_peak,
                "monte_carlo_psi_ratio": self.mc_ratio,
                "monte_carlo_worst_peak_actuator": list(self.mc_worst_peak_actuator),
                "monte_carlo_worst_ratio_actuator": list(self.mc_worst_ratio_actuator)}


@dataclass(frozen=True)
class ParetoDesign:
    """The trade-off front, the recommended gains and the criterion behind them.

    Attributes
    ----------
    recommended : (float, float)
        (Kp, Kd) minimising the worst correction ratio under the engine limit.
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

    def mark(self, label: str) -> Mark:
        """The mark with this label."""
        for m in self.marks:
            if m.label == label:
                return m
        raise KeyError(f"no mark {label!r}; marks: {[m.label for m in self.marks]}")

    def summary(self) -> str:
        """Criterion, marks and notes as text."""
        lines = [f"Trade-off over the certified region [sampled evidence]: {self.criterion}",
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
            "t_span": list(self.front.t_span), "n_mc": self.n_mc, "seed": self.seed,
            "design_set": self.front.design_set.tolist(),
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
        ax.axvline(self.limit, color="C3", ls="--", lw=1, label="engine limit (5 deg)")
        styles = {"recommended": ("D", "blue", 8), "paper (1.33, 0.2)": ("*", "red", 13)}
        for i, m in enumerate(self.marks):
            marker, color, ms = styles.get(m.label, ("s", f"C{i + 4}", 7))
            ax.plot(m.peak, m.ratio, marker, color=color, ms=ms, ls="none",
                    label=f"{m.label} ({m.kp:.3g}, {m.kd:.3g})")
        top = max(1.2, float(np.max([m.ratio for m in self.marks] + [1.0])) * 1.1)
        ax.set_ylim(0.0, top)
        ax.set_xlim(0.0, min(float(c.peak.max()), 3.2 * self.limit))
        ax.set_xlabel("worst peak |delta| over the design set [rad]")
        ax.set_ylabel("worst |psi(t1)| / psi(0)")
        ax.set_title("Attitude correction vs engine deflection over the certified region\n"
                     "(sampled evidence: box corners + Monte Carlo actuators)", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
        return ax


def _zoom(region, scenario, acts, start, step, *, bound, min_damping, t_span, dt, gain_tol,
          dt_coarse=None, n=7, n_dense=41):
    """Shrinking-pattern search: min ratio s.t. peak <= bound (and the damping floor)."""
    kp, kd = start
    best = None
    # a dense first look (n_dense x n_dense at 1/8 of the front step, +-2.5 front steps),
    # then n x n grids of halving spacing around the best feasible pair
    sp, sd = step[0] / 8, step[1] / 8
    size = n_dense
    while True:
        off = np.arange(size) - size // 2
        size = n
        P, D = np.meshgrid(kp + sp * off, kd + sd * off)
        p, d = P.ravel(), D.ravel()
        ok = (p >= scenario.kp_range[0]) & (d >= scenario.kd_range[0])
        ok &= np.asarray(region.certified.contains(p, d), bool)
        coarse = dt_coarse is not None and max(sp, sd) > 16 * gain_tol
        if not ok.any():
            if best is None or max(sp, sd) <= gain_tol:
                return best
            sp, sd = sp / 2, sd / 2
            continue
        w = worst_case_performance(p[ok], d[ok], acts, vehicle=scenario.vehicle,
                                   t_span=t_span, dt=dt_coarse if coarse else dt)
        feas = w.peak <= bound
        if min_damping > 0 and feas.any():
            feas &= screening_damping(scenario, w.kp, w.kd) >= min_damping
        if feas.any():
            i = int(np.argmin(np.where(feas, w.ratio, np.inf)))
            best = w.take(np.array([i]))
            kp, kd = float(w.kp[i]), float(w.kd[i])
        elif best is None:
            return None
        if max(sp, sd) <= gain_tol:
            return best
        sp, sd = sp / 2, sd / 2


def _starts(front: ParetoFront, bound: float, min_damping: float, n: int):
    """The ``n`` best feasible evaluated pairs, each at least 4 front steps from the others."""
    c = front.candidates
    ok = np.flatnonzero((c.peak <= bound) & (front.damping >= min_damping))
    ok = ok[np.argsort(c.ratio[ok])]
    sp, sd = front.step
    out: list[tuple[float, float]] = []
    for i in ok:
        if all(abs(c.kp[i] - p) > 4 * sp or abs(c.kd[i] - d) > 4 * sd for p, d in out):
            out.append((float(c.kp[i]), float(c.kd[i])))
        if len(out) >= n:
            break
    return out


def _per_actuator(kp, kd, acts, vehicle, t_span, dt):
    """Peak |delta| and correction ratio of one pair for every actuator of ``acts``."""
    e = simulate_extremes(kp, kd, acts[:, 0], acts[:, 1], acts[:, 2], vehicle=vehicle,
                          t0=t_span[0], t_final=t_span[1], dt=dt)
    return e.delta_abs_max, np.abs(e.psi_final) / abs(vehicle.psi0)


def _mark(label, kp, kd, region, scenario, acts, draws, t_span, dt, dt_check) -> Mark:
    v = scenario.vehicle
    w = worst_case_performance(kp, kd, acts, vehicle=v, t_span=t_span, dt=dt)
    peak, ratio = _per_actuator(kp, kd, draws, v, t_span, dt_check)
    return Mark(label, float(kp), float(kd), bool(region.certified.contains(kp, kd)),
                float(screening_damping(scenario, kp, kd)), float(w.peak[0]), float(w.ratio[0]),
                float(peak.max()), float(ratio.max()),
                tuple(map(float, draws[np.argmax(peak)])),
                tuple(map(float, draws[np.argmax(ratio)])))


def pareto_design(
    region,
    scenario,
    *,
    t_span: tuple[float, float] = (0.0, 0.7),
    n_grid: int = 25,
    levels: int = 4,
    n_mc: int = 1000,
    seed: int = 0,
    backoff: float = 1e-5,
    gain_tol: float = 1e-4,
    dt_screen: float = 1e-3,
    dt_fine: float = 2e-4,
    dt_check: float = 1e-4,
    min_damping: float = 0.1,
    paper_gains: tuple[float, float] = PAPER_GAINS,
    extra_marks: dict[str, tuple[float, float]] | None = None,
    limit_only_mark: bool = True,
    max_rounds: int = 3,
    ratio_tol: float = 1e-4,
    n_starts: int = 3,
) -> ParetoDesign:
    """Pareto front and the recommended gains (criterion in the module docstring).

    Parameters
    ----------
    region : GainRegion
        Its ``certified.contains(kp, kd)`` defines the admissible pairs.
    scenario : Scenario
        Actuator box, gain window, vehicle (initial values, engine limit).
    t_span : (float, float)
        Simulated span (s); the paper's is 0 to 0.7 s from ``psi(0) = psi'(0) = 0.044``.
    n_grid, levels : int
        Coarse grid and refinement levels of :func:`pareto_front`.
    n_mc, seed : int
        Monte Carlo confirmation: ``n_mc`` actuators (the 8 corners first), seeded draws.
    backoff : float
        The constraint is ``P <= limit - backoff`` (rad) at the search step ``dt_fine``,
        so that the confirmation at ``dt_check`` cannot exceed the limit by integrator
        error (about 1e-6 rad between the two steps on the paper's case).
    gain_tol : float
        Final spacing of the pattern search in both gains.
    dt_screen, dt_fine, dt_check : float
        Integrator steps (s) of the front, the search and the Monte Carlo confirmation.
    min_damping : float
        Floor on the worst dominant yaw-mode damping over the sampled frozen-time family
        (:func:`robustyaw.design.damping.worst_case_damping`). Without it the optimum of
        the limit-constrained problem sits on the boundary of the stable region (paper
        scenario: damping about 0.002), which no one would fly; 0 removes the floor.
    extra_marks : dict, optional
        More named pairs to place on the plot (e.g. a previous recommendation).
    limit_only_mark : bool
        With a damping floor, also solve the problem without it and mark that optimum.
    n_starts : int
        Pattern searches started from the best feasible front pairs (mutually at least
        4 front steps apart); the best result is kept (the feasible set can be a narrow
        wedge where the limit and the damping floor are both active).
    max_rounds : int
        Times the design set may grow by Monte Carlo actuators worse than it (peak above
        the limit, or ratio above the design set's by more than ``ratio_tol``).

    Raises
    ------
    RegionError
        When no certified pair of the design window exists.
    """
    v = scenario.vehicle
    limit = v.delta_limit
    backoff = float(backoff)
    if not 0.0 <= backoff < limit:
        raise RegionError(f"`backoff` must be in [0, {limit}) rad, got {backoff!r}")
    min_damping = float(min_damping)
    draws = box_draws(scenario.tau1, scenario.tau2, scenario.zeta, int(n_mc), seed)
    acts = draws[:8].copy()
    notes: list[str] = []
    start = None
    rec = None
    for _ in range(int(max_rounds) + 1):
        front = pareto_front(region, scenario, design_set=acts, t_span=t_span, n_grid=n_grid,
                             levels=levels, dt=dt_screen, min_damping=min_damping)
        i = front.best_within(limit - backoff, min_damping)
        if i < 0:
            j = int(np.argmin(front.candidates.peak))
            rec = (float(front.candidates.kp[j]), float(front.candidates.kd[j]))
            notes.append("no certified pair keeps |delta| within the engine limit over the "
                         f"design set with worst damping >= {min_damping:g}; the pair with "
                         "the smallest peak is shown")
            break
        cands = _starts(front, limit - backoff, min_damping, n_starts)
        if start is not None:
            cands.append(start)
        best = None
        for c in cands:
            b = _zoom(region, scenario, acts, c, front.step, bound=limit - backoff,
                      min_damping=min_damping, t_span=t_span, dt=dt_fine, gain_tol=gain_tol,
                      dt_coarse=dt_screen)
            if b is not None and (best is None or b.ratio[0] < best.ratio[0]):
                best = b
        if best is None:
            rec = cands[0]
            break
        rec = start = (float(best.kp[0]), float(best.kd[0]))
        peak, ratio = _per_actuator(rec[0], rec[1], draws, v, t_span, dt_check)
        add = []
        if peak.max() > limit:
            add.append(draws[np.argmax(peak)])
        if ratio.max() > best.ratio[0] + ratio_tol:
            add.append(draws[np.argmax(ratio)])
        known = {tuple(a) for a in acts}
        add = [a for a in add if tuple(a) not in known]
        if not add:
            break
        acts = np.unique(np.vstack([acts, *add]), axis=0)
        notes.append(f"the Monte Carlo found {len(add)} actuator(s) worse than the design set "
                     f"at ({rec[0]:.4f}, {rec[1]:.4f}); added to the design set, re-solved")
    marks = [_mark("recommended", rec[0], rec[1], region, scenario, acts, draws, t_span,
                   dt_fine, dt_check),
             _mark(f"paper ({paper_gains[0]:g}, {paper_gains[1]:g})", *paper_gains, region,
                   scenario, acts, draws, t_span, dt_fine, dt_check)]
    extra = dict(extra_marks or {})
    j = front.best_within(limit - backoff)
    if limit_only_mark and min_damping > 0 and j >= 0:
        b = _zoom(region, scenario, acts, (front.candidates.kp[j], front.candidates.kd[j]),
                  front.step, bound=limit - backoff, min_damping=0.0, t_span=t_span,
                  dt=dt_fine, gain_tol=gain_tol, dt_coarse=dt_screen)
        if b is not None:
            extra = {"limit-only optimum": (float(b.kp[0]), float(b.kd[0])), **extra}
    for label, (p, d) in extra.items():
        marks.append(_mark(label, p, d, region, scenario, acts, draws, t_span, dt_fine,
                           dt_check))
    crit = (f"minimise the worst |psi({t_span[1]:g})|/psi(0) over the design set subject to "
            f"worst max|delta| <= {limit:.4f} - {backoff:g} rad, worst dominant damping >= "
            f"{min_damping:g} and (Kp, Kd) in the certified region; pattern search to "
            f"{gain_tol:g} in the gains from the {n_starts} best front pairs, "
            f"confirmed by a {int(n_mc)}-run Monte Carlo (seed {seed}, corners included)")
    feasible_found = not any(n.startswith("no certified pair") for n in notes)
    if feasible_found and marks[0].ratio >= 1.0:
        notes.append(f"within the engine limit no certified pair reduces the yaw error over "
                     f"[{t_span[0]:g}, {t_span[1]:g}] s for every actuator: the best worst "
                     f"|psi(t1)|/psi(0) is {marks[0].ratio:.3f}")
    if feasible_found and marks[0].mc_peak > limit:
        notes.append(f"the Monte Carlo exceeds the engine limit at the recommended gains "
                     f"({marks[0].mc_peak:.5f} rad) after {max_rounds} rounds")
    return ParetoDesign(rec, limit, backoff, crit, front, tuple(marks), int(n_mc), int(seed),
                        float(gain_tol), min_damping, tuple(notes))

"""The report's sections, one function each, in reading order.

Each function takes the :class:`Context` and returns a :class:`~.data.Section`. It
imports the analysis it needs when it runs, so a missing or failing analysis turns
into a section marked "not available: <reason>" (see :func:`run_section`) instead of
a crash or an invented number.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.actuator import PUBLISHED_ROOTS, DetailedSteeringMachine
from robustyaw.report.data import Evidence, Section, Table, fmt, jsonable, unavailable_reason
from robustyaw.report.figures import (
    _match_roots,
    mark_gains,
    render,
    roots_figure,
    stability_areas_figure,
)

__all__ = ["Context", "PAPER_GAINS", "PAPER_ACTUATOR", "run_section"]

#: Section 6 of the paper: the chosen gains and the actuator they were chosen for.
PAPER_GAINS = (1.33, 0.2)
PAPER_ACTUATOR = (0.001, 0.02, 0.4)


@dataclass
class Context:
    """Shared state of one report run.

    ``store`` passes result objects between sections (region -> design -> checks);
    ``progress(desc)`` returns a callback ``f(fraction_done)`` (a no-op when quiet).
    """

    scenario: Any
    fast: bool = False
    seed: int = 0
    progress: Callable[[str], Callable[[float], None]] = lambda desc: (lambda f: None)
    store: dict[str, Any] = field(default_factory=dict)
    seeds: dict[str, int] = field(default_factory=dict)
    tolerances: dict[str, Any] = field(default_factory=dict)
    strict: bool = False

    @property
    def gains(self) -> dict[str, tuple[float, float] | None]:
        """Paper gains and (when the design step ran) recommended gains."""
        return {"paper gains": PAPER_GAINS, "recommended gains": self.store.get("recommended")}


def run_section(fn: Callable[[Context], Section], ctx: Context, key: str, title: str,
                required: dict[str, Any] | None = None) -> Section:
    """Run one section function; on failure keep the section with the reason.

    ``required`` holds the keys the section's results must always have (``None``
    values when the analysis did not run), so ``results.json`` has a fixed shape.
    """
    try:
        sec = fn(ctx)
    except Exception as exc:  # noqa: BLE001 - every failure becomes an explicit "not available"
        if ctx.strict and not isinstance(exc, ImportError):
            raise
        sec = Section(key=key, title=title, evidence=Evidence.UNAVAILABLE)
        sec.mark_unavailable(unavailable_reason(exc))
    base = jsonable(required or {})
    sec.results = _merge(base, jsonable(sec.results))
    sec.results.setdefault("available", sec.available)
    return sec


def _merge(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def _module(name: str):
    return importlib.import_module(_STAGES[name])


_STAGES = {"paper": "robustyaw.reproduction.paper", "region": "robustyaw.region.gain_region",
           "design": "robustyaw.design.recommend", "checks": "robustyaw.region.checks",
           "timevarying": "robustyaw.timevarying.certify",
           "timevarying_region": "robustyaw.timevarying.ray_region",
           "sim": "robustyaw.sim.integrate", "montecarlo": "robustyaw.sim.montecarlo"}


# ----------------------------------------------------------------------------- scenario
def scenario_section(ctx: Context) -> Section:
    """The scenario and the modelling assumptions behind every later statement."""
    sc = ctx.scenario
    d = sc.to_dict()
    a0, a1 = sc.a_range
    rows = [
        ("name", str(sc.name), ""),
        ("tau1", fmt(list(sc.tau1)), "s, steering-machine time constant (eq. 11)"),
        ("tau2", fmt(list(sc.tau2)), "s, steering-machine time constant (eq. 11)"),
        ("zeta", fmt(list(sc.zeta)), "steering-machine damping ratio (eq. 11)"),
        ("t", fmt(list(sc.t)), "s, burn window (continuous interval)"),
        ("a_psidelta", f"[{a0:.4g}, {a1:.4g}]", "1/s^2, exact range over the window (eq. 15)"),
        ("a_rel_error", fmt(sc.a_rel_error), "relative error on a_psidelta"),
        ("kp_range", fmt(list(sc.kp_range)), "gain window, Kp"),
        ("kd_range", fmt(list(sc.kd_range)), "s, gain window, Kd"),
        ("delta_limit", fmt(sc.vehicle.delta_limit), "rad, engine deflection limit (5 deg)"),
        ("digest", sc.digest(), "SHA-256 of the scenario data"),
    ]
    sec = Section("scenario", "Scenario and assumptions", Evidence.MODEL,
                  results={**d, "digest": sc.digest(), "a_range": [a0, a1]})
    sec.paragraphs = [
        "Assumptions used throughout: the steering machine is the reduced 3rd-order model "
        "(eq. 11) with tau1, tau2, zeta anywhere in their intervals; the yaw dynamics are "
        "psi'' = a_psidelta(t) delta + M_z(t) with aerodynamic terms neglected (third stage); "
        "a_psidelta is the paper's polynomial fit (eq. 15), negative over the window; the "
        "lateral displacement z is not controlled (it is simulated and reported only); the PD "
        "law is u_c = Kp psi + Kd psi'.",
        "Frozen-time statements (stability areas, robust gain region, vertex and Kharitonov "
        "checks) treat a_psidelta as an uncertain constant in its range; the time-varying "
        "guarantee, where available, also bounds its rate of change.",
    ]
    sec.tables = [Table("Scenario", ("key", "value", "meaning"), tuple(rows))]
    return sec


# ----------------------------------------------------------------------------- actuator
def actuator_section(ctx: Context) -> Section:
    """Detailed steering machine: computed characteristic roots against the paper's."""
    sm = DetailedSteeringMachine()
    computed = {"open_loop": sm.open_loop_roots(), "closed_loop": sm.closed_loop_roots()}
    rows = []
    res_rows = []
    for model, ref in PUBLISHED_ROOTS.items():
        for pub, com in _match_roots(ref, computed[model]):
            err = abs(pub - com)
            rows.append((model.replace("_", " "), fmt(pub, 6), fmt(com, 6), fmt(err, 3),
                         f"{100 * err / abs(pub):.3f}"))
            res_rows.append({"model": model, "published": pub, "computed": com,
                             "abs_error": err, "rel_error": err / abs(pub)})
    errs = [sm.approximation_error(bw) for bw in (1.0, 10.0, 30.0, 100.0)]
    red = sm.reduced()
    sec = Section("actuator", "Steering-machine models", Evidence.MODEL)
    sec.results = {"roots": res_rows,
                   "reduced_model": {"tau1": red.tau1, "tau2": red.tau2, "zeta": red.zeta},
                   "reduction_error": errs, "loop_gain": sm.loop_gain, "k4": sm.k4,
                   "feedback_sign": sm.feedback_sign}
    sec.paragraphs = [
        "Detailed 6th-order electro-hydraulic model (eqs. 1-6, Table 1 as decoded in "
        "MODEL.md). Inferred values: m1 = 4.5e-3 kg, T3 = 0.01 s, b4 = 20 kg/s, and the loop "
        f"gain k1 ks K2 K4 = {abs(sm.loop_gain):.3g} (k4 = {sm.k4:.3g}) with the scan's "
        "positive-at-DC feedback sign; these reproduce the published roots' structure. The "
        "remaining differences (about 0.03 % of the root magnitude) are reported, not tuned "
        "away.",
        f"Dropping the fast rod and spool stages gives the reduced model tau1 = {red.tau1:g} s, "
        f"tau2 = {red.tau2:g} s, zeta = {red.zeta:g}: a corner of the default box.",
    ]
    sec.tables = [
        Table("Characteristic roots (1/s): published (paper, after eq. 9) vs computed",
              ("model", "published", "computed", "|difference|", "relative %"), tuple(rows),
              Evidence.MODEL),
        Table("Reduced (eq. 11) vs detailed model, unit-DC-gain frequency responses",
              ("bandwidth (rad/s)", "max relative error", "max phase error (deg)"),
              tuple((fmt(e["bandwidth"]), fmt(e["max_relative_error"], 3),
                     fmt(e["max_phase_error_deg"], 3)) for e in errs), Evidence.MODEL),
    ]
    sec.figures = [render(roots_figure(PUBLISHED_ROOTS, computed), key="actuator_roots",
                          title="Steering-machine roots, published vs computed",
                          caption="Crosses: roots printed in the paper; circles: roots of "
                                  "this package's detailed model. Model check.",
                          evidence=Evidence.MODEL.label)]
    return sec


# ----------------------------------------------------------------------------- areas
def _grid_area(tau1, tau2, zeta, a, bounds, n):
    """Hurwitz test on an n x n gain grid: area estimate of one member (cell centres)."""
    (k0, k1), (d0, d1) = bounds
    kp = k0 + (np.arange(n) + 0.5) * (k1 - k0) / n
    kd = d0 + (np.arange(n) + 0.5) * (d1 - d0) / n
    KP, KD = np.meshgrid(kp, kd, indexing="ij")
    p0, p1, p2 = characteristic_coefficients(tau1, tau2, zeta, a)
    ok = hurwitz_stable(p0 + KP[..., None] * p1 + KD[..., None] * p2)
    return float(ok.mean() * (k1 - k0) * (d1 - d0))


def stability_areas_section(ctx: Context) -> Section:
    """Single-member stability areas (paper Figs. 12-14) by D-partition, grid cross-check."""
    paper = _module("paper")
    vehicle = ctx.scenario.vehicle
    n_grid = 81 if ctx.fast else 201
    ctx.tolerances["stability_areas.cross_check_grid"] = f"{n_grid} x {n_grid}"
    taus = paper.FIG12_TAUS[::2] if ctx.fast else paper.FIG12_TAUS
    t12, z12 = paper.FIG12_T, paper.FIG12_ZETA
    cases = []
    for fig, vary in (("Fig. 12", "tau1"), ("Fig. 13", "tau2")):
        members = [((tau, 0.01) if vary == "tau1" else (0.01, tau), tau) for tau in taus]
        # one window per panel that holds every member's whole area (paper.gain_window)
        wins = [paper.gain_window(a1, a2, z12, vehicle.a_psidelta(t12)) for (a1, a2), _ in members]
        bounds = ((0.0, max(w[0][1] for w in wins)), (0.0, max(w[1][1] for w in wins)))
        for (a1, a2), tau in members:
            cases.append((fig, t12, a1, a2, z12, bounds, f"{vary} = {tau:.2f} s"))
    t1, t2, z = PAPER_ACTUATOR
    cases.append(("Fig. 14", 0.6, t1, t2, z, ((0.0, 400.0), (0.0, 25.0)), "t = 0.6 s"))
    rows, res, panels = [], [], {}
    for fig, t, t1, t2, z, bounds, label in cases:
        reg = paper.member_region(t1, t2, z, t, vehicle, bounds=bounds)
        a = vehicle.a_psidelta(t)
        grid = _grid_area(t1, t2, z, a, bounds, n_grid)
        published = "Kp to ~340, Kd to ~22" if fig == "Fig. 14" else "-"
        rows.append((fig, fmt(t), fmt(t1), fmt(t2), fmt(z), fmt(reg.area), fmt(grid),
                     fmt(reg.max_k1), fmt(reg.max_k2), published))
        res.append({"figure": fig, "t": t, "tau1": t1, "tau2": t2, "zeta": z,
                    "bounds": bounds, "area": reg.area, "grid_area": grid,
                    "kp_max": reg.max_k1, "kd_max": reg.max_k2,
                    "polygons": [np.asarray(p).tolist() for p in reg.polygons]})
        panels.setdefault(fig, {"bounds": bounds, "curves": [], "t": t, "z": z})

        def draw(ax, color, reg=reg, label=label):
            for i, poly in enumerate(reg.polygons):
                poly = np.asarray(poly)
                ax.fill(poly[:, 0], poly[:, 1], color=color, alpha=0.12)
                ax.plot(poly[:, 0], poly[:, 1], color=color, lw=1.2,
                        label=label if i == 0 else None)

        panels[fig]["curves"].append({"label": label, "draw": draw})
    titles = {"Fig. 12": f"Fig. 12: tau1 varied, tau2 = 0.01 s\nt = {t12} s, zeta = {z12}",
              "Fig. 13": f"Fig. 13: tau2 varied, tau1 = 0.01 s\nt = {t12} s, zeta = {z12}",
              "Fig. 14": f"Fig. 14: tau1 = {t1} s, tau2 = {t2} s\nt = 0.6 s, zeta = {z}"}
    fig = stability_areas_figure([{**p, "title": titles[k]} for k, p in panels.items()])
    ax14 = fig.axes[-1]
    mark_gains(ax14, {"paper gains": PAPER_GAINS})
    ax14.legend(fontsize=7, loc="upper right")
    sec = Section("stability_areas", "Stability areas of single members (paper Figs. 12-14)",
                  Evidence.MEMBER, results={"cases": res, "grid": n_grid})
    sec.paragraphs = [
        "Each area is the exact stable set of one frozen member (D-partition, eq. 19) in the "
        "gain window of its panel (large enough to hold the whole area); the Hurwitz-grid "
        f"column is an independent sampled cross-check ({n_grid} x {n_grid} cell centres). "
        "These areas are NOT robust: they hold for the listed parameter values only. "
        "The paper's instant and damping for Figs. 12-13 are "
        f"read as t = {t12} s and zeta = {z12} (inferred from the text).",
    ]
    sec.tables = [Table("Single-member stability areas",
                        ("figure", "t (s)", "tau1 (s)", "tau2 (s)", "zeta", "area (D-partition)",
                         "area (Hurwitz grid)", "Kp max", "Kd max", "published"),
                        tuple(rows), Evidence.MEMBER)]
    sec.figures = [render(fig, key="stability_areas", title="Stability areas (Figs. 12-14)",
                          caption="Stable gain sets of single frozen members (D-partition). "
                                  "Single member, not a robust result.",
                          evidence=Evidence.MEMBER.label)]
    return sec

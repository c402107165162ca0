"""The reproduction of the source paper (docs/citation.md), for the paper's scenario only.

Published numbers beside this package's: steering-machine roots, single-member stability
areas (Figs. 12-14) and the section-6 simulation. Rendered from ``results.json`` data.
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure

from robustyaw.model.actuator import PUBLISHED_ROOTS
from robustyaw.report.data import Evidence, Section, Table, fmt
from robustyaw.report.figures import render, roots_figure, stability_areas_figure

__all__ = ["reproduction_section"]


def _c(z) -> complex:
    return complex(z[0], z[1])


def reproduction_section(d: dict[str, Any], study: Any) -> Section | None:
    """The paper reproduction section, or ``None`` when the scenario is not the paper's."""
    rep = d.get("paper_reproduction")
    if rep is None:
        return None
    sec = Section("paper_reproduction", "Reproduction of the source paper", Evidence.MODEL)
    if not rep.get("available"):
        return sec.mark_unavailable(rep.get("reason"))
    roots = tuple((r["model"].replace("_", " "), fmt(_c(r["published_per_s"]), 6),
                   fmt(_c(r["computed_per_s"]), 6), fmt(r["abs_error_per_s"], 3),
                   f"{100 * r['rel_error']:.3f}") for r in rep["roots"])
    red = rep["reduced_model"]
    areas = tuple((a["figure"], a["label"], fmt(a["tau1_s"]), fmt(a["tau2_s"]), fmt(a["zeta"]),
                   fmt(a["area_s"]), fmt(a["grid_area_s"]), fmt(a["kp_max"]),
                   fmt(a["kd_max_s"]),
                   "Kp to ~340, Kd to ~22" if a["figure"] == "Fig. 14" else "-")
                  for a in rep["stability_areas"])
    sim = rep["simulation"]
    lo, hi = sim["published_delta_range_rad"]
    sec.paragraphs = [
        "The source paper (docs/citation.md) studies this scenario; its published numbers are "
        "set beside ours. The detailed steering machine uses the decoded Table 1 of "
        "docs/model.md: m1 = 4.5e-3 kg, T3 = 0.01 s and b4 = 20 kg/s are inferred from the "
        f"published roots, and the loop gain k1 ks K2 K4 = {abs(rep['loop_gain']):.3g} "
        f"(k4 = {rep['k4']:.3g}) with the scan's feedback sign; the remaining differences "
        "(about 0.03 % of the root magnitudes) are reported, not tuned away.",
        f"Dropping the fast rod and spool stages gives the reduced model tau1 = "
        f"{red['tau1_s']:g} s, tau2 = {red['tau2_s']:g} s, zeta = {red['zeta']:g}, a corner of "
        "this scenario's box.",
        "Stability areas are those of single frozen members (D-partition), NOT robust results; "
        f"the Hurwitz-grid column is an independent cross-check ({rep['cross_check_grid']} x "
        f"{rep['cross_check_grid']} cell centres). The instant and damping of Figs. 12-13 are "
        f"read as t = {rep['published']['fig12_t_s']} s and zeta = "
        f"{rep['published']['fig12_zeta']} (inferred from the text).",
        f"The paper's simulation (section 6): Kp = {fmt(sim['kp'])}, Kd = {fmt(sim['kd_s'])} s "
        f"with tau1 = {sim['actuator']['tau1_s']:g} s, tau2 = {sim['actuator']['tau2_s']:g} s, "
        f"zeta = {sim['actuator']['zeta']:g}; it publishes delta in [{lo}, {hi}] rad.",
    ]
    sec.tables = [
        Table("Steering-machine characteristic roots (1/s): published vs computed",
              ("model", "published", "computed", "|difference|", "relative %"), roots,
              Evidence.MODEL),
        Table("Single-member stability areas (Figs. 12-14)",
              ("figure", "member", "tau1 (s)", "tau2 (s)", "zeta", "area (s)",
               "area, Hurwitz grid (s)", "Kp max", "Kd max (s)", "published"), areas,
              Evidence.MEMBER),
        Table("The paper's simulation: engine deflection (rad)",
              ("quantity", "published", "this package"),
              (("delta min", fmt(lo), fmt(sim["delta_min_rad"], 4)),
               ("delta max", fmt(hi), fmt(sim["delta_max_rad"], 4)),
               ("psi at 0.7 s (rad)", "tends to 0", fmt(sim["psi_final_rad"], 3))),
              Evidence.SIMULATION),
    ]
    p = getattr(study, "paper", None) if study is not None else None
    if p is not None:
        sec.figures.append(render(
            roots_figure(PUBLISHED_ROOTS, p.computed_roots), key="paper_roots",
            title="Steering-machine roots, published vs computed",
            caption="Crosses: roots printed in the paper; circles: this package's detailed "
                    "model.", evidence=Evidence.MODEL.label))
        sec.figures.append(render(
            stability_areas_figure(p.areas, (sim["kp"], sim["kd_s"])), key="paper_areas",
            title="Stability areas of single members (Figs. 12-14)",
            caption="Stable gain sets of single frozen members (D-partition). Single members, "
                    "not a robust result.", evidence=Evidence.MEMBER.label))
        fig = p.simulation.plot(Figure(figsize=(7.2, 5.0)))
        sec.figures.append(render(
            fig, key="paper_simulation", title="The paper's simulation (section 6)",
            caption="Time-varying model with disturbances for the paper's gains and actuator; "
                    "dashed: engine limit.", evidence=Evidence.SIMULATION.label))
    return sec

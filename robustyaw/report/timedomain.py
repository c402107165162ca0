"""Report sections in the time domain: Monte Carlo envelope, simulations, the witness.

Simulations are evidence for the simulated cases only; the Monte Carlo envelope is
sampled evidence over the scenario's actuator box; the witness is a counter-example
(a gain pair outside the certified region with an unstable member, checked by its
roots). Numbers come from ``results.json`` data, time series from the result objects.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from robustyaw.report.data import Evidence, Section, Table, compared, fmt, gain_text, pct
from robustyaw.report.design_tables import span_text
from robustyaw.report.figures import render, witness_figure
from robustyaw.report.figures_loop import envelope_figure, simulation_figure
from robustyaw.report.sections import pair_name

__all__ = ["monte_carlo_section", "simulation_section", "witness_section"]


def _actuator(a: dict) -> str:
    return (f"tau1 = {a['tau1_s']:.4g} s, tau2 = {a['tau2_s']:.4g} s, "
            f"zeta = {a['zeta']:.3g}")


def monte_carlo_section(d: dict[str, Any], study: Any) -> Section:
    """Monte Carlo of the time-varying model over the box (sampled evidence)."""
    pairs = [p for p in d.get("gain_pairs") or [] if p.get("monte_carlo")]
    sec = Section("monte_carlo", "Monte Carlo over the actuator box", Evidence.SAMPLED)
    if not pairs:
        return sec.mark_unavailable(d["unavailable"].get("monte_carlo", "no gain pairs"))
    rows = []
    for p in pairs:
        mc = p["monte_carlo"]
        rows.append((pair_name(p), str(mc["n_runs"]),
                     *compared(mc["delta_abs_max_rad"], mc["delta_limit_rad"], 4),
                     pct(mc["fraction_within_limit"]),
                     _actuator(mc["worst_actuator"])))
        obj = (study.monte_carlo or {}).get(p["label"]) if study is not None else None
        if obj is not None:
            rate = _rate_limit(d)
            fig = envelope_figure(obj, mc["delta_limit_rad"], rate,
                                  f"{pair_name(p)}: envelope of {mc['n_runs']} runs")
            sec.figures.append(render(
                fig, key=f"monte_carlo_{p['label']}",
                title=f"Monte Carlo envelope, {pair_name(p)}",
                caption=f"Pointwise envelope of {mc['n_runs']} time-varying runs (box corners "
                        f"plus uniform draws, seed {mc['seed']}) over t in "
                        f"{span_text(mc.get('t_span_s'))} of the yaw angle, the engine "
                        "deflection and its rate; dashed: the scenario's deflection limit "
                        f"({np.degrees(mc['delta_limit_rad']):.3g} deg)"
                        + (" and rate limit" if rate is not None else "") + ".",
                evidence=Evidence.SAMPLED.label))
    n = pairs[0]["monte_carlo"]["n_runs"]
    span = span_text(pairs[0]["monte_carlo"].get("t_span_s"))
    sec.paragraphs = [
        f"{n} runs per gain pair (the 8 corners of the actuator box and uniform draws) of the "
        f"time-varying model with its disturbances over t in {span}, from the vehicle's initial "
        "state at the span's start. The largest |delta| over the runs is sampled evidence about "
        "the engine limit, not a bound: an untried actuator could deflect more (the design "
        "section lists the worst members found by a global search seeded by these runs).",
    ]
    delay = pairs[0]["monte_carlo"].get("loop_delay_s")
    if delay:
        sec.paragraphs.append(_delay_text(delay))
    sec.tables = [Table("Monte Carlo, engine deflection", (
        "gain pair", "runs", "max |delta| (rad)", "limit (rad)", "runs within the limit",
        "worst actuator of the runs"), tuple(rows), Evidence.SAMPLED)]
    return sec


def simulation_section(d: dict[str, Any], study: Any) -> Section:
    """Time-varying simulations of the recommended gains (box centre and worst actuator)."""
    sims = d.get("simulations") or {}
    sec = Section("simulation", "Time-varying simulation of the recommended gains",
                  Evidence.SIMULATION)
    if not sims.get("available"):
        return sec.mark_unavailable(sims.get("reason"))
    rows = []
    objs = (study.simulations or {}) if study is not None else {}
    for r in sims["runs"]:
        rows.append((r["label"], _actuator(r["actuator"]), fmt(r["delta_min_rad"], 4),
                     fmt(r["delta_max_rad"], 4), fmt(r["psi_final_rad"], 3),
                     fmt(r["within_limit"])))
        obj = objs.get(r["label"])
        if obj is not None:
            fig = simulation_figure(obj, d["scenario"]["vehicle"]["delta_limit"],
                                    f"Kp = {gain_text(r['kp'])}, Kd = {gain_text(r['kd_s'])} s; "
                                    f"{r['label']}: {_actuator(r['actuator'])}")
            label = r["label"] if "actuator" in r["label"] else f"{r['label']} actuator"
            sec.figures.append(render(
                fig, key=f"simulation_{r['label'].replace(' ', '_')}",
                title=f"Simulation, {label}",
                caption="Time-varying model with disturbances over t in "
                        f"{span_text(r.get('t_span_s'))} from the vehicle's initial yaw state "
                        f"at its start; dashed: engine limit "
                        f"{np.degrees(r['delta_limit_rad']):.3g} deg. One simulated case, "
                        "not a proof.",
                evidence=Evidence.SIMULATION.label))
    sec.paragraphs = [
        "The recommended gains simulated over the scenario's span with the coefficients varying "
        "in time and the disturbances F_z(t), M_z(t), from the vehicle's initial state at the "
        "span's start: with the actuator at the centre of the box, and with the worst actuator "
        "of the peak |delta| found by the global search.",
    ]
    delay = next((r.get("loop_delay_s") for r in sims["runs"] if r.get("loop_delay_s")), None)
    if delay:
        sec.paragraphs.append(_delay_text(delay))
    sec.tables = [Table("Engine deflection delta in the simulations", (
        "actuator", "parameters", "delta min (rad)", "delta max (rad)", "psi at the end (rad)",
        "within the engine limit"), tuple(rows), Evidence.SIMULATION)]
    return sec


def _delay_text(delay: float) -> str:
    return (f"Loop delay: every run applies the PD command {delay:g} s late (the scenario's "
            "worst latency, the upper end of its loop_delay), a delay-differential equation "
            "integrated exactly (robustyaw.sim.delayed), with the initial state held before "
            "the span's start.")


def witness_section(d: dict[str, Any], study: Any) -> Section:
    """A gain pair outside the certified region and the divergence of its unstable member."""
    w = d.get("witness") or {}
    sec = Section("witness", "Witness: a destabilising member outside the region",
                  Evidence.MEMBER)
    if not w.get("available"):
        return sec.mark_unavailable(w.get("reason"))
    m = w["member"]
    inside = w["inside_certified_region"]
    rows = (("gains", f"Kp = {gain_text(w['kp'])}, Kd = {gain_text(w['kd_s'])} s"),
            ("inside the certified region", fmt(inside)),
            ("unstable member", f"t = {m['t_s']:.3g} s (a_psidelta = "
                                f"{m['a_psidelta_per_s2']:.4g} 1/s^2), {_actuator(m)}"),
            ("largest real part of its roots", f"{w['abscissa_per_s']:.4g} 1/s"),
            (f"|psi| growth over {w['t_final_s']:.2g} s", f"x {w['psi_growth']:.3g}"))
    sec.paragraphs = [
        "A counter-example, checked by its roots: the gain pair below lies outside the "
        "certified region and one member of the frozen family (a box corner or grid point at "
        "one instant) has a root in the right half-plane, so this pair is not robustly stable. "
        f"It is the pair of a {w['grid']} x {w['grid']} grid of the gain window nearest to the "
        "certified region's centroid whose worst member has a real part of at least 1 1/s "
        "(0.3, then 0.001 1/s when none does), simulated with the coefficients frozen at that "
        "instant and no disturbances.",
    ]
    delay = (d.get("region") or {}).get("loop_delay_s")
    if delay:
        sec.paragraphs.append(
            f"With the loop delay: the witness is the zero-delay member, which belongs to "
            f"the certified claim's family (every delay in [{delay[0]:g}, {delay[1]:g}] s), "
            "so the pair is not robustly stable for the delayed loop either.")
    if inside:
        sec.paragraphs.append("CONTRADICTION: the witness lies inside the certified region; the "
                              "certification must be investigated.")
    sec.tables = [Table("Witness", ("item", "value"), rows, Evidence.MEMBER)]
    obj = getattr(study, "witness", None) if study is not None else None
    if obj is not None:
        fig = witness_figure(obj.simulation.t, obj.simulation.x[2],
                             f"frozen member at t = {m['t_s']:.3g} s, {_actuator(m)}")
        sec.figures = [render(
            fig, key="witness_simulation",
            title=f"Witness: divergence for Kp = {gain_text(w['kp'])}, "
                  f"Kd = {gain_text(w['kd_s'])} s",
            caption="|psi(t)| of the unstable frozen member on a log scale (exponential growth "
                    "is a straight line). A counter-example for this gain pair.",
            evidence=Evidence.MEMBER.label)]
    return sec


def _rate_limit(d: dict) -> float | None:
    """The scenario's deflection-rate limit (rad/s), when it states one."""
    req = (d.get("scenario") or {}).get("requirements") or {}
    v = req.get("delta_rate_limit_rad_per_s")   # the scenario's key
    return float(v) if isinstance(v, (int, float)) else None


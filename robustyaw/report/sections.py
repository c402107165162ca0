"""Report sections on the frozen-time and time-varying robustness, from ``results.json``.

Each function takes the report data ``d`` (``StudyResults.to_dict()``), and where a
figure needs arrays the :class:`~robustyaw.study.StudyResults` object, and returns a
:class:`~robustyaw.report.data.Section`. Nothing here computes an analysis.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from robustyaw.report.answer import finite_burn_text, tv_region_text
from robustyaw.report.data import Evidence, Section, Table, fmt, gain_text, interval_text, pct
from robustyaw.report.design_tables import (
    cost_table,
    feasibility_text,
    margin_front_table,
    requirement_tables,
    search_table,
    span_text,
)
from robustyaw.report.figures import (
    actuator_map_figure,
    damping_figure,
    pareto_figure,
    render,
    tv_region_figure,
)

__all__ = ["scenario_section", "region_section", "design_section", "certificates_section",
           "time_varying_section", "pair_name"]


def pair_name(p: dict) -> str:
    """``recommended (Kp = 0.2975, Kd = 0.825 s)``."""
    return f"{p['label']} (Kp = {gain_text(p['kp'])}, Kd = {gain_text(p['kd_s'])} s)"


def scenario_section(d: dict[str, Any]) -> Section:
    """The scenario and the modelling assumptions behind every later statement."""
    sc = d["scenario"]
    a0, a1 = sc["a_psidelta_range_per_s2"]
    rows = (
        ("name", str(sc["name"]), ""),
        ("tau1", interval_text(sc["tau1"], "s"), "steering-machine time constant"),
        ("tau2", interval_text(sc["tau2"], "s"), "steering-machine time constant"),
        ("zeta", interval_text(sc["zeta"]), "steering-machine damping ratio (-)"),
        ("t", interval_text(sc["t"], "s"), "burn window (a continuous interval)"),
        ("a_psidelta", f"[{a0:.4g}, {a1:.4g}] 1/s^2", "exact range over the window"),
        ("|a_psidelta'|", f"<= {fmt(sc['a_psidelta_rate_bound_per_s3'])} 1/s^3",
         "rate bound over the window (time-varying tests)"),
        ("a_rel_error", fmt(sc["a_rel_error"]), "relative error on a_psidelta"),
        ("Kp window", interval_text(sc["kp_range"]), "gain window mapped (-)"),
        ("Kd window", interval_text(sc["kd_range"], "s"), "gain window mapped"),
        ("engine limit", f"{fmt(sc['vehicle']['delta_limit'])} rad "
         f"({np.degrees(sc['vehicle']['delta_limit']):.3g} deg)", "|delta| limit"),
        ("initial yaw", f"psi = {fmt(sc['vehicle']['psi0'])} rad, psi' = "
         f"{fmt(sc['vehicle']['psi_rate0'])} rad/s", "simulations"),
        ("digest", sc["digest"][:16], "SHA-256 of the scenario data (first 16 hex digits)"),
    )
    sec = Section("scenario", "Scenario and assumptions", Evidence.INPUT)
    sec.paragraphs = [
        "Model (docs/model.md): the steering machine is the reduced third-order model "
        "(tau1 s + 1)(tau2^2 s^2 + 2 zeta tau2 s + 1) delta = u_c with tau1, tau2, zeta "
        "anywhere in their intervals; the yaw dynamics are psi'' = a_psidelta(t) delta + "
        "M_z(t), aerodynamic terms neglected; the lateral displacement z is simulated, not "
        "controlled; the PD law is u_c = Kp psi + Kd psi'.",
        "Frozen-time statements (gain region, robustness tests) treat a_psidelta as an "
        "uncertain constant in its range over the window; the time-varying guarantee also "
        "lets it vary with bounded rate.",
    ]
    sec.tables = [Table("Scenario", ("key", "value", "meaning"), rows)]
    return sec


#: How the certified cells were re-checked after the search (results.json ``recheck``).
RECHECK_TEXT = {
    "rigorous": "ball arithmetic (python-flint arb, outward rounding): every margin, "
                "Lipschitz bound and cut-off proven, degree and centre in exact rationals",
    "float": "floating point only (the search's own arithmetic; not a rigorous proof)",
    "none": "none",
}


def region_section(d: dict[str, Any]) -> Section:
    """The robust gain region in detail: areas, pieces, members shaping the boundary."""
    reg = d["region"]
    sec = Section("region", "Robust gain region", Evidence.CERTIFIED)
    if not reg.get("available"):
        return sec.mark_unavailable(reg.get("reason"))
    c, s = reg["certified"], reg["sampled"]
    if not c["area_s"]:
        sec.evidence = Evidence.NOT_CERTIFIED
    rows = [
        ("certified area", f"{fmt(c['area_s'])} s", Evidence.CERTIFIED.value),
        ("certified Kp extent", interval_text(c["kp_extent"]), Evidence.CERTIFIED.value),
        ("certified Kd extent", interval_text(c["kd_extent_s"], "s"), Evidence.CERTIFIED.value),
        ("certified cells / pieces", f"{c['n_cells']} / {len(c['polygons'])}",
         Evidence.CERTIFIED.value),
        ("smallest normalised zero-exclusion margin", fmt(c["min_normalised_margin"], 3),
         Evidence.CERTIFIED.value),
        ("re-verification of every cell", RECHECK_TEXT.get(c.get("recheck"), "none")
         + ("" if not c.get("dropped_by_recheck") else
            f"; {c['dropped_by_recheck']} cells failed it and were dropped"),
         Evidence.CERTIFIED.value if c.get("recheck") == "rigorous" else ""),
        ("sampled area", f"{fmt(s['area_s'])} s", Evidence.SAMPLED.value),
        ("sampled Kp / Kd extents", f"{interval_text(s['kp_extent'])} / "
         f"{interval_text(s['kd_extent_s'], 's')}", Evidence.SAMPLED.value),
        ("sampled members", fmt(s["n_members"]), Evidence.SAMPLED.value),
        ("certified / sampled area", pct(reg["certified_fraction"]), ""),
    ]
    sec.paragraphs = [
        "The certified region is proven: every gain pair in it stabilises every member of the "
        "scenario (every actuator in the box, every a_psidelta of the window, frozen time), "
        "by value-set zero exclusion on gain cells whose certificates are re-checked (see "
        "the re-verification row). The "
        "sampled region is where every sampled member is stable: a candidate, not a proof; "
        "the certified region lies inside it. Areas are in the (Kp, Kd) plane (unit s).",
    ]
    sec.tables = [Table("Gain region (Kp, Kd)", ("quantity", "value", "evidence"),
                        tuple(rows))]
    shaping = [(f"{m['t_s']:.3g}", f"{m['tau1_s']:.4g}", f"{m['tau2_s']:.4g}",
                f"{m['zeta']:.3g}", fmt(m["box_vertex"]), pct(m["boundary_share"], 0))
               for m in s["shaping_members"]]
    if shaping:
        sec.tables.append(Table(
            "Members that shape the sampled boundary",
            ("t (s)", "tau1 (s)", "tau2 (s)", "zeta", "box vertex", "share of boundary"),
            tuple(shaping), Evidence.SAMPLED))
    return sec


def _pair_rows(d: dict) -> list[dict]:
    return list(d.get("gain_pairs") or [])


def design_section(d: dict[str, Any], study: Any) -> Section:
    """Recommended gains and, for the paper scenario, the comparison with the paper's."""
    sec = Section("design", "Recommended gains", Evidence.CERTIFIED,
                  evidence_scope="(region membership); performance figures are sampled")
    if d.get("recommended") is None:
        return sec.mark_unavailable(d["design"].get("reason"))
    rows = []
    limit = d["scenario"].get("delta_limit_rad") or d["scenario"]["vehicle"]["delta_limit"]
    for p in _pair_rows(d):
        m = p.get("margins") or {}
        peak = p.get("delta_abs_max_rad")
        cd = p.get("certified_dominant_damping") or {}
        rows.append((pair_name(p), fmt(p["certified_frozen_time"]),
                     fmt(cd.get("value"), 3) if cd else "not computed",
                     fmt(p["worst_damping"], 3), fmt(p["worst_real_part_per_s"], 3),
                     fmt(peak, 4), fmt(None if peak is None else peak <= limit),
                     fmt(p.get("worst_psi_ratio"), 4),
                     fmt(p["fragility_radius"], 3), fmt(m.get("phase_margin_deg"), 3),
                     fmt(m.get("certified_delay_margin_s"), 3),
                     fmt(m.get("delay_margin_s"), 3)))
    rec = d["recommended"]
    des = d["design"]
    rec_pair = next((p for p in _pair_rows(d) if p["label"] == "recommended"), {})
    sec.paragraphs = [
        f"Recommended gains Kp = {gain_text(rec['kp'])}, Kd = {gain_text(rec['kd_s'])} s. "
        f"Method: {des['method']}. Every time-domain figure of this section is over "
        f"t in {span_text(des.get('t_span_s'))} with the vehicle's initial state applied at "
        "the span's start. Membership of the certified region is a proof of robust "
        "frozen-time stability, and so is the certified dominant damping (every root of "
        "every member has at least that damping or decays faster than the stated "
        "separation, the actuator's fast modes; it decides the damping requirement); the "
        "sampled worst damping, margins (loop broken at the actuator input, "
        "over sampled members) and the worst peak |delta| and |psi(t1)| (a global search of "
        "the box seeded by its corners and the Monte Carlo: a lower bound on the true worst "
        "case) are sampled evidence. The margin to the boundary is the distance to the "
        "certified region's boundary in the gain plane.",
        feasibility_text(des, rec_pair.get("requirements")),
        *(n[:1].upper() + n[1:] + ("" if n.endswith(".") else ".") for n in des["notes"]),
    ]
    cdd_u = rec_pair.get("certified_dominant_damping_without_delay")
    dec_u = rec_pair.get("certified_decay_rate_per_s_without_delay")
    if cdd_u or dec_u is not None:
        sec.paragraphs.append(
            "Loop delay: the certified dominant damping"
            + (f" ({fmt(cdd_u.get('value'), 3)})" if cdd_u and cdd_u.get("certified") else "")
            + " and decay rate" + (f" ({fmt(dec_u, 3)} 1/s)" if dec_u is not None else "")
            + " are proofs about the loop without the delay, not claims about the delayed "
            "loop; the damping requirement is not certified with the loop delay.")
    cdd, dec = rec_pair.get("certified_dominant_damping"), rec_pair.get(
        "certified_decay_rate_per_s")
    if cdd or dec is not None:
        parts = []
        if cdd and cdd.get("certified"):
            parts.append(f"every root of every member has damping >= {fmt(cdd['value'], 3)} "
                         f"or decays faster than {fmt(cdd['separation_per_s'], 3)} 1/s (the "
                         f"actuator's fast modes; sampled worst dominant damping "
                         f"{fmt(cdd.get('sampled_worst_dominant_damping'), 3)})")
        if dec is not None:
            parts.append(f"every root of every member has Re s < -{fmt(dec, 3)} 1/s")
        if parts:
            sec.paragraphs.append("Certified for the recommended gains over the whole frozen "
                                  "box (zero exclusion, re-checked in ball arithmetic): "
                                  + "; ".join(parts) + ".")
    sec.tables = [Table("Gain pairs", (
        "gain pair", "in the certified region", "dominant damping (certified)",
        "worst damping (sampled)",
        "worst Re s, 1/s (sampled)", "worst peak |delta|, rad (search)",
        "within the engine limit (sampled)", "worst |psi(t1)|/|psi(t0)| (search)",
        "margin to the boundary",
        "worst phase margin, deg (sampled)", "delay margin, s (certified)",
        "worst delay margin PM / w_c, s (sampled)"), tuple(rows))]
    sec.tables += requirement_tables(_pair_rows(d), pair_name)
    trade = des.get("tradeoff")
    for t in (search_table(_pair_rows(d), pair_name), cost_table(trade),
              margin_front_table(trade)):
        if t is not None:
            sec.tables.append(t)
    if trade and trade["front"]["peak_delta_rad"]:
        sec.figures.append(render(
            pareto_figure(trade), key="design_tradeoff",
            title="Design trade-off: attitude correction against engine deflection",
            caption="Worst-case |psi(t1)|/psi(0) against worst-case peak |delta| over certified "
                    "gain pairs (box corners and Monte Carlo actuators: sampled evidence).",
            evidence=Evidence.SAMPLED.label))
    amap = d.get("actuator_map") or {}
    if amap.get("available"):
        sc = d["scenario"]
        covered = amap["scenario_box_covered_share"]
        sec.paragraphs.append(
            f"Steering machines tolerated by the recommended gains (frozen time, tau2 over "
            f"{interval_text(amap['tau2_s'], 's')} and a_psidelta over the burn's range"
            + (f", every loop delay in {interval_text(amap['loop_delay_s'], 's')}"
               if amap.get("loop_delay_s") else "") + "): "
            f"{pct(amap['certified_share'], 1)} of the (tau1, zeta) plane "
            f"{interval_text(amap['tau1_bounds_s'], 's')} x "
            f"{interval_text(amap['zeta_bounds'])} is certified cell by cell (the certified "
            "engine with each cell as the actuator box"
            + (", re-verified in ball arithmetic" if amap["verified_rigorous"] else "")
            + f"); the scenario's (tau1, zeta) rectangle is {pct(covered, 1)} covered. Red "
            "cells hold an unstable member found by sampling (a counter-example); grey cells "
            "are undecided.")
        box = (tuple(sc["tau1"]), tuple(sc["zeta"]))
        sec.figures.append(render(
            actuator_map_figure(amap, box), key="actuator_map",
            title="Steering machines tolerated by the recommended gains",
            caption="Certified (tau1, zeta) cells for the recommended gains, tau2 and "
                    "a_psidelta over their ranges (green: proof for the whole cell; red: a "
                    "cell with an unstable member; dashed: the scenario's box).",
            evidence=Evidence.CERTIFIED.label))
    sec.figures += _loop_figures(d, study)
    grid = getattr(study.design, "damping_grid", None) if study is not None else None
    if grid is not None and d["region"].get("available"):
        gains = {p["label"]: (p["kp"], p["kd_s"]) for p in _pair_rows(d)}
        fig = damping_figure(grid, d["region"]["certified"]["polygons"], gains)
        sec.figures.append(render(fig, key="design", title="Worst-case damping around the gains",
                              caption="Filled contours: worst dominant-mode damping ratio over "
                                      "a sample of the family (sampled evidence); green line: "
                                      "certified region boundary. Where the map jumps"
                                      + (" (e.g. near Kd = 1.17 s here)"
                                         if d["scenario"].get("is_paper") else "")
                                      + " the jump is real: the rightmost root changes from "
                                      "one mode to another there (both stable), so the "
                                      "damping of the rightmost root jumps while the worst "
                                      "real part moves continuously.",
                              evidence=Evidence.SAMPLED.label))
    return sec


def certificates_section(d: dict[str, Any]) -> Section:
    """Robustness tests (Kharitonov, vertices, edges, value set, worst member) per pair."""
    pairs = [p for p in _pair_rows(d) if p.get("checks")]
    sec = Section("certificates", "Robustness tests for the gain pairs", Evidence.CERTIFIED,
                  evidence_scope="for the recommended gains")
    if not pairs:
        return sec.mark_unavailable(d["unavailable"].get("checks", "no gain pairs"))
    rows, verdicts = [], {}
    for p in pairs:
        proved = any(c["verdict"] == "certified stable" for c in p["checks"])
        verdicts[p["label"]] = proved
        for c in p["checks"]:
            rows.append((pair_name(p), c["test"], c["verdict"], c["evidence"],
                         fmt(c["assumptions_held"]), fmt(c["min_normalised_margin"], 3),
                         fmt(c["worst_real_part_per_s"], 4)))
    if not verdicts.get("recommended", all(verdicts.values())):
        sec.evidence = Evidence.NOT_CERTIFIED
    sec.paragraphs = [
        "Each test is applied to the whole frozen-time family of the scenario. Only the verdict "
        "'certified stable' is a proof; 'not certified' means a sufficient test was "
        "inconclusive (its over-bound of the correlated coefficients contains unstable "
        "polynomials that are not members); the worst-member search is sampled evidence.",
        "Summary: " + "; ".join(
            f"{lab} gains " + ("certified by at least one test" if ok
                               else "not certified by any test")
            for lab, ok in verdicts.items()) + ".",
    ]
    if d["scenario"]["a_rel_error"]:
        sec.paragraphs.append(
            "Note: these tests use the exact range of a_psidelta over the window; the "
            f"scenario's relative error a_rel_error = {d['scenario']['a_rel_error']:g} is not "
            "included in them (it is in the gain region).")
    sec.tables = [Table("Robustness tests", (
        "gain pair", "test", "verdict", "evidence", "assumptions held",
        "zero-exclusion margin", "worst Re s (1/s)"), tuple(rows))]
    return sec


def time_varying_section(d: dict[str, Any]) -> Section:
    """The time-varying LMI guarantee per gain pair, and the time-varying region."""
    pairs = [p for p in _pair_rows(d) if p.get("time_varying")]
    sec = Section("time_varying", "Time-varying guarantee", Evidence.CERTIFIED,
                  evidence_scope="for the recommended gains")
    if not pairs:
        return sec.mark_unavailable(d["unavailable"].get("time_varying", "no gain pairs"))
    rows = []
    for p in pairs:
        tv = p["time_varying"]
        tests = ", ".join(f"{k}: {v}" for k, v in tv["tests"].items())
        rows.append((pair_name(p), tv["verdict"], pct(tv["certified_fraction"]),
                     str(tv["n_sub_boxes"]), tests, fmt(tv["decay_rate_per_s"], 3)))
    rec = next((p for p in pairs if p["label"] == "recommended"), pairs[0])
    if not rec["time_varying"]["certified"] and rec.get("time_varying_cell") is None:
        sec.evidence = Evidence.NOT_CERTIFIED
    note = rec["time_varying"].get("loop_delay_note")
    sec.paragraphs = [
        "Asymptotic statement: stable for every a(t) within the rate bound, for all time. "
        "a_psidelta may vary with time anywhere in its range (with |a'| bounded for the "
        "rate-bounded parameter-dependent test) while the actuator parameters are constant but "
        "unknown in the box; this asks more than the burn does (its a(t) is a known trajectory "
        "over a finite window: see the finite-burn statement below). A sub-box of the box "
        "counts only when its Lyapunov certificate was re-verified from its own numbers; a gain "
        "pair is certified when every sub-box is.",
    ]
    if note:
        verdicts = "; ".join(f"{pair_name(p)}: {p['time_varying'].get('verdict_without_delay')}"
                             for p in pairs)
        sec.paragraphs.insert(0, f"Loop delay: every certificate of this section {note} "
                                 f"(the LMI verdicts without the delay: {verdicts}). The "
                                 "table's verdicts are those of the delayed loop.")
    for p in pairs:
        cell = p.get("time_varying_cell")
        if cell is not None and not p["time_varying"]["certified"]:
            c = cell["cell"]
            sec.paragraphs.append(
                f"{pair_name(p)}: certified for the burn by the time-varying region: it lies in "
                f"the certified gain cell Kp {interval_text(c[:2])}, Kd "
                f"{interval_text(c[2:], 's')}, whose one Lyapunov certificate (re-verified) "
                "covers every gain pair of the cell, although the LMI for this pair alone "
                "(below) did not certify the whole box.")
    for p in pairs:
        obs = p["time_varying"]["obstructions"]
        if obs:
            sec.paragraphs.append(
                f"{pair_name(p)}: neither LMI test certifies the burn even for single actuators "
                "of the box, e.g. (tau1, tau2, zeta) = "
                + "; ".join("(" + ", ".join(f"{x:.4g}" for x in o) + ")" for o in obs[:3])
                + ", so no subdivision can complete the cover. This is not a proof of "
                "instability (both tests are only sufficient).")
    sec.tables = [Table("Time-varying guarantee per gain pair", (
        "gain pair", "verdict", "certified share of the box", "sub-boxes", "tests used",
        "certified decay rate (1/s)"), tuple(rows))]
    for p in pairs:
        fb = p.get("finite_burn")
        if fb is not None:
            sec.paragraphs.append(f"Finite-burn statement, {pair_name(p)} (certified growth over "
                                  f"t in {span_text(fb.get('window_s'))} and peak engine "
                                  "deflection from the initial state at its start, every "
                                  "actuator of the box, bounded |M_z|): "
                                  + finite_burn_text(fb, p.get("monte_carlo")) + ".")
    tvr = d.get("time_varying_region") or {}
    if tvr.get("available") and tvr.get("kind") == "certified cells" and d["region"].get(
            "available"):
        sec.paragraphs.append(
            ("Loop delay: the time-varying gain region below " + tvr["loop_delay_note"] + ". "
             if tvr.get("loop_delay_note") else "") +
            "Time-varying gain region, certified (union of cells proven by one LMI each; "
            "stable for every a(t) within the rate bound, for all time): "
            "each cell carries one Lyapunov function, affine in the gains and the actuator "
            "parameters, that decreases for every gain pair of the cell, every actuator of "
            "the box and every a(t) of the burn with the rate bound; every cell was "
            f"re-verified in ball arithmetic over the exact parameter box "
            f"({'passed' if tvr['verified'] else 'FAILED'}). Area "
            + tv_region_text(tvr) + ". Outside the cells nothing is proven either way.")
        sc = d["scenario"]
        fig = tv_region_figure(d["region"], tvr, (sc["kp_range"], sc["kd_range"]))
        sec.figures = [render(fig, key="time_varying_region",
                              title="Gain cells certified for the time-varying burn",
                              caption="Filled purple: cells certified by one LMI each for the "
                                      "time-varying burn; red outline: tested, not certified; "
                                      "grey dashed: left untested at the solve budget; green: "
                                      "frozen-time certified region.",
                              evidence=f"{Evidence.CERTIFIED.label} (filled cells)" if not
                              tvr.get("loop_delay_note") else
                              f"{Evidence.NOT_CERTIFIED.label} with the loop delay (the filled "
                              "cells are certified for the loop without the delay)")]
    elif tvr.get("available"):
        sec.paragraphs.append(f"Time-varying gain region: {tvr.get('kind')} (see results.json).")
    else:
        sec.paragraphs.append(f"Time-varying gain region: not computed ({tvr.get('reason')}).")
    return sec


def _required_phase_margin(d: dict) -> float | None:
    """The scenario's minimum phase margin (deg), when it states one."""
    req = (d.get("scenario") or {}).get("requirements") or {}
    v = req.get("phase_margin_min_deg")   # the scenario's key (0 removes the requirement)
    return float(v) if isinstance(v, (int, float)) and v > 0 else None


def _loop_figures(d: dict, study: Any) -> list:
    """Bode/Nyquist of the worst members and the margins over the box, recommended gains."""
    from robustyaw.report.figures_loop import loop_figure, margins_box_figure

    rec = d.get("recommended")
    margins = getattr(getattr(study, "design", None), "margins", None) or {}
    if rec is None or not margins:
        return []
    bm = margins.get((float(rec["kp"]), float(rec["kd_s"])))
    if bm is None:
        return []
    name = f"Kp = {gain_text(rec['kp'])}, Kd = {gain_text(rec['kd_s'])} s"
    return [
        render(loop_figure(bm), key="loop_worst_members",
               title=f"Loop of the worst members, recommended gains ({name})",
               caption="Loop transfer function L(jw) broken at the actuator input for the "
                       "sampled members with the worst phase, gain and disk margins: Bode "
                       "magnitude and phase with the phase margin marked at its gain "
                       "crossover and the worst gain margin as a level below 0 dB, and the "
                       "Nyquist plot near -1 with the disk of the worst disk margin. Margins "
                       "of sampled members: sampled evidence, not a bound over the box.",
               evidence=Evidence.SAMPLED.label),
        render(margins_box_figure(bm, _required_phase_margin(d)), key="margins_over_box",
               title=f"Margins over the box, recommended gains ({name})",
               caption="Phase margin against tau1 and disk margin against zeta of every "
                       "sampled member (box corners, an interior grid, instants across the "
                       "burn), coloured by the instant t; the worst member circled.",
               evidence=Evidence.SAMPLED.label),
    ]


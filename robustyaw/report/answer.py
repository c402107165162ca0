"""The first screen of the report: the answer to "which (Kp, Kd) are safe?".

Built from ``results.json`` data only: the certified gain ranges, the recommended gains
with their performance and margins, and a compact legend of the evidence labels. The
region figure sits beside them (see
:func:`robustyaw.report.figures_answer.first_screen_figure`); the outcome and the
recommendation card are built in :mod:`robustyaw.report.first_screen`.
"""

from __future__ import annotations

import math
from typing import Any

from robustyaw.report.data import (
    Evidence,
    compared_digits,
    fmt,
    gain_text,
    interval_text,
    pct,
)

__all__ = ["answer", "LEGEND", "finite_burn_text", "tv_region_text", "window_edges_text",
           "tv_statements_text", "requirements_text", "TV_ASYMPTOTIC", "TV_FINITE_BURN"]

#: Compact legend: (evidence value, short label, meaning).
LEGEND = (
    (Evidence.CERTIFIED.value, "CERTIFIED", "a proof for the whole box and burn window"),
    (Evidence.SAMPLED.value, "SAMPLED", "finitely many samples: evidence, not a proof"),
    (Evidence.NOT_CERTIFIED.value, "NOT CERTIFIED", "the sufficient tests proved nothing"),
    (Evidence.SIMULATION.value, "SIMULATION", "the simulated cases only"),
    (Evidence.MEMBER.value, "SINGLE MEMBER", "the listed member only"),
    (Evidence.NOT_APPLICABLE.value, "NOT APPLICABLE", "nothing to analyse (a result)"),
)


#: The first-screen label of the asymptotic time-varying statement.
TV_ASYMPTOTIC = "time-varying, asymptotic (LMI)"
#: What the asymptotic statement says (the first words of its row).
TV_ASYMPTOTIC_MEANS = "stable for every a(t) within the rate bound, for all time"
#: The first-screen label of the finite-burn statement, and what it says.
TV_FINITE_BURN = "time-varying, finite burn"
TV_FINITE_BURN_MEANS = "bounded peak |delta| over the burn window"


def _holds(ok: bool) -> str:
    return "HOLDS" if ok else "not certified"


def _deg(rad: float | None, decimals: int = 2) -> str:
    return "-" if rad is None else f"{math.degrees(rad):.{decimals}f} deg"


def _row(item: str, value: str, evidence: Evidence | str | None) -> dict[str, str]:
    ev = evidence.value if isinstance(evidence, Evidence) else (evidence or "")
    short = next((s for v, s, _ in LEGEND if v == ev), ev.upper())
    return {"item": item, "value": value, "evidence": ev, "tag": short}


def finite_burn_text(fb: dict, mc: dict | None) -> str:
    """The finite-burn certificate of a gain pair in words, beside the Monte Carlo max.

    Examples
    --------
    >>> finite_burn_text({"certified": False, "reason": "no LMI"}, None)
    'not certified: no LMI'
    """
    if not fb.get("certified"):
        reason = str(fb.get("reason") or "no reason recorded")
        return reason if reason.startswith("not certified") else f"not certified: {reason}"
    b, g = fb["delta_bound_rad"], fb["gamma"]
    t0, t1 = fb["window_s"]
    head = (f"growth |z(t1)| <= {fmt(g, 3)} |z(t0)| (scaled state) over t in "
            f"[{fmt(t0)}, {fmt(t1)}] s; ")
    mc_deg = None if mc is None else math.degrees(mc["delta_abs_max_rad"])
    lim = None if mc is None else math.degrees(mc["delta_limit_rad"])
    # the bound and the limit with the decimals that set them apart
    nd = compared_digits(math.degrees(b), lim, 2, fixed=True)
    peak = f"certified |delta| <= {fmt(b, 3)} rad = {math.degrees(b):.{nd}f} deg"
    if lim is not None and math.degrees(b) > lim:
        return (head + f"certified bound {math.degrees(b):.{nd}f} deg (above the "
                f"{lim:.{nd}f} deg limit: the ellipsoid bound is conservative; the Monte "
                f"Carlo max is {mc_deg:.2f} deg)")
    tail = "" if mc is None else (f" (limit {lim:.{nd}f} deg; Monte Carlo max "
                                  f"{mc_deg:.2f} deg)")
    return head + peak + tail


def tv_statements_text(pair: dict) -> tuple[str, bool]:
    """Which of the two time-varying statements holds for a gain pair, and whether one does.

    Examples
    --------
    >>> tv_statements_text({"time_varying": {"certified": False}, "finite_burn": None})[1]
    False
    """
    tv, cell = pair.get("time_varying") or {}, pair.get("time_varying_cell")
    asym = bool(tv.get("certified")) or cell is not None  # False with a loop delay
    fb = pair.get("finite_burn") or {}
    req = pair.get("requirements") or {}
    env = next((r for r in req.get("rows", []) if r["name"] == "finite_burn_envelope"), None)
    burn = bool(fb.get("certified"))
    within = env is not None and env["verdict"] == "met"
    parts = ["asymptotic " + ("HOLDS" if asym else "not certified"),
             "finite-burn envelope " + ("not certified" if not burn else (
                 "HOLDS, its |delta| bound within the limit" if within
                 else "HOLDS, but its |delta| bound exceeds the limit"))]
    return "; ".join(parts), asym or burn


_SHORT = {"frozen_time_certified": "frozen-time certificate", "deflection": "peak |delta|",
          "deflection_rate": "peak |delta'|", "phase_margin": "phase margin",
          "gain_margin": "gain margin", "disk_margin": "disk margin", "damping": "damping",
          "attitude": "|psi(t1)|/|psi(t0)| target",
          "finite_burn_envelope": "certified |delta| bound within the limit"}


def requirements_text(req: dict | None) -> str:
    """The requirement check of a pair in one line."""
    if not req:
        return "not checked"
    if req["all_met"]:
        return "all met (the design section gives the evidence of each)"
    parts = []
    for r in req["rows"]:
        if r["name"] not in req["failed"]:
            continue
        name = _SHORT.get(r["name"], r["name"])
        if r["margin"] is not None:
            by = abs(r["margin"])
            unit = r["unit"]
            amount = (f"{math.degrees(by):.3g} deg" if unit == "rad" else
                      f"{fmt(by, 3)} {unit}" if unit != "-" else fmt(by, 3))
            parts.append(f"{name} (by {amount})")
        else:
            parts.append(f"{name} ({r['verdict']})")
    return "NOT met: " + "; ".join(parts)


def window_edges_text(edges: list[dict]) -> str:
    """The window edges that cut the region, and what to do about it (one short line)."""
    names = {"kp_max": ("Kp", "", "kp_range"), "kd_max": ("Kd", " s", "kd_range"),
             "kp_min": ("Kp", "", "kp_range"), "kd_min": ("Kd", " s", "kd_range")}
    parts, keys = [], []
    for e in edges:
        sym, unit, key = names[e["edge"]]
        parts.append(f"{sym} = {fmt(e['value'], 4)}{unit} ({pct(e['share'], 0)} of it)")
        keys.append(key)
    return ("the region reaches the window's edge " + ", ".join(parts) + " and continues "
            "beyond: widen " + ", ".join(f"`{k}`" for k in dict.fromkeys(keys)))


def tv_region_text(tvr: dict) -> str:
    """The certified time-varying region in one line (area, frozen-time area, ratio)."""
    ratio = tvr.get("area_ratio")
    return (f"{fmt(tvr['area_s'], 3)} s in {tvr['n_cells']} cells, against "
            f"{fmt(tvr['frozen_area_s'])} s frozen-time certified"
            + ("" if ratio is None else f" ({pct(ratio)})")
            + (("; refinement stopped by its wall-clock limit (not reproducible), so it"
                if tvr.get("stopped_by") == "time limit" else
                f"; refinement stopped at its budget of {tvr['budget_solves']} LMI solves, so it")
               + " covers only part of the true time-varying region" if tvr["budget_exhausted"]
               else ""))


def _ranges(region: dict, rec: dict | None, tvr: dict | None = None) -> list[dict[str, str]]:
    if not region.get("available"):
        return [_row("certified region", f"not available: {region.get('reason')}",
                     Evidence.UNAVAILABLE)]
    c, s = region["certified"], region["sampled"]
    if not c.get("area_s") or not c.get("kp_extent"):  # nothing certified: say so, no badge
        return [_row("certified region", "empty: no gain cell of the window was proven",
                     Evidence.NOT_CERTIFIED),
                _row("sampled region", "empty: every sampled gain pair has an unstable member"
                     if not s.get("area_s") else f"{fmt(s['area_s'])} s, Kp "
                     f"{interval_text(s['kp_extent'])}, Kd "
                     f"{interval_text(s['kd_extent_s'], 's')}", Evidence.SAMPLED)]
    rows = [_row("Kp extent (no unit)", interval_text(c["kp_extent"]), Evidence.CERTIFIED),
            _row("Kd extent", interval_text(c["kd_extent_s"], "s"), Evidence.CERTIFIED)]
    if rec is not None:
        iv = c.get("kp_interval_at_recommended_kd")
        rows.append(_row(f"Kp interval at Kd = {gain_text(rec['kd_s'])} s",
                         "recommended Kd outside the certified region" if iv is None
                         else interval_text(iv), Evidence.CERTIFIED))
    delay = region.get("loop_delay_s")
    rows.append(_row("certified area", f"{fmt(c['area_s'])} s "
                     f"({pct(region.get('certified_fraction'))} of the sampled region"
                     + ("" if delay is None else
                        f" of the delayed loop; every loop delay in "
                        f"{interval_text(delay, 's')}") + ")",
                     Evidence.CERTIFIED))
    rows.append(_row("sampled region", f"Kp {interval_text(s['kp_extent'])}, "
                     f"Kd {interval_text(s['kd_extent_s'], 's')}", Evidence.SAMPLED))
    edges = s.get("window_edges_reached") or []
    if edges:
        rows.append(_row("gain window too small", window_edges_text(edges), Evidence.SAMPLED))
    if tvr and tvr.get("available") and tvr.get("n_cells") and tvr.get("loop_delay_note"):
        rows.append(_row("time-varying region", "not certified with the loop delay (its "
                         f"{tvr['n_cells']} cells are proven for the loop without the delay)",
                         Evidence.NOT_CERTIFIED))
    elif tvr and tvr.get("available") and tvr.get("n_cells"):
        rows.append(_row("time-varying region, certified (union of cells proven by one LMI "
                         "each)", tv_region_text(tvr), Evidence.CERTIFIED))
    elif tvr and tvr.get("available"):
        tested = tvr.get("n_failed") or 0
        rows.append(_row("time-varying region", "no gain cell certified for the time-varying "
                         "burn" + (f" ({tested} cells tested)" if tested else ""),
                         Evidence.NOT_CERTIFIED))
    return rows


def _recommended(d: dict) -> list[dict[str, str]]:  # noqa: C901 - one row per statement
    rec = d.get("recommended")
    if rec is None:
        reason = d["design"].get("reason")
        if not (d["region"].get("certified") or {}).get("area_s") and d["region"].get(
                "available"):
            return [_row("recommended gains", "none: nothing is certified, so there is no gain "
                         "pair to recommend", Evidence.NOT_APPLICABLE)]
        return [_row("recommended gains", f"not available: {reason}", Evidence.UNAVAILABLE)]
    pair = next((p for p in d["gain_pairs"] if p["label"] == "recommended"), {})
    rows = [_row("gains", f"Kp = {gain_text(rec['kp'])}, Kd = {gain_text(rec['kd_s'])} s",
                 None)]
    cert = pair.get("certified_frozen_time")
    frag = pair.get("fragility_radius")
    delay = (d.get("region") or {}).get("loop_delay_s")
    rows.append(_row("frozen-time stability, whole box" + (
        f", every loop delay in [{fmt(delay[0])}, {fmt(delay[1])}] s" if delay else ""),
                     ("inside the certified region" + ("" if frag is None else
                                                       f", {fmt(frag, 3)} from its boundary"))
                     if cert else "NOT inside the certified region",
                     Evidence.CERTIFIED if cert else Evidence.NOT_CERTIFIED))
    tv = pair.get("time_varying")
    cell = pair.get("time_varying_cell")
    if tv is not None and not tv["certified"] and cell is not None:
        rows.append(_row(TV_ASYMPTOTIC, f"{TV_ASYMPTOTIC_MEANS}: HOLDS, by the time-varying "
                         "region: "
                         "inside the certified gain cell Kp "
                         f"{interval_text(cell['cell'][:2])}, Kd "
                         f"{interval_text(cell['cell'][2:], 's')} (the LMI for this pair "
                         f"alone certified {pct(tv['certified_fraction'], 0)} of the box)",
                         Evidence.CERTIFIED))
    elif tv is not None and tv.get("loop_delay_note"):
        rows.append(_row(TV_ASYMPTOTIC, f"{TV_ASYMPTOTIC_MEANS}: not certified with the loop "
                         f"delay (the LMI certificate, {tv.get('verdict_without_delay')}, is "
                         "about the loop without the delay)", Evidence.NOT_CERTIFIED))
    elif tv is not None:
        decay = tv.get("decay_rate_per_s")
        if tv["certified"]:
            text = "HOLDS" + ("" if decay is None else f", decay rate >= {fmt(decay, 3)} 1/s")
        else:
            text = (f"not certified ({pct(tv['certified_fraction'], 0)} of the box"
                    + ("; budget ran out)" if tv.get("budget_exhausted") else ")"))
        rows.append(_row(TV_ASYMPTOTIC, f"{TV_ASYMPTOTIC_MEANS}: {text}",
                         Evidence.CERTIFIED if tv["certified"] else Evidence.NOT_CERTIFIED))
    else:
        rows.append(_row(TV_ASYMPTOTIC,
                         f"{TV_ASYMPTOTIC_MEANS}: not available: "
                         f"{d['unavailable'].get('time_varying')}",
                         Evidence.UNAVAILABLE))
    m = pair.get("margins")
    if pair.get("worst_damping") is not None or m is not None:
        parts = []
        if pair.get("worst_damping") is not None:
            parts.append(f"zeta {fmt(pair['worst_damping'], 3)}, Re s "
                         f"{fmt(pair['worst_real_part_per_s'], 3)} 1/s")
        if m is not None:
            parts.append(f"GM x{fmt(m['gain_margin_upper'], 3)}, PM "
                         f"{fmt(m['phase_margin_deg'], 3)} deg, delay "
                         f"{fmt(m['delay_margin_s'], 3)} s (PM / w_c)")
        delay = (m or {}).get("loop_delay_s")
        rows.append(_row("worst damping (loop without the delay) / margins over the box, "
                         f"loop delay {fmt(delay)} s" if delay else
                         "worst damping / margins over the box", "; ".join(parts),
                         Evidence.SAMPLED))
    if m is not None and m.get("certified_delay_margin_s") is not None:
        rows.append(_row("delay margin (every member stable for every loop delay up to it)",
                         f"{fmt(m['certified_delay_margin_s'], 3)} s (sampled PM / w_c "
                         f"{fmt(m['delay_margin_s'], 3)} s)", Evidence.CERTIFIED))
    mc = pair.get("monte_carlo")
    peak = pair.get("delta_abs_max_rad")
    limit = d["scenario"].get("delta_limit_rad")
    span = d["scenario"].get("simulation_span_s")
    if peak is not None or mc is not None:
        limit = limit if limit is not None else mc["delta_limit_rad"]
        # every value with the decimals that set it apart from the limit
        n = max(compared_digits(None if v is None else math.degrees(v),
                                None if limit is None else math.degrees(limit), 2, fixed=True)
                for v in (peak, None if mc is None else mc["delta_abs_max_rad"]))
        text = "" if peak is None else f"{_deg(peak, n)} by the global search"
        if mc is not None:
            text += ("; " if text else "") + (
                f"{mc['n_runs']}-run Monte Carlo {_deg(mc['delta_abs_max_rad'], n)}, "
                f"{pct(mc['fraction_within_limit'], 0)} within")
        text += f" (limit {_deg(limit, n)}"
        text += (f"; t in [{fmt(span[0])}, {fmt(span[1])}] s, initial state at "
                 f"{fmt(span[0])} s)" if span else ")")
        rows.append(_row("worst max |delta| over the box", text, Evidence.SAMPLED))
    if pair.get("requirements") is not None or "requirements" in pair:
        req = pair.get("requirements")
        rows.append(_row("stated requirements", requirements_text(req),
                         Evidence.SAMPLED if req and req["all_met"] else Evidence.NOT_CERTIFIED))
    fb = pair.get("finite_burn")
    env = (pair.get("requirements") or {}).get("envelope") if isinstance(
        pair.get("requirements"), dict) else None
    if fb is None and env is not None:  # the certified envelope (the ellipsoid not run)
        ok = bool(env.get("certified"))
        text = (f"certified |delta| <= {fmt(env['delta_peak_rad'], 3)} rad = "
                f"{math.degrees(env['delta_peak_rad']):.2f} deg over t in "
                f"[{fmt(env['t_span_s'][0])}, {fmt(env['t_span_s'][1])}] s (certified "
                "finite-burn envelope)" if ok else
                f"not certified: {env.get('reason') or 'no reason recorded'}")
        rows.append(_row(TV_FINITE_BURN, f"{TV_FINITE_BURN_MEANS}: "
                         + (f"HOLDS; {text}" if ok else text),
                         Evidence.CERTIFIED if ok else Evidence.NOT_CERTIFIED))
    if fb is not None:
        text = finite_burn_text(fb, mc)
        rows.append(_row(TV_FINITE_BURN,
                         f"{TV_FINITE_BURN_MEANS}: "
                         + (f"HOLDS; {text}" if fb["certified"] else text),
                         Evidence.CERTIFIED if fb["certified"] else Evidence.NOT_CERTIFIED))
    return rows


def answer(d: dict[str, Any]) -> dict[str, Any]:
    """The first-screen blocks of the report data ``d`` (``results.json``).

    Examples
    --------
    >>> a = answer({"region": {"available": False, "reason": "no"}, "recommended": None,
    ...             "design": {"reason": "needs region"}, "gain_pairs": [], "unavailable": {}})
    >>> a["ranges"][0]["evidence"], a["recommended"][0]["value"]
    ('not available', 'not available: needs region')
    """
    from robustyaw.report.first_screen import outcome, recommendation_card

    out = {"outcome": outcome(d), "card": recommendation_card(d),
           "ranges": _ranges(d["region"], d.get("recommended"), d.get("time_varying_region")),
           "recommended": _recommended(d)}
    used = {out["outcome"]["evidence"]} | {r["evidence"] for r in out["ranges"]} | {
        r["evidence"] for r in out["card"]["rows"] + out["card"]["requirements"]}
    out["legend"] = [{"evidence": v, "tag": s, "meaning": m} for v, s, m in LEGEND if v in used]
    return out

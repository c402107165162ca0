"""The first screen of the report: the answer to "which (Kp, Kd) are safe?".

Built from ``results.json`` data only: the certified gain ranges, the recommended gains
with their performance and margins, and a compact legend of the evidence labels. The
region figure sits beside them (see :func:`robustyaw.report.figures.region_figure`).
"""

from __future__ import annotations

import math
from typing import Any

from robustyaw.report.data import Evidence, fmt, gain_text, interval_text, pct

__all__ = ["answer", "LEGEND"]

#: Compact legend: (evidence value, short label, meaning).
LEGEND = (
    (Evidence.CERTIFIED.value, "CERTIFIED", "a proof for the whole box and burn window"),
    (Evidence.SAMPLED.value, "SAMPLED", "finitely many samples: evidence, not a proof"),
    (Evidence.NOT_CERTIFIED.value, "NOT CERTIFIED", "the sufficient tests proved nothing"),
    (Evidence.SIMULATION.value, "SIMULATION", "the simulated cases only"),
    (Evidence.MEMBER.value, "SINGLE MEMBER", "the listed member only"),
)


def _deg(rad: float | None) -> str:
    return "-" if rad is None else f"{math.degrees(rad):.2f} deg"


def _row(item: str, value: str, evidence: Evidence | str | None) -> dict[str, str]:
    ev = evidence.value if isinstance(evidence, Evidence) else (evidence or "")
    short = next((s for v, s, _ in LEGEND if v == ev), ev.upper())
    return {"item": item, "value": value, "evidence": ev, "tag": short}


def _ranges(region: dict, rec: dict | None) -> list[dict[str, str]]:
    if not region.get("available"):
        return [_row("certified region", f"not available: {region.get('reason')}",
                     Evidence.UNAVAILABLE)]
    c, s = region["certified"], region["sampled"]
    rows = [_row("Kp extent (no unit)", interval_text(c["kp_extent"]), Evidence.CERTIFIED),
            _row("Kd extent", interval_text(c["kd_extent_s"], "s"), Evidence.CERTIFIED)]
    if rec is not None:
        iv = c.get("kp_interval_at_recommended_kd")
        rows.append(_row(f"Kp interval at Kd = {gain_text(rec['kd_s'])} s",
                         "recommended Kd outside the certified region" if iv is None
                         else interval_text(iv), Evidence.CERTIFIED))
    rows.append(_row("certified area", f"{fmt(c['area_s'])} s "
                     f"({pct(region.get('certified_fraction'))} of the sampled region)",
                     Evidence.CERTIFIED))
    rows.append(_row("sampled region", f"Kp {interval_text(s['kp_extent'])}, "
                     f"Kd {interval_text(s['kd_extent_s'], 's')}", Evidence.SAMPLED))
    return rows


def _recommended(d: dict) -> list[dict[str, str]]:
    rec = d.get("recommended")
    if rec is None:
        return [_row("recommended gains",
                     f"not available: {d['design'].get('reason')}", Evidence.UNAVAILABLE)]
    pair = next((p for p in d["gain_pairs"] if p["label"] == "recommended"), {})
    rows = [_row("gains", f"Kp = {gain_text(rec['kp'])}, Kd = {gain_text(rec['kd_s'])} s",
                 None)]
    cert = pair.get("certified_frozen_time")
    rows.append(_row("frozen-time stability, whole box",
                     "inside the certified region" if cert else "NOT inside the certified "
                     "region", Evidence.CERTIFIED if cert else Evidence.NOT_CERTIFIED))
    tv = pair.get("time_varying")
    if tv is not None:
        decay = tv.get("decay_rate_per_s")
        text = tv["verdict"] + ("" if decay is None else
                                f", decay rate >= {fmt(decay, 3)} 1/s")
        if not tv["certified"]:
            text += f" ({pct(tv['certified_fraction'], 0)} of the box certified)"
        rows.append(_row("time-varying burn (LMI)", text,
                         Evidence.CERTIFIED if tv["certified"] else Evidence.NOT_CERTIFIED))
    else:
        rows.append(_row("time-varying burn (LMI)",
                         f"not available: {d['unavailable'].get('time_varying')}",
                         Evidence.UNAVAILABLE))
    if pair.get("fragility_radius") is not None:
        rows.append(_row("margin to the certified boundary",
                         f"{fmt(pair['fragility_radius'], 3)} (distance in the (Kp, Kd) plane)",
                         Evidence.CERTIFIED))
    if pair.get("worst_damping") is not None:
        rows.append(_row("worst dominant damping / worst Re s",
                         f"{fmt(pair['worst_damping'], 3)} / "
                         f"{fmt(pair['worst_real_part_per_s'], 3)} 1/s", Evidence.SAMPLED))
    m = pair.get("margins")
    if m is not None:
        rows.append(_row("worst gain / phase / delay margin",
                         f"x {fmt(m['gain_margin_upper'], 3)} / {fmt(m['phase_margin_deg'], 3)} "
                         f"deg / {fmt(m['delay_margin_s'], 3)} s", Evidence.SAMPLED))
    mc = pair.get("monte_carlo")
    if mc is not None:
        rows.append(_row("max |delta| (engine deflection)",
                         f"{fmt(mc['delta_abs_max_rad'], 3)} rad = {_deg(mc['delta_abs_max_rad'])}"
                         f" (limit {_deg(mc['delta_limit_rad'])}; {mc['n_runs']} runs, "
                         f"{pct(mc['fraction_within_limit'])} within)", Evidence.SAMPLED))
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
    return {"ranges": _ranges(d["region"], d.get("recommended")),
            "recommended": _recommended(d),
            "legend": [{"evidence": v, "tag": s, "meaning": m} for v, s, m in LEGEND]}

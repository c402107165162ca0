"""Key findings: the headline numbers of a report, each with its evidence label.

Built from the JSON-ready results only (never from the analysis objects), so the
table at the top of the HTML and PDF reports shows exactly what ``results.json`` holds.
"""

from __future__ import annotations

from typing import Any

from robustyaw.report.data import Evidence, fmt

__all__ = ["key_findings"]


def _unavailable(res: dict[str, Any] | None) -> str | None:
    if not res:
        return "not available"
    if res.get("available") is False:
        return f"not available: {res.get('reason')}"
    return None


def key_findings(data: dict[str, Any]) -> dict[str, Any]:
    """The key-findings table (``columns``, ``rows``) of report data.

    Examples
    --------
    >>> t = key_findings({"region": {"available": False, "reason": "no module"},
    ...                   "paper_gains": {"kp": 1.33, "kd": 0.2}})
    >>> t["rows"][0]
    ['certified region area', 'not available: no module', 'NOT AVAILABLE']
    """
    rows: list[list[str]] = []

    def add(item: str, value: str, ev: Evidence) -> None:
        rows.append([item, value, ev.label if not value.startswith("not available")
                     else Evidence.UNAVAILABLE.label])

    reg = data.get("region")
    miss = _unavailable(reg)
    if miss:
        add("certified region area", miss, Evidence.UNAVAILABLE)
    else:
        c, s = reg["certified"]["area"], reg["sampled"]["area"]
        add("certified region area", fmt(c), Evidence.CERTIFIED)
        add("sampled region area", fmt(s), Evidence.SAMPLED)
        if s:
            add("certified / sampled area", f"{100 * c / s:.1f} %", Evidence.SAMPLED)
        if "paper_gains_certified" in reg:
            add("paper gains (1.33, 0.2) inside the certified region",
                fmt(reg["paper_gains_certified"]), Evidence.CERTIFIED)
    rec = data.get("recommended_gains")
    des = data.get("design") or {}
    if rec:
        row = next((r for r in des.get("table", []) if r.get("label") == "recommended"), {})
        extra = "" if "certified" not in row else (
            f" (inside the certified region: {fmt(row['certified'])})")
        add("recommended gains", f"Kp = {rec['kp']:.4g}, Kd = {rec['kd']:.4g}{extra}",
            Evidence.CERTIFIED if row.get("certified") else Evidence.SAMPLED)
    else:
        add("recommended gains", _unavailable(des) or "not available", Evidence.UNAVAILABLE)
    tv = data.get("time_varying") or {}
    if _unavailable(tv):
        add("time-varying guarantee", _unavailable(tv), Evidence.UNAVAILABLE)
    for key, r in tv.items():
        if isinstance(r, dict) and "verdict" in r:
            add(f"time-varying guarantee, {key.replace('_', ' ')}",
                f"{r['verdict']} ({100 * r.get('certified_fraction', 0.0):.0f} % of the box)",
                Evidence.CERTIFIED if r.get("certified") else Evidence.NOT_CERTIFIED)
    mc = data.get("monte_carlo") or {}
    if _unavailable(mc):
        add("Monte Carlo max |delta|", _unavailable(mc), Evidence.UNAVAILABLE)
    for key, r in (mc.get("runs") or {}).items():
        add(f"Monte Carlo max |delta|, {key.replace('_', ' ')}",
            f"{r['delta_abs_max']:.4f} rad vs limit {r['delta_limit']:.4f} rad "
            f"({r['n_runs']} runs)", Evidence.SAMPLED)
    sim = (data.get("simulation") or {}).get("paper_gains")
    if sim:
        add("paper's simulation, delta range", f"[{sim['delta_min']:.4f}, "
            f"{sim['delta_max']:.4f}] rad (published [-0.015, 0.081])", Evidence.SIMULATION)
    w = data.get("witness") or {}
    if not _unavailable(w):
        add("witness (not robustly stable)", f"Kp = {w['kp']:.4g}, Kd = {w['kd']:.4g}: member "
            f"with Re s = {w['abscissa']:.3g} 1/s", Evidence.MEMBER)
    return {"caption": "Key findings", "columns": ["finding", "value", "evidence"],
            "rows": rows}

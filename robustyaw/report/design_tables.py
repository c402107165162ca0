"""Report tables of the design: requirements met or missed, what each one costs, the
phase-margin front, the worst cases found by the search. Rendered from ``results.json``.
"""

from __future__ import annotations

import math
from typing import Any

from robustyaw.report.data import Evidence, Table, compared_digits, fmt, gain_text

__all__ = ["requirement_tables", "feasibility_text", "cost_table", "margin_front_table",
           "requirement_labels", "relaxed_labels",
           "search_table", "member_text", "span_text"]


def requirement_labels(check) -> dict[str, str]:
    """Requirement name -> label, from a requirement check of results.json (its ``rows``,
    or the rows themselves)."""
    rows = (check.get("rows") or []) if isinstance(check, dict) else (check or [])
    return {r.get("name"): r.get("label") or r.get("name") for r in rows}


def relaxed_labels(design: dict, check) -> list[str]:
    """Labels of the requirements the design says to relax (``design["binding"]``)."""
    labels = requirement_labels(check)
    return [labels.get(k) or k for k in design.get("binding") or []]


def span_text(span) -> str:
    """``[0.3, 0.7] s`` (``-`` when missing)."""
    return "-" if not span else f"[{fmt(span[0])}, {fmt(span[1])}] s"


def member_text(m: dict | None) -> str:
    """A member of the box in one line (the a_psidelta error only when non-zero)."""
    if not m:
        return "-"
    parts = [f"{k} = {m[k]:.4g}" + (" s" if k.startswith("tau") else "")
             for k in ("tau1", "tau2", "zeta") if k in m]
    if "t" in m:
        parts.append(f"t = {m['t']:.3g} s")
    if m.get("a_error_t0") or m.get("a_error_t1"):
        parts.append(f"a error {m['a_error_t0']:+.3g} -> {m['a_error_t1']:+.3g}")
    return ", ".join(parts)


def _value(x: float | None, unit: str, against: float | None = None) -> str:
    """``x`` in ``unit`` (radians also in degrees), printed with enough digits to differ
    from ``against``, the number it is compared with (a requirement's limit)."""
    if x is None:
        return "-"
    n = compared_digits(x, against, 4)
    if unit == "rad":
        deg = compared_digits(math.degrees(x), None if against is None else
                              math.degrees(against), 3)
        return f"{fmt(x, n)} rad ({math.degrees(x):.{deg}g} deg)"
    return f"{fmt(x, n)} {unit}" if unit != "-" else fmt(x, n)


_EVIDENCE = {"certified": "CERTIFIED", "sampled evidence": "SAMPLED",
             "not certified": "NOT CERTIFIED"}


def requirement_tables(pairs: list[dict[str, Any]], name) -> list[Table]:
    """One table per gain pair with a requirement check."""
    out = []
    for p in pairs:
        chk = p.get("requirements")
        if not chk:
            continue
        rows = []
        for r in chk["rows"]:
            verdict = r["verdict"].upper() if r["verdict"] in ("met", "not met") else r["verdict"]
            by = "" if r["margin"] is None or r["verdict"] not in ("met", "not met") else (
                f" (by {_value(abs(r['margin']), r['unit'])})")
            rows.append((r["label"], _value(r["required"], r["unit"], r["achieved"]),
                         _value(r["achieved"], r["unit"], r["required"]), verdict + by,
                         _EVIDENCE.get(r["evidence"], r["evidence"]),
                         member_text(r["worst_member"]) if r["worst_member"] else r["note"]))
        labels = requirement_labels(chk)
        head = "all met" if chk["all_met"] else "NOT met: " + "; ".join(
            labels.get(k, k) for k in chk["failed"])
        out.append(Table(f"Requirements, {name(p)} over t in {span_text(chk['t_span_s'])}: "
                         f"{head}",
                         ("requirement", "required", "achieved (worst over the box)",
                          "verdict", "evidence", "worst member / note"), tuple(rows)))
    return out


def feasibility_text(design: dict, rec_check: dict | None) -> str:
    """Whether the recommendation meets every requirement, and if not which bind, by how much."""
    stated = design.get("requirements_stated") or {}
    head = ("Stated requirements: " + ", ".join(f"{k} = {v:g}" for k, v in stated.items())
            + " (defaults where the scenario states none; docs/scenario.md).")
    if not design.get("feasible"):
        return (head + " NO certified gain pair meets them all over the design set. The "
                "fewest to relax: " + (", ".join(relaxed_labels(design, rec_check)) or "-")
                + "; the pair shown meets "
                "every other requirement and misses these the least (the table says by how "
                "much). It is NOT a solution of the stated problem.")
    if rec_check is not None and not rec_check["all_met"]:
        failed = [r for r in rec_check["rows"] if r["name"] in rec_check["failed"]]
        parts = []
        for r in failed:
            if r["margin"] is not None:
                parts.append(f"{r['label']} (missed by {_value(abs(r['margin']), r['unit'])})")
            else:
                parts.append(f"{r['label']} ({r['verdict']}: {r['note'] or 'no bound'})")
        return (head + " The recommended pair meets the design's requirements over the design "
                "set, but NOT: " + "; ".join(parts) + ".")
    return head + " The recommended pair meets every one of them (see the evidence column)."


def cost_table(trade: dict | None) -> Table | None:
    """Best correction with and without each stated requirement."""
    rows = []
    for c in (trade or {}).get("costs") or []:
        rows.append((c["label"], fmt(c["best_ratio_with"], 4), fmt(c["best_ratio_without"], 4),
                     fmt(c["cost"], 3)))
    if not rows:
        return None
    return Table("What each requirement costs: the best worst-case |psi(t1)|/|psi(t0)| among "
                 "the evaluated certified pairs with every requirement, and without this one",
                 ("requirement", "best ratio, all requirements", "best ratio without it",
                  "cost (ratio lost)"), tuple(rows), Evidence.SAMPLED)


def margin_front_table(trade: dict | None) -> Table | None:
    """Best correction (and its gains and peak) for each worst-phase-margin floor."""
    rows = []
    limit = (trade or {}).get("limit_rad")
    for r in (trade or {}).get("margin_front") or []:
        if r["best_ratio"] is None:
            rows.append((f">= {r['pm_min_deg']:g}", "no pair", "-", "-", "-", "-"))
            continue
        cert = r.get("certified_peak_delta_rad")
        if cert is not None:
            within = "" if limit is None else (" (within the limit)" if cert <= limit
                                               else " (OVER the limit)")
            cert_text = _value(cert, "rad") + within
        else:
            cert_text = "- (" + (r.get("certified_peak_note") or "not computed") + ")"
        rows.append((f">= {r['pm_min_deg']:g}", fmt(r["best_ratio"], 4),
                     f"({gain_text(r['kp'])}, {gain_text(r['kd_s'])})",
                     _value(r["peak_delta_rad"], "rad"), cert_text, fmt(r["pm_deg"], 3)))
    if not rows:
        return None
    return Table("Front of worst-case phase margin against correction and peak |delta| (other "
                 "requirements held; evaluated front pairs). The certified column is a proof "
                 "over the whole box and burn (finite-burn envelope, re-checked in ball "
                 "arithmetic); the others are sampled",
                 ("worst phase margin floor (deg)", "best |psi(t1)|/|psi(t0)|",
                  "gains (Kp, Kd)", "its peak |delta| (design set, sampled)",
                  "its certified peak |delta| bound", "its worst phase margin (deg)"),
                 tuple(rows), Evidence.SAMPLED)


def search_table(pairs: list[dict[str, Any]], name) -> Table | None:
    """Worst members found by the global search, against the corners and the seeds."""
    rows = []
    for p in pairs:
        s = p.get("worst_case_search")
        if not s:
            continue
        for w in s["worst"].values():
            rows.append((name(p), w["label"], _value(w["value"], w["unit"]),
                         _value(w["corner_value"], w["unit"]),
                         _value(w["seed_value"], w["unit"]),
                         member_text(w["member"]) + ("" if w["interior"] else " (a corner)")))
    if not rows:
        return None
    return Table("Worst cases found by the global search (corners and Monte Carlo seeds, then "
                 "compass search; a lower bound on the true worst case)",
                 ("gain pair", "figure", "worst found", "best corner", "best corner or seed",
                  "worst member"), tuple(rows), Evidence.SAMPLED)

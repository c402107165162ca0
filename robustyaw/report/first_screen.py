"""The first screen's two blocks: the outcome of the study, and the recommendation card.

Both are built from ``results.json`` data only (no analysis runs here) and tolerate
absent fields: a field the study did not produce gives no row, never an error.

**Outcome** (:func:`outcome`), one of four kinds:

- ``"region"``: a certified gain region of useful size;
- ``"sliver"``: a certified region much smaller than the gain window (its extent is under
  :data:`SLIVER_SHARE` of the window along Kp or Kd); the first figure zooms to it;
- ``"none"``: nothing certified. Said plainly, with the witness (an unstable member of a
  gain pair) and what would help (a narrower box, smaller gains, a finer refinement);
- ``"unavailable"``: the region could not be computed (a real failure, with its reason).

**Recommendation card** (:func:`recommendation_card`). Input fields, all optional except
``d["recommended"]`` = ``{"kp", "kd_s"}``:

- ``d["recommended"]["why"]``: one sentence, why this pair and what binds;
- ``d["design"]["objective"]`` (else ``d["design"]["method"]``): the design objective;
- the ``"recommended"`` entry of ``d["gain_pairs"]``: ``certified_frozen_time``,
  ``fragility_radius`` (distance to the certified boundary), ``margins``
  (``phase_margin_deg``, ``gain_margin_upper``, ``delay_margin_s``, ``disk_margin_alpha``),
  ``monte_carlo``, ``finite_burn`` (``certified``, ``delta_bound_rad``, ``window_s``),
  ``time_varying``, ``time_varying_cell``, and ``requirements``: a list of
  ``{"name", "required", "achieved", "passed" (bool or None), "worst_member" (text or a
  dict of parameter values), "evidence" (an :class:`Evidence` value)}``, one per
  requirement of the scenario, each checked over the box.

The card is ``{"available", "title", "why", "objective", "rows", "requirements",
"notes"}``; ``rows`` are ``{"item", "value", "evidence", "tag"}`` like the other
first-screen rows and ``requirements`` rows add ``required``, ``achieved``,
``worst_member`` and ``status`` (``"pass"``, ``"fail"`` or ``"not checked"``).

Examples
--------
>>> o = outcome({"region": {"available": False, "reason": "disk full"}, "scenario": {}})
>>> o["kind"], o["evidence"]
('unavailable', 'not available')
"""

from __future__ import annotations

from typing import Any

from robustyaw.report.data import (
    Evidence,
    compared_digits,
    degrees_compared,
    fmt,
    gain_text,
    interval_text,
    pct,
)
from robustyaw.report.design_tables import relaxed_labels

__all__ = ["outcome", "recommendation_card", "SLIVER_SHARE", "outcome_kind", "zoom_box"]

#: A certified region whose extent along Kp or Kd is below this share of the gain
#: window is a sliver: the first figure is zoomed to it.
SLIVER_SHARE = 0.05

_TAGS = {Evidence.CERTIFIED: "CERTIFIED", Evidence.NOT_CERTIFIED: "NOT CERTIFIED",
         Evidence.SAMPLED: "SAMPLED", Evidence.UNAVAILABLE: "NOT AVAILABLE",
         Evidence.SIMULATION: "SIMULATION", Evidence.MEMBER: "SINGLE MEMBER",
         Evidence.NOT_APPLICABLE: "NOT APPLICABLE"}


def _row(item: str, value: str, evidence: Evidence | str | None) -> dict[str, str]:
    ev = evidence if isinstance(evidence, Evidence) or evidence is None else Evidence(evidence)
    return {"item": item, "value": value, "evidence": "" if ev is None else ev.value,
            "tag": "" if ev is None else _TAGS.get(ev, ev.value.upper())}


def outcome_kind(region: dict, window: tuple | None) -> str:
    """``"region"``, ``"sliver"``, ``"none"`` or ``"unavailable"`` (module docstring).

    Examples
    --------
    >>> cert = {"area_s": 0.008, "kp_extent": [0.006, 0.109], "kd_extent_s": [0.1, 0.2]}
    >>> outcome_kind({"available": True, "certified": cert}, ((0, 70), (0, 3)))
    'sliver'
    >>> outcome_kind({"available": True, "certified": {"area_s": 0.0}}, None)
    'none'
    """
    if not region.get("available"):
        return "unavailable"
    c = region.get("certified") or {}
    if not c.get("area_s") or not c.get("kp_extent") or not c.get("kd_extent_s"):
        return "none"
    if window is None:
        return "region"
    (k0, k1), (d0, d1) = window
    (p0, p1), (q0, q1) = c["kp_extent"], c["kd_extent_s"]
    thin = (p1 - p0) < SLIVER_SHARE * (k1 - k0) or (q1 - q0) < SLIVER_SHARE * (d1 - d0)
    return "sliver" if thin else "region"


def zoom_box(extent_kp, extent_kd, window, pad: float = 0.15):
    """The certified extent padded by ``pad`` of its size on every side, inside the window.

    Examples
    --------
    >>> [[round(v, 5) for v in iv] for iv in zoom_box([0.006, 0.109], [0.1, 0.5],
    ...                                               ((0, 70), (0, 3)))]
    [[0.0, 0.12445], [0.04, 0.56]]
    """
    (k0, k1), (d0, d1) = window
    (p0, p1), (q0, q1) = extent_kp, extent_kd
    dp, dq = max(p1 - p0, 1e-12), max(q1 - q0, 1e-12)
    return ((float(max(k0, p0 - pad * dp)), float(min(k1, p1 + pad * dp))),
            (float(max(d0, q0 - pad * dq)), float(min(d1, q1 + pad * dq))))


def _window(d: dict) -> tuple | None:
    sc = d.get("scenario") or {}
    if sc.get("kp_range") and sc.get("kd_range"):
        return tuple(sc["kp_range"]), tuple(sc["kd_range"])
    return None


def _witness_text(w: dict) -> str | None:
    if not w or not w.get("available"):
        return None
    m = w["member"]
    return (f"Kp = {gain_text(w['kp'])}, Kd = {gain_text(w['kd_s'])} s is unstable for the "
            f"member tau1 = {m['tau1_s']:.4g} s, tau2 = {m['tau2_s']:.4g} s, zeta = "
            f"{m['zeta']:.3g} at t = {m['t_s']:.3g} s (a root at Re s = "
            f"{w['abscissa_per_s']:.3g} 1/s)")


def _binding_bounds(d: dict) -> list[str]:
    """The box bounds the witness's unstable member sits on (tightening them removes it)."""
    w, sc = d.get("witness") or {}, d.get("scenario") or {}
    if not w.get("available"):
        return []
    m = w["member"]
    out = []
    for name, key, unit in (("tau1", "tau1_s", " s"), ("tau2", "tau2_s", " s"),
                            ("zeta", "zeta", "")):
        lo, hi = sc.get(name) or (None, None)
        v = m.get(key)
        if v is None or lo is None:
            continue
        tol = 1e-9 * max(abs(hi), 1e-12)
        if abs(v - hi) <= tol and hi > lo:
            out.append(f"the upper bound of {name} ({fmt(hi)}{unit})")
        elif abs(v - lo) <= tol and hi > lo:
            out.append(f"the lower bound of {name} ({fmt(lo)}{unit})")
    return out


def _advice(d: dict) -> list[str]:
    sc = d.get("scenario") or {}
    reg = d.get("region") or {}
    out = []
    bounds = _binding_bounds(d)
    out.append("A narrower actuator box: " + (
        "the witness's unstable member sits on " + " and ".join(bounds) + "; tightening it "
        "removes that member" if bounds else "every actuator of the box must be stabilised "
        "at once; a tighter tau1, tau2 or zeta interval (a better-known steering machine) "
        "shrinks the family") + ".")
    k0, d0 = (sc.get("kp_range") or [0, 0])[0], (sc.get("kd_range") or [0, 0])[0]
    if k0 > 0 or d0 > 0:
        out.append(f"Smaller gains: the gain window starts at Kp = {fmt(k0)}, Kd = {fmt(d0)} "
                   "s; a slow actuator tolerates only small gains, so a window starting at 0 "
                   "(`kp_range`, `kd_range` of the scenario) may contain a certified region.")
    else:
        out.append("Smaller gains: for a slow or lightly damped actuator the robust region, "
                   "if any, hugs the origin; a smaller gain window (`kp_range`, `kd_range`) "
                   "makes the certified refinement look there.")
    samp = (reg.get("sampled") or {}).get("area_s")
    if samp:
        out.append(f"The sampled region (evidence, not a proof) has area {fmt(samp)} s: a "
                   "finer certified refinement may prove part of it.")
    return out


def outcome(d: dict[str, Any]) -> dict[str, Any]:
    """The study's outcome for the first screen: kind, headline, evidence, details, advice."""
    reg = d.get("region") or {}
    window = _window(d)
    kind = outcome_kind(reg, window)
    out: dict[str, Any] = {"kind": kind, "details": [], "advice": []}
    if kind == "unavailable":
        out.update(headline=f"The gain region could not be computed: {reg.get('reason')}",
                   evidence=Evidence.UNAVAILABLE.value)
        return out
    c, s = reg["certified"], reg.get("sampled") or {}
    if kind == "none":
        (k0, k1), (d0, d1) = window or ((None, None), (None, None))
        out.update(headline="Nothing is certified: no gain pair of the window Kp "
                            f"[{fmt(k0)}, {fmt(k1)}], Kd [{fmt(d0)}, {fmt(d1)}] s is proven to "
                            "stabilise every actuator of the box",
                   evidence=Evidence.NOT_CERTIFIED.value)
        out["details"].append(
            "The sampled region is empty as well: every sampled gain pair has an unstable "
            "member." if not s.get("area_s") else
            f"The sampled region (evidence) has area {fmt(s['area_s'])} s, Kp "
            f"{interval_text(s.get('kp_extent'))}, Kd {interval_text(s.get('kd_extent_s'), 's')}"
            ", but no cell of it was proven.")
        wt = _witness_text(d.get("witness") or {})
        if wt:
            out["details"].append(f"Witness (a counter-example, checked by its roots): {wt}.")
        out["advice"] = _advice(d)
        return out
    area, frac = c["area_s"], reg.get("certified_fraction")
    ext = (f"Kp {interval_text(c['kp_extent'])}, Kd {interval_text(c['kd_extent_s'], 's')}")
    if kind == "sliver":
        (k0, k1), (d0, d1) = window
        share_kp = (c["kp_extent"][1] - c["kp_extent"][0]) / (k1 - k0)
        share_kd = (c["kd_extent_s"][1] - c["kd_extent_s"][0]) / (d1 - d0)
        out.update(headline=f"A thin certified region: {fmt(area, 3)} s, {ext}",
                   evidence=Evidence.CERTIFIED.value)
        out["details"].append(
            f"It spans {pct(share_kp)} of the Kp window and {pct(share_kd)} of the Kd window "
            "(Kp [" + f"{fmt(k0)}, {fmt(k1)}], Kd [{fmt(d0)}, {fmt(d1)}] s): Figure 1 is "
            "zoomed to it. Gains outside it are not proven; the region is small because the "
            "actuator box is hard to stabilise.")
    else:
        out.update(headline=f"Certified gain region: {fmt(area, 4)} s, {ext}",
                   evidence=Evidence.CERTIFIED.value)
    delay = reg.get("loop_delay_s")
    if frac is not None:
        out["details"].append(f"{pct(frac)} of the sampled region (evidence) is certified "
                              "(a proof for every actuator of the box and every instant of the "
                              "burn window, frozen time"
                              + (f", every loop delay in [{fmt(delay[0])}, {fmt(delay[1])}] s"
                                 if delay else "") + ").")
    return out


def _requirement_rows(pair: dict) -> list[dict[str, Any]]:
    rows = []
    reqs = pair.get("requirements") or []
    if isinstance(reqs, dict):  # the design's requirement check: {"rows": [...], ...}
        reqs = reqs.get("rows") or []
    for r in reqs:
        passed = r.get("passed")
        if r.get("verdict") in ("not stated", "not computed"):
            passed = None
        status = "not checked" if passed is None else ("pass" if passed else "fail")
        who = r.get("worst_member")
        if isinstance(who, dict):  # a zero a_psidelta error is not shown; no "-0"
            who = ", ".join(f"{k} = {fmt(v + 0.0) if isinstance(v, float) else fmt(v)}"
                            for k, v in who.items() if not (k.startswith("a_error") and not v))
        ev = r.get("evidence")
        n = compared_digits(r.get("required"), r.get("achieved"), 4)  # both sides visible

        def num(x, n=n):
            return "-" if x is None else (fmt(x, n) if isinstance(x, (int, float)) else str(x))
        unit = f" {r['unit']}" if r.get("unit") and r.get("unit") != "-" else ""
        rows.append({"name": str(r.get("label") or r.get("name", "?")),
                     "required": num(r.get("required")) + (unit if r.get("required") is not None
                                                          else ""),
                     "achieved": num(r.get("achieved")) + (unit if r.get("achieved") is not None
                                                          else ""),
                     "worst_member": who or "-",
                     "status": status, "evidence": ev or "",
                     "tag": _TAGS.get(Evidence(ev), ev.upper()) if ev else ""})
    return rows


def _tv_rows(d: dict, pair: dict) -> list[dict[str, str]]:
    """Which time-varying statement holds: the finite burn, and for all time."""
    rows = []
    limit = ((d.get("scenario") or {}).get("vehicle") or {}).get("delta_limit")
    fb = pair.get("finite_burn")
    env = (pair.get("requirements") or {}).get("envelope") \
        if isinstance(pair.get("requirements"), dict) else None
    if env is not None and env.get("certified") and env.get("delta_peak_rad") is not None:
        # the tightest certified finite-burn bound (envelope or ellipsoid), for this claim
        t0, t1 = env.get("t_span_s") or (None, None)
        fb = {"certified": True, "delta_bound_rad": env["delta_peak_rad"],
              "window_s": [t0, t1]}
    elif fb is None and env is not None:    # e.g. with a loop delay: say why, never a pass
        fb = {"certified": False, "reason": env.get("reason"), "window_s": env.get("t_span_s")}
    if fb is not None:
        t0, t1 = fb.get("window_s") or (None, None)
        span = f"t in [{fmt(t0)}, {fmt(t1)}] s" if t0 is not None else "the burn window"
        if fb.get("certified") and fb.get("delta_bound_rad") is not None:
            b = fb["delta_bound_rad"]
            b_deg, lim_deg = degrees_compared(b, limit)
            if limit is not None and b > limit:  # the claim that matters is not proven
                rows.append(_row(f"finite burn, {span}: deflection limit",
                                 f"not proven: the certified bound on |delta| is {b_deg}, "
                                 f"above the {lim_deg} limit", Evidence.NOT_CERTIFIED))
            else:
                rows.append(_row(f"finite burn, {span}: certified peak |delta|",
                                 f"<= {b_deg}" + ("" if limit is None else
                                                  f", within the {lim_deg} limit"),
                                 Evidence.CERTIFIED))
        else:
            rows.append(_row(f"finite burn, {span}", "no certified bound: " + str(
                fb.get("reason") or "not certified").removeprefix("not certified: "),
                Evidence.NOT_CERTIFIED))
    tv, cell = pair.get("time_varying"), pair.get("time_varying_cell")
    if cell is not None:
        rows.append(_row("for all time, any a(t) within the rate bound",
                         "stable: inside a gain cell certified by one LMI", Evidence.CERTIFIED))
    elif tv is not None and tv.get("loop_delay_note"):
        rows.append(_row("for all time, any a(t) within the rate bound",
                         "not certified with the loop delay (the LMI certificate is about the "
                         "loop without the delay)", Evidence.NOT_CERTIFIED))
    elif tv is not None:
        rows.append(_row("for all time, any a(t) within the rate bound",
                         "stable (LMI certificate)" if tv.get("certified") else
                         f"not proven ({pct(tv.get('certified_fraction'), 0)} of the box "
                         "certified)", Evidence.CERTIFIED if tv.get("certified")
                         else Evidence.NOT_CERTIFIED))
    return rows


def recommendation_card(d: dict[str, Any]) -> dict[str, Any]:
    """The recommended gains' card (fields in the module docstring).

    Examples
    --------
    >>> c = recommendation_card({"recommended": None, "design": {"reason": "nothing certified"}})
    >>> c["available"], c["title"]
    (False, 'No recommended gains: nothing certified')
    """
    rec = d.get("recommended")
    design = d.get("design") or {}
    if rec is None:
        return {"available": False, "title": f"No recommended gains: {design.get('reason')}",
                "why": None, "objective": None, "rows": [], "requirements": [], "notes": []}
    pair = next((p for p in d.get("gain_pairs") or [] if p.get("label") == "recommended"), {})
    rows = []
    cert = pair.get("certified_frozen_time")
    delay = (d.get("region") or {}).get("loop_delay_s")
    if cert is not None:
        rows.append(_row("frozen-time stability, whole box" + (
            f", every loop delay in [{fmt(delay[0])}, {fmt(delay[1])}] s" if delay else ""),
                         "inside the certified region" if cert else
                         "NOT inside the certified region",
                         Evidence.CERTIFIED if cert else Evidence.NOT_CERTIFIED))
    r = pair.get("fragility_radius")
    if r is not None:
        rows.append(_row("distance to the certified boundary",
                         f"{fmt(r, 3)} in the (Kp, Kd) plane" if r > 0 else
                         "0: on the boundary (no back-off)",
                         Evidence.CERTIFIED if r > 0 else Evidence.NOT_CERTIFIED))
    rows += _tv_rows(d, pair)
    m = pair.get("margins") or {}
    if m:
        parts = []
        if m.get("phase_margin_deg") is not None:
            parts.append(f"phase {fmt(m['phase_margin_deg'], 3)} deg")
        if m.get("gain_margin_upper") is not None:
            parts.append(f"gain x {fmt(m['gain_margin_upper'], 3)}")
        if m.get("disk_margin_alpha") is not None:
            parts.append(f"disk {fmt(m['disk_margin_alpha'], 3)}")
        if m.get("delay_margin_s") is not None:
            parts.append(f"delay {fmt(m['delay_margin_s'], 3)} s (PM / w_c)")
        at = (f", command {fmt(m['loop_delay_s'])} s late" if m.get("loop_delay_s") else "")
        rows.append(_row(f"worst margins over the box (loop at the actuator input{at})",
                         ", ".join(parts) or "-", Evidence.SAMPLED))
        if m.get("certified_delay_margin_s") is not None:
            rows.append(_row("delay margin (every member, every loop delay up to it)",
                             f"{fmt(m['certified_delay_margin_s'], 3)} s",
                             Evidence.CERTIFIED))
    if pair.get("worst_damping") is not None:
        rows.append(_row("worst dominant damping" + (
            " (loop without the delay)" if m.get("loop_delay_s") else ""),
            fmt(pair["worst_damping"], 3), Evidence.SAMPLED))
    mc = pair.get("monte_carlo")
    if mc is not None:
        mx, lim = degrees_compared(mc["delta_abs_max_rad"], mc["delta_limit_rad"])
        rows.append(_row("max |delta| over the Monte Carlo",
                         f"{mx} (limit {lim}; "
                         f"{mc['n_runs']} runs, {pct(mc['fraction_within_limit'])} within)",
                         Evidence.SAMPLED))
    notes = []
    tvr = d.get("time_varying_region") or {}
    if tvr.get("n_cells") and pair.get("time_varying_cell") is None \
            and not tvr.get("loop_delay_note"):
        notes.append(f"Not in any of the {tvr['n_cells']} gain cells certified for the "
                     "time-varying burn: the design objective does not require that "
                     "certificate" + (f" ({design['tv_reason']})" if design.get("tv_reason")
                                      else "") + ".")
    gains = f"Kp = {gain_text(rec['kp'])}, Kd = {gain_text(rec['kd_s'])} s"
    why = rec.get("why")
    if design.get("feasible") is False:
        relax = relaxed_labels(design, pair.get("requirements"))
        why = ("NO certified gain pair meets every stated requirement. Fewest to relax: "
               + (", ".join(relax) or "-") + "; these gains meet every other requirement "
               "over the design set and miss these the least (the table below says by how "
               "much, over the box).")
    return {"available": True,
            "title": (f"Recommended gains: {gains}" if design.get("feasible") is not False
                      else f"Best compromise, NOT every requirement met: {gains}"),
            "why": why, "objective": design.get("objective") or design.get("method"),
            "rows": rows, "requirements": _requirement_rows(pair), "notes": notes}

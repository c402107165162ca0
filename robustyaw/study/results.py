"""The study's results as plain data (``results.json``), shaped by a JSON Schema.

Numbers stay numbers; a key's suffix gives its unit (``_s`` seconds, ``_rad`` radians,
``_per_s`` 1/s, ``_per_s2`` 1/s^2, ``_per_s3`` 1/s^3; Kp is dimensionless and Kd is in
s, so gain-plane areas are in s). Bulky data (single-member polygons, boundary
stretches, sub-box certificates) appear only with ``full=True``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robustyaw.region.window import window_edges_reached
from robustyaw.timevarying.claim import BurnClaim

__all__ = ["SCHEMA_VERSION", "jsonable", "region_data", "gain_pair_data", "interval_at",
           "tradeoff_data", "design_data",
           "witness_data", "paper_data", "simulation_data", "tv_region_data", "tv_cell_of",
           "finite_burn_data", "actuator_map_data"]

#: Version of the ``results.json`` layout (see ``robustyaw/report/schema/``).
SCHEMA_VERSION = "1.2"


def jsonable(x: Any) -> Any:
    """Convert numpy types, tuples, complex numbers and enums to strict-JSON values.

    Non-finite floats become ``None``.

    Examples
    --------
    >>> jsonable({"a": np.float64(1.5), "b": (1, np.int64(2)), "c": float("nan"), "d": 1j})
    {'a': 1.5, 'b': [1, 2], 'c': None, 'd': [0.0, 1.0]}
    """
    import enum

    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer, int)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (complex, np.complexfloating)):
        return [jsonable(float(x.real)), jsonable(float(x.imag))]
    if isinstance(x, enum.Enum):
        return jsonable(x.value)
    if x is None or isinstance(x, str):
        return x
    if hasattr(x, "to_dict"):
        return jsonable(x.to_dict())
    return str(x)


def _rounded(poly, digits: int = 6) -> list[list[float]]:
    """A ring without collinear vertices, rounded to ``digits`` significant digits."""
    import shapely
    from shapely.geometry import Polygon

    ring = np.asarray(poly, float)
    if len(ring) >= 4:
        simple = shapely.simplify(Polygon(ring), 0.0)
        if not simple.is_empty and simple.geom_type == "Polygon":
            ring = np.asarray(simple.exterior.coords)
    return [[float(f"{v:.{digits}g}") for v in p] for p in ring.tolist()]


def interval_at(geometry, kp: float, kd: float, kp_window) -> list[float] | None:
    """The Kp interval of ``geometry`` on the line Kd = ``kd`` that contains ``kp``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> interval_at(box(1, 0, 3, 1).union(box(4, 0, 5, 1)), 4.5, 0.5, (0, 10))
    [4.0, 5.0]
    """
    import shapely
    from shapely.geometry import LineString

    if geometry is None or geometry.is_empty:
        return None
    line = LineString([(kp_window[0] - 1.0, kd), (kp_window[1] + 1.0, kd)])
    cut = geometry.intersection(line)
    best = None
    for part in shapely.get_parts(cut):
        if part.is_empty or part.geom_type not in ("LineString", "Point"):
            continue
        x0, _, x1, _ = part.bounds
        if x0 - 1e-12 <= kp <= x1 + 1e-12:
            best = [float(x0), float(x1)]
    return best


def region_data(region, recommended, scenario, full: bool) -> dict[str, Any]:
    """Certified and sampled region: areas, extents, pieces (polygons of the union)."""
    cert, samp = region.certified, region.sampled
    cg = cert.geometry
    c_area, s_area = float(cert.area), float(getattr(region, "sampled_area", samp.area))
    cb = None if cg.is_empty else cg.bounds
    sb = samp.geometry.bounds
    rec_iv = None
    if recommended is not None:
        rec_iv = interval_at(cg, recommended[0], recommended[1], scenario.kp_range)
    shaping = []
    for w in list(getattr(region, "worst_members", []))[:6]:
        m = w["member"]
        shaping.append({"t_s": m["t"], "tau1_s": m["tau1"], "tau2_s": m["tau2"],
                        "zeta": m["zeta"], "box_vertex": bool(w.get("actuator_vertex")),
                        "boundary_share": w.get("boundary_share")})
    cdict = cert.to_dict() if hasattr(cert, "to_dict") else {}
    sdict = samp.to_dict() if hasattr(samp, "to_dict") else {}
    delayed_polys = None
    if getattr(region, "delayed_sampled", None) is not None:
        import shapely

        delayed_polys = [_rounded(np.asarray(g.exterior.coords))
                         for g in shapely.get_parts(region.delayed_sampled)
                         if g.geom_type == "Polygon" and not g.is_empty]
    out = {
        "available": True, "reason": None,
        "certified": {
            "area_s": c_area,
            "kp_extent": None if cb is None else [cb[0], cb[2]],
            "kd_extent_s": None if cb is None else [cb[1], cb[3]],
            "kp_interval_at_recommended_kd": rec_iv,
            "n_cells": cdict.get("n_cells"),
            "min_normalised_margin": cdict.get("min_normalised_margin"),
            "recheck": cdict.get("details", {}).get("recheck"),
            "recheck_s": cdict.get("details", {}).get("recheck_s"),
            "dropped_by_recheck": cdict.get("details", {}).get("dropped_by_recheck"),
            "polygons": [_rounded(p) for p in cert.polygons],
        },
        "sampled": {
            "area_s": s_area,
            "kp_extent": [sb[0], sb[2]],
            "kd_extent_s": [sb[1], sb[3]],
            "n_members": sdict.get("n_members"),
            "polygons": [_rounded(p) for p in samp.polygons],
            "shaping_members": shaping,
            "window_edges_reached": window_edges_reached(samp.geometry, scenario.kp_range,
                                                         scenario.kd_range),
        },
        "certified_fraction": c_area / s_area if s_area > 0 else None,
        # with a loop delay: certified for every delay in [0, T_hi], compared with the
        # sampled region of the delayed family (evidence)
        "loop_delay_s": None if getattr(region, "delayed_sampled", None) is None
        else [0.0, float(scenario.loop_delay[1])],
        "sampled_delayed_area_s": None if getattr(region, "delayed_sampled", None) is None
        else float(region.sampled_area),
        "sampled_delayed_polygons": delayed_polys,
        "resolution": jsonable(getattr(region, "resolution", None)),
        "timings_s": jsonable(getattr(region, "timings", {})),
    }
    if full:
        out["full"] = jsonable({"certified": cdict, "sampled": sdict})
    return out


#: With a loop delay: what the time-varying LMI and finite-burn certificates are about.
WITHOUT_DELAY = ("holds for the loop WITHOUT the loop delay (the time-varying LMI and "
                 "finite-burn certificates do not model the latency): not a claim about the "
                 "delayed loop; not certified with the loop delay")


def _delay(scenario) -> float:
    d = getattr(scenario, "loop_delay", None)
    return 0.0 if d is None else float(d[1])


def _undelayed(out: dict | None, scenario, moved=("certified", "verdict")) -> dict | None:
    """With a loop delay: each key of ``moved`` kept as ``<key>_without_delay``, the claim
    itself not certified (``certified`` False, ``verdict`` "not certified", numbers None)
    and the note :data:`WITHOUT_DELAY`, so no consumer reads an undelayed proof as a claim
    about the delayed loop. Unchanged without a delay."""
    if out is None or not _delay(scenario):
        return out
    out = dict(out)
    for key in moved:
        out[f"{key}_without_delay"] = out.get(key)
        out[key] = (False if key == "certified" else "not certified" if key == "verdict"
                    else 0.0 if key == "certified_fraction" else None)
    out["loop_delay_note"] = WITHOUT_DELAY
    if "reason" in out:
        out["reason"] = WITHOUT_DELAY
    return out


def _check_evidence(name: str, verdict: str) -> str:
    if verdict == "certified stable":
        return "certified"
    if verdict == "unstable member found":
        return "counter-example"
    return "sampled evidence" if name == "worst_member_search" else "not certified"


def tv_cell_of(tvr, gains, scenario=None) -> dict[str, Any] | None:
    """The certified cell of the time-varying region ``tvr`` that contains ``gains``
    (its certificate covers every gain pair of the cell), re-verified in ball
    arithmetic against the region's claim (and ``scenario``'s: its box, a range and
    rate bound); None if none."""
    if tvr is None or not tvr.certificates:
        return None
    claim = tvr.claim if scenario is None else BurnClaim.from_scenario(scenario)
    inside = [c for c in tvr.certificates
              if c.kp[0] <= gains[0] <= c.kp[1] and c.kd[0] <= gains[1] <= c.kd[1]]
    for cert in inside:
        if cert.verify(claim.for_cell(cert.kp, cert.kd), rigorous=True):
            return {"cell": [cert.kp[0], cert.kp[1], cert.kd[0], cert.kd[1]],
                    "verified": True}
    return None


def gain_pair_data(label: str, gains, *, design_row=None, mc=None, tv=None, fb=None,
                   checks=None, check_names=(), tv_cell=None, req=None, search=None,
                   full: bool = False, scenario=None) -> dict[str, Any]:
    """Everything known about one gain pair (recommended, or the paper's).

    ``tv_cell``: from :func:`tv_cell_of`, the certified time-varying gain cell holding
    the pair (a proof for the burn even when the pair's own LMI ``tv`` fails).
    """
    row = design_row or {}
    out: dict[str, Any] = {
        "label": label, "kp": float(gains[0]), "kd_s": float(gains[1]),
        "certified_frozen_time": row.get("certified"),
        "worst_damping": row.get("worst_damping"),
        "certified_dominant_damping": row.get("certified_dominant_damping"),
        "certified_decay_rate_per_s": row.get("certified_decay_rate"),
        "worst_real_part_per_s": row.get("worst_abscissa"),
        "fragility_radius": row.get("fragility_radius"),
        "margins": None if "worst_pm" not in row else {
            "gain_margin_upper": row.get("worst_gm_upper"),
            "phase_margin_deg": row.get("worst_pm"),
            "delay_margin_s": row.get("worst_delay"),        # sampled PM / w_c (evidence)
            "certified_delay_margin_s": row.get("certified_delay"),      # proof
            "disk_margin_alpha": row.get("worst_disk_alpha"),
            "loop_delay_s": row.get("margins_loop_delay_s", 0.0)},
        "monte_carlo": None, "time_varying": None, "checks": None, "finite_burn": None,
        "time_varying_cell": tv_cell,
        "requirements": None if req is None else req.to_dict(),
        "worst_case_search": None if search is None else search.to_dict(),
        "delta_abs_max_rad": row.get("delta_abs_max"),
        "delta_rate_abs_max_rad_per_s": row.get("delta_rate_abs_max"),
        "worst_psi_ratio": row.get("worst_psi_ratio"),
    }
    if mc is not None:
        wp = mc.worst_params
        out["monte_carlo"] = {
            "n_runs": int(len(mc.samples)), "seed": int(mc.seed),
            "delta_abs_max_rad": mc.delta_abs_max, "delta_limit_rad": mc.delta_limit,
            "fraction_within_limit": mc.fraction_within_limit,
            "within_engine_limit": bool(mc.delta_abs_max <= mc.delta_limit),
            "t_span_s": list(mc.t_span), "loop_delay_s": mc.info.get("loop_delay_s", 0.0),
            "worst_actuator": {"tau1_s": wp["tau1"], "tau2_s": wp["tau2"], "zeta": wp["zeta"]}}
    if tv is not None:
        tests: dict[str, int] = {}
        for b in tv.sub_boxes:
            key = "none" if b.test is None else str(b.test)
            tests[key] = tests.get(key, 0) + 1
        claim = None if scenario is None else BurnClaim.from_scenario(scenario).for_cell(
            (tv.kp, tv.kp), (tv.kd, tv.kd))
        out["time_varying"] = {
            "verdict": tv.verdict.value,
            # certified: the verdict, re-verified in balls against the scenario's claim
            "certified": bool(tv.certified and tv.verify(claim, rigorous=True)),
            "certified_fraction": tv.certified_fraction,
            "decay_rate_per_s": None if math.isnan(tv.decay_rate) else tv.decay_rate,
            "a_rate_bound_per_s3": tv.a_rate, "n_sub_boxes": len(tv.sub_boxes),
            "tests": tests, "obstructions": [list(o) for o in tv.obstructions],
            "budget_exhausted": bool(tv.budget_exhausted), "elapsed_s": tv.elapsed}
        if full:
            out["time_varying"]["full"] = jsonable(tv.to_dict())
        out["time_varying"] = _undelayed(out["time_varying"], scenario, (
            "certified", "verdict", "certified_fraction", "decay_rate_per_s"))
    if fb is not None:
        out["finite_burn"] = _undelayed(finite_burn_data(fb, full, scenario, tuple(gains)),
                                        scenario, ("certified", "verdict", "gamma",
                                                   "delta_bound_rad", "delta_bound_deg"))
    if _delay(scenario):      # proofs about the undelayed polynomial family: kept aside
        for key in ("certified_dominant_damping", "certified_decay_rate_per_s"):
            out[f"{key}_without_delay"], out[key] = out[key], None
    if tv_cell is not None and _delay(scenario):     # a proof about the undelayed loop
        out["time_varying_cell"] = None
        out["time_varying_cell_without_delay"] = {**tv_cell, "loop_delay_note": WITHOUT_DELAY}
    if checks is not None:
        rows = []
        for (name, short), r in zip(check_names, checks, strict=True):
            rows.append({"test": short, "theorem": r.theorem, "verdict": r.verdict.value,
                         "evidence": _check_evidence(name, r.verdict.value),
                         "assumptions_held": bool(r.assumptions_held),
                         "min_normalised_margin": r.details.get("min_normalised_margin"),
                         "worst_real_part_per_s": r.worst_member.get("spectral_abscissa"),
                         "reason": r.details.get("reason")})
        out["checks"] = rows
    return jsonable(out)


def simulation_data(sim, label: str) -> dict[str, Any]:
    """Summary numbers of one time-varying run."""
    p = sim.params
    return jsonable({"label": label, "kp": p["kp"], "kd_s": p["kd"],
                     "actuator": {"tau1_s": p["tau1"], "tau2_s": p["tau2"], "zeta": p["zeta"]},
                     "delta_min_rad": sim.delta_min, "delta_max_rad": sim.delta_max,
                     "delta_limit_rad": sim.delta_limit, "within_limit": sim.within_limit,
                     "t_span_s": list(sim.t_span), "loop_delay_s": p.get("loop_delay", 0.0),
                     "psi_final_rad": float(sim.x[2, -1]),
                     "psi_rate_final_rad_per_s": float(sim.x[3, -1])})


def witness_data(w) -> dict[str, Any]:
    """The counter-example: gains, the unstable member, its roots and its divergence."""
    m = w.member
    return jsonable({
        "available": True, "reason": None, "kp": m["kp"], "kd_s": m["kd"],
        "member": {"t_s": m["t"], "tau1_s": m["tau1"], "tau2_s": m["tau2"], "zeta": m["zeta"],
                   "a_psidelta_per_s2": m["a_psidelta"]},
        "abscissa_per_s": m["abscissa"], "roots_per_s": list(m["roots"]),
        "inside_certified_region": w.inside_certified, "t_final_s": w.t_final,
        # a time-invariant member (coefficients frozen at one instant of the burn),
        # simulated for t_final_s from its initial state: its time is not burn time
        "frozen_at_s": m["t"], "time_axis": "time since the frozen member's initial state",
        "psi_growth": w.psi_growth, "grid": w.grid})


def finite_burn_data(fb, full: bool, scenario=None, gains=None) -> dict[str, Any]:
    """A finite-burn certificate: certified growth factor and peak |delta| bound."""
    # certified: the verdict, and a proof in balls that covers the scenario's claim
    ok = fb.verdict.value == "certified" and bool(fb.verify(scenario, rigorous=True,
                                                            gains=gains))
    gamma = fb.gamma if ok and math.isfinite(fb.gamma) else None
    bound = fb.delta_bound if ok and math.isfinite(fb.delta_bound) else None
    out = {"certified": ok, "verdict": fb.verdict.value,
           "reason": fb.reason or (None if ok else "the certificate did not re-verify"),
           "window_s": list(fb.window), "gamma": gamma,
           "growth_lambda_per_s": fb.growth.lam if ok and fb.growth is not None else None,
           "delta_bound_rad": bound,
           "delta_bound_deg": None if bound is None else math.degrees(bound),
           "disturbance_bound_per_s2": fb.w_max, "x0": list(fb.x0),
           "elapsed_s": fb.elapsed}
    if full:
        out["full"] = fb.to_dict()
    return jsonable(out)


def tv_region_data(tvr, full: bool, scenario=None) -> dict[str, Any]:
    """The certified time-varying gain region (union of LMI-certified cells), summarised.

    The cells are listed; the per-cell certificates only with ``full`` (they are
    re-checkable from those numbers).
    """
    d = tvr.to_dict()
    ratio = tvr.area_ratio
    out = {"available": True, "reason": None,
           "kind": "certified cells",
           "label": "certified (union of cells proven by one LMI each)",
           # every listed cell re-verified from its numbers (vacuously true with none)
           "verified": bool(tvr.verify_all(rigorous=True, scenario=scenario))
           if tvr.certificates else True,
           "verification": "ball arithmetic (python-flint), exact parameter box",
           "area_s": tvr.area, "frozen_area_s": tvr.frozen_area,
           "area_ratio": None if math.isnan(ratio) else ratio,
           "cells": d["cells"], "n_cells": len(d["cells"]),
           "n_failed": len(d["failed"]), "n_untested": len(d["untested"]),
           "failed_cells": d["failed"], "untested_cells": d["untested"],
           "budget_exhausted": bool(tvr.stopped_by),
           "stopped_by": tvr.stopped_by or None,
           "budget_solves": tvr.settings.max_solves, "cpu_s": tvr.cpu_time,
           "n_solves": tvr.n_solves, "a_rate_bound_per_s3": tvr.a_rate,
           "elapsed_s": tvr.elapsed}
    if full:
        out["full"] = d
    if _delay(scenario):
        out["label"] = "certified for the loop without the loop delay (not for the delayed loop)"
        out["loop_delay_note"] = WITHOUT_DELAY
    return jsonable(out)


def paper_data(p, full: bool) -> dict[str, Any]:
    """The paper's published numbers against ours."""
    areas = []
    for a in p.areas:
        d = {k: v for k, v in a.items() if k != "polygons" or full}
        areas.append(d)
    from robustyaw.reproduction.paper import PAPER_SIM_NOTE

    sim = simulation_data(p.simulation, "paper")
    sim["published_delta_range_rad"] = list(p.published["delta_range_rad"])
    sim["note"] = PAPER_SIM_NOTE
    return jsonable({
        "available": True, "reason": None,
        "roots": [{"model": r["model"], "published_per_s": r["published"],
                   "computed_per_s": r["computed"], "abs_error_per_s": r["abs_error"],
                   "rel_error": r["rel_error"]} for r in p.roots],
        "reduced_model": p.reduced_model,
        "reduction_error": [{"bandwidth_rad_per_s": e["bandwidth"],
                             "max_relative_error": e["max_relative_error"],
                             "max_phase_error_deg": e["max_phase_error_deg"]}
                            for e in p.reduction_error],
        "loop_gain": p.loop_gain, "k4": p.k4, "cross_check_grid": p.grid,
        "stability_areas": areas, "simulation": sim, "published": p.published})


def tradeoff_data(trade, is_paper: bool) -> dict[str, Any] | None:
    """The design's Pareto front (worst peak |delta| against worst |psi(t1)|/psi(0)).

    ``None`` when the design has no trade-off; the paper's mark only for its scenario.
    """
    if trade is None or not hasattr(trade, "to_dict"):
        return None
    d = trade.to_dict()
    marks = [{"label": "paper" if m["label"].startswith("paper") else m["label"],
              "kp": m["kp"], "kd_s": m["kd"], "peak_delta_rad": m["design_set_peak_delta"],
              "psi_ratio": m["design_set_psi_ratio"]}
             for m in d.get("marks", []) if is_paper or not m["label"].startswith("paper")]
    def thin(front: dict, n: int = 150) -> dict[str, list[float]]:
        """At most ``n`` points of a front (evenly spaced), 5 significant digits."""
        peak, ratio = np.asarray(front["peak_delta"], float), np.asarray(front["psi_ratio"], float)
        keep = np.unique(np.linspace(0, len(peak) - 1, min(n, len(peak))).round().astype(int)) \
            if len(peak) else np.zeros(0, int)
        return {"peak_delta_rad": [float(f"{v:.5g}") for v in peak[keep]],
                "psi_ratio": [float(f"{v:.5g}") for v in ratio[keep]]}

    return jsonable({
        "criterion": d.get("criterion"), "limit_rad": d.get("limit"),
        "backoff_rad": d.get("backoff"), "t_span_s": d.get("t_span_s"),
        "min_damping": d.get("min_damping"),
        "front": thin(d["front"]), "front_damped": thin(d["front_damped"]),
        "n_evaluated": d.get("n_evaluated"), "marks": marks,
        "feasible": d.get("feasible"), "binding": d.get("binding"),
        "constraints": d.get("constraints"), "costs": d.get("costs"),
        "margin_front": d.get("margin_front")})


def _with_front_envelopes(td: dict | None, envelopes: dict | None, reason: str | None):
    """The margin front's rows with the certified peak |delta| bound of each pair."""
    if not td or not td.get("margin_front"):
        return td
    rows = []
    for r in td["margin_front"]:
        env = None if r.get("kp") is None else (envelopes or {}).get(
            (float(r["kp"]), float(r["kd_s"])))
        ok = env is not None and env.certified
        rows.append({**r, "certified_peak_delta_rad": env.delta_peak_rad if ok else None,
                     "certified_peak_note": "" if ok else (
                         env.reason if env is not None else
                         reason or ("no pair" if r.get("kp") is None else
                                    "not computed (outside the budget front_envelopes)"))})
    return {**td, "margin_front": rows}


#: Where each section keeps a run time: (path of the section, key). They are moved into
#: the manifest (``section_times_s``), so that everything outside it is identical between
#: two runs of the same scenario and settings.
_TIMED = ((("region", "certified"), "recheck_s"), (("region",), "timings_s"),
          (("time_varying_region",), "cpu_s"), (("time_varying_region",), "elapsed_s"),
          (("actuator_map",), "seconds"))


def pop_section_times(data: dict[str, Any]) -> dict[str, Any]:
    """Remove the run times from the sections of ``data`` (results.json) and return them.

    The region's and the actuator map's timings, the time-varying region's CPU and wall
    seconds, each gain pair's time-varying and finite-burn seconds; keyed by section
    (``gain_pairs`` by label). ``data`` is changed in place.
    """
    out: dict[str, Any] = {}
    for path, key in _TIMED:
        node = data
        for k in path:
            node = node.get(k) if isinstance(node, dict) else None
        if isinstance(node, dict) and key in node:
            out["/".join(path) + "/" + key] = node.pop(key)
    for pair in data.get("gain_pairs") or []:
        for sec in ("time_varying", "finite_burn"):
            node = pair.get(sec)
            if isinstance(node, dict) and "elapsed_s" in node:
                out[f"gain_pairs/{pair.get('label')}/{sec}/elapsed_s"] = node.pop("elapsed_s")
    return out


def design_data(design, scenario, is_paper: bool, front_envelopes: dict | None = None,
                front_reason: str | None = None) -> dict[str, Any]:
    """The design: method, feasibility, binding requirements, trade-off and notes.

    ``front_envelopes`` maps front pairs (Kp, Kd) to their certified finite-burn bounds
    (:class:`~robustyaw.design.check.EnvelopeBounds`); ``front_reason`` says why there are
    none.
    """
    trade = getattr(design, "tradeoff", None)
    t0, t1 = scenario.simulation_span
    return jsonable({
        "available": True, "reason": None,
        "notes": [n for n in design.notes if is_paper or "paper" not in n],
        "method": f"Pareto trade-off over certified gain pairs, simulated over [{t0:g}, "
                  f"{t1:g}] s from the vehicle's initial state at {t0:g} s: the smallest "
                  f"worst-case attitude-correction ratio |psi({t1:g} s)|/|psi({t0:g} s)| "
                  "among pairs meeting the scenario's requirements over the design set (box "
                  "corners grown by the worst members a global search finds, seeded by a "
                  "Monte Carlo)",
        "t_span_s": [t0, t1],
        "requirements_stated": scenario.requirements.to_dict(),
        "feasible": design.feasible,
        "binding": [] if trade is None else list(trade.binding),
        "tradeoff": _with_front_envelopes(tradeoff_data(trade, is_paper), front_envelopes,
                                          front_reason)})


def actuator_map_data(m, scenario) -> dict[str, Any]:
    """The certified (tau1, zeta) map of the recommended gains, and whether it covers the
    scenario's (tau1, zeta) rectangle."""
    import shapely

    cells = m.cells
    union = shapely.union_all(shapely.box(cells[:, 0], cells[:, 2], cells[:, 1], cells[:, 3])) \
        if cells.shape[0] else shapely.Polygon()
    (t0, t1), (z0, z1) = scenario.tau1, scenario.zeta
    box = shapely.box(t0, z0, max(t1, t0 + 1e-12), max(z1, z0 + 1e-12))
    covered = float(union.intersection(box).area / box.area) if box.area > 0 else 0.0
    report = m.verify(rigorous=True) if cells.shape[0] else None
    return jsonable({
        "available": True, "reason": None, "kp": float(m.gains[0]), "kd_s": float(m.gains[1]),
        "x": m.x, "y": m.y, "tau1_bounds_s": list(m.bounds[0]), "zeta_bounds": list(m.bounds[1]),
        "tau2_s": list(scenario.tau2), "certified_share": m.fraction,
        "undecided_share": m.undecided_share,
        "verified_rigorous": None if report is None else bool(report),
        "scenario_box_covered_share": covered,
        "cells": [[round(float(v), 9) for v in c] for c in cells],
        "unstable_cells": [[round(float(v), 9) for v in c] for c in m.unstable],
        "undecided_cells": [[round(float(v), 9) for v in c] for c in m.undecided],
        "stopped_by_budget": bool(m.details.get("stopped")), "seconds": m.details.get("time_s"),
        "loop_delay_s": None if scenario.loop_delay is None else [0.0,
                                                                   float(scenario.loop_delay[1])]})

"""Report sections on robustness: the gain region, the design, certificates, time variation.

Labels matter here: the *certified* region is a proof for the whole box; the *sampled*
region is the candidate found on finitely many members and is never called certified.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from robustyaw.report.data import Evidence, Section, Table, Unavailable, fmt
from robustyaw.report.figures import mark_gains, new_figure, render
from robustyaw.report.sections import PAPER_GAINS, Context, _module

__all__ = ["region_section", "region_figure", "design_section", "certificates_section",
           "time_varying_section", "REGION_REQUIRED"]

#: Keys that ``results["region"]`` always has (``None`` when the region did not run).
REGION_REQUIRED: dict[str, Any] = {
    "sampled": {"area": None},
    "certified": {"area": None, "polygons": None},
}


def _polygons(part) -> list[list[list[float]]]:
    return [np.asarray(p, dtype=float).tolist() for p in part.polygons]


def region_section(ctx: Context) -> Section:
    """The robust gain region: sampled candidate and certified part."""
    reg_mod = _module("region")
    res = (reg_mod.RegionResolution(n_actuator=3, n_times=5, grid=(16, 16), max_depth=2)
           if ctx.fast else reg_mod.RegionResolution())
    ctx.tolerances["region.resolution"] = res.to_dict()
    bars: dict[str, Any] = {}

    def progress(stage: str, done: int, total: int) -> None:
        if stage not in bars:
            bars[stage] = ctx.progress(f"gain region, {stage}")
        bars[stage](done / max(total, 1))

    region = reg_mod.robust_gain_region(ctx.scenario, resolution=res, progress=progress)
    for bar in bars.values():
        bar(1.0)
    ctx.store["region"] = region
    d = region.to_dict()
    s_area = float(region.sampled.area)
    c_area = float(region.certified.area)
    d["sampled"] = {**(d.get("sampled") or {}), "area": s_area}
    d["certified"] = {**(d.get("certified") or {}), "area": c_area,
                      "polygons": _polygons(region.certified)}
    ratio = c_area / s_area if s_area > 0 else None
    d["certified_fraction"] = ratio
    sec = Section("region", "Robust gain region",
                  Evidence.CERTIFIED if c_area > 0 else Evidence.NOT_CERTIFIED, results=d)
    rows = [
        ("certified region area", fmt(c_area), Evidence.CERTIFIED.label),
        ("sampled region area", fmt(s_area), Evidence.SAMPLED.label),
        ("certified / sampled", "-" if ratio is None else f"{100 * ratio:.1f} %", ""),
        ("certified region pieces", str(len(region.certified.polygons)),
         Evidence.CERTIFIED.label),
    ]
    sd, cd = d["sampled"], d["certified"]
    extra = [("sampled Kp max", sd.get("max_kp"), Evidence.SAMPLED),
             ("sampled Kd max", sd.get("max_kd"), Evidence.SAMPLED),
             ("sampled members", sd.get("n_members"), Evidence.SAMPLED),
             ("certified cells", cd.get("n_cells"), Evidence.CERTIFIED),
             ("certified min normalised margin", cd.get("min_normalised_margin"),
              Evidence.CERTIFIED),
             ("paper gains (1.33, 0.2) in the certified region",
              d.get("paper_gains_certified"), Evidence.CERTIFIED)]
    rows += [(k, fmt(v), ev.label) for k, v, ev in extra if v is not None]
    for k, v in (d.get("timings") or {}).items():
        rows.append((f"time, {k} (s)", fmt(v, 3), ""))
    shaping = []
    for w in getattr(region, "worst_members", [])[:6]:
        m = w["member"]
        shaping.append((f"t = {m['t']:.3g} s", f"{m['tau1']:.4g}", f"{m['tau2']:.4g}",
                        f"{m['zeta']:.3g}", fmt(w.get("actuator_vertex")),
                        f"{100 * w.get('boundary_share', float('nan')):.0f} %"))
    sec.paragraphs = [
        "The certified region is proven: every gain pair in it stabilises every member of the "
        "scenario (all actuator parameters in their box and every a_psidelta in its range, "
        "frozen time). The sampled region is where every sampled member is stable: a "
        "candidate, not a proof. The certified region lies inside the sampled one.",
    ]
    sec.tables = [Table("Gain region (Kp, Kd)", ("quantity", "value", "evidence"),
                        tuple(rows))]
    if shaping:
        sec.tables.append(Table(
            "Active constraints: members that shape the sampled boundary",
            ("instant", "tau1 (s)", "tau2 (s)", "zeta", "box vertex", "share of boundary"),
            tuple(shaping), Evidence.SAMPLED))
    return sec


def region_figure(ctx: Context, sec: Section) -> None:
    """Append the region plot (sampled vs certified, gain pairs marked) to ``sec``."""
    region = ctx.store.get("region")
    if region is None:
        return
    fig, ax = new_figure(8.0, 5.0)
    region.plot(ax=ax)
    drawn = " ".join(ax.get_legend_handles_labels()[1]).lower()
    mark_gains(ax, {k: v for k, v in ctx.gains.items() if k not in drawn})
    ax.legend(fontsize=8, loc="lower right")
    ax.set_xlabel("Kp")
    ax.set_ylabel("Kd")
    sec.figures.append(render(
        fig, key="region", title="Robust gain region: certified vs sampled",
        caption="Certified region (a proof for the whole box) against the sampled region "
                "(finitely many members, evidence only), with the paper's and the recommended "
                "gain pairs.", evidence=f"{Evidence.CERTIFIED.label} / {Evidence.SAMPLED.label}"))


def design_section(ctx: Context) -> Section:
    """Recommended gains inside the certified region, compared with the paper's choice."""
    region = ctx.store.get("region")
    if region is None:
        raise Unavailable("the robust gain region is not available, so no gains can be "
                          "recommended")
    design = _module("design")
    opts = ({"n_grid": 21, "n_screen": 3, "n_mc": 40} if ctx.fast
            else {"n_grid": 41, "n_screen": 5, "n_mc": 1000})
    ctx.seeds["design.monte_carlo"] = ctx.seed
    ctx.tolerances["design"] = opts
    des = design.recommend_gains(region, ctx.scenario, paper_gains=PAPER_GAINS, seed=ctx.seed,
                                 progress=ctx.progress("design Monte Carlo"), **opts)
    rec = (float(des.recommended[0]), float(des.recommended[1]))
    ctx.store["recommended"] = rec
    ctx.store["design"] = des
    sec = Section("design", "Recommended gains", Evidence.CERTIFIED, results=des.to_dict())
    rows = tuple((r["label"], fmt(r["kp"]), fmt(r["kd"]), fmt(r["certified"]),
                  fmt(r["worst_damping"], 3), fmt(r["worst_abscissa"], 3),
                  fmt(r["delta_abs_max"], 4), fmt(r["within_engine_limit"]),
                  fmt(r["fragility_radius"], 3)) for r in des.table)
    sec.paragraphs = [
        f"Recommended gains Kp = {rec[0]:.4g}, Kd = {rec[1]:.4g}. Membership of the certified "
        "region (column 'certified') is a proof of robust frozen-time stability; worst damping "
        "and worst real part are over a sample of the family, and max |delta| comes from a "
        "Monte Carlo of the time-varying model: both are sampled evidence. The fragility "
        "radius is the distance to the certified region's boundary (gain margin in the plane).",
        *des.notes,
    ]
    sec.tables = [Table("Paper gains vs recommended gains", (
        "gain pair", "Kp", "Kd", "certified (proof)", "worst damping (sampled)",
        "worst Re s (sampled)", "max |delta| rad (Monte Carlo)", "within 5 deg (sampled)",
        "fragility radius"), rows)]
    fig, ax = new_figure(8.0, 5.0)
    des.plot(ax=ax, region=region)
    sec.figures = [render(fig, key="design", title="Worst-case damping and the gain pairs",
                          caption="Contours of the worst damping ratio over the sampled family "
                                  "(sampled evidence) on the certified region (shaded).",
                          evidence=Evidence.SAMPLED.label)]
    return sec


_CHECKS = (
    ("kharitonov_check", "Kharitonov"),
    ("vertex_check", "vertices"),
    ("edge_check", "edge theorem"),
    ("valueset_check", "value set"),
    ("worst_member_search", "worst-member search"),
)


def _check_evidence(name: str, verdict: str) -> str:
    if verdict == "certified stable":
        return Evidence.CERTIFIED.value
    if verdict == "unstable member found":
        return "counter-example"
    return Evidence.SAMPLED.value if name == "worst_member_search" else "not certified"


def certificates_section(ctx: Context) -> Section:
    """Robustness checks (Kharitonov, vertex, edge, value set, worst member) per gain pair."""
    checks = _module("checks")
    sc = ctx.scenario
    pairs = {k: v for k, v in ctx.gains.items() if v is not None}
    ctx.seeds["checks.worst_member_search"] = ctx.seed
    rows, res = [], {}
    all_pairs_certified = True
    for label, (kp, kd) in pairs.items():
        out = {}
        pair_certified = False
        for name, short in _CHECKS:
            kw = {"seed": ctx.seed} if name == "worst_member_search" else {}
            r = getattr(checks, name)(kp, kd, sc.tau1, sc.tau2, sc.zeta, window=sc.t,
                                      vehicle=sc.vehicle, **kw)
            d = r.to_dict()
            out[name] = d
            pair_certified |= r.robustly_stable
            margin = r.details.get("min_normalised_margin")
            rows.append((f"{label} ({kp:.4g}, {kd:.4g})", short, r.theorem, r.verdict.value,
                         _check_evidence(name, r.verdict.value), fmt(r.assumptions_held),
                         fmt(margin, 3), fmt(r.worst_member.get("spectral_abscissa"), 4),
                         str(r.details.get("reason", "-"))))
        res[label.replace(" ", "_")] = {**out, "certified_by_some_test": pair_certified}
        all_pairs_certified &= pair_certified
    sec = Section("certificates", "Certificates for the gain pairs",
                  Evidence.CERTIFIED if all_pairs_certified else Evidence.NOT_CERTIFIED,
                  results=res)
    sec.paragraphs = [
        "Each test is applied to the whole frozen-time family of the scenario (actuator box "
        "and the exact range of a_psidelta over the burn window). Only the verdict "
        "'certified stable' is a proof; 'not certified' means the sufficient test was "
        "inconclusive (its over-bound of the correlated coefficients contains unstable "
        "polynomials that are not physical members); the worst-member search is sampled "
        "evidence. 'Worst Re s' is the largest real part over the sampled box corners.",
    ]
    if getattr(sc, "a_rel_error", 0.0):
        sec.paragraphs.append(
            f"Note: these checks use the exact range of a_psidelta over the window; the "
            f"scenario's relative error a_rel_error = {sc.a_rel_error:g} is NOT included here.")
    sec.tables = [Table("Robustness tests", (
        "gain pair", "test", "theorem", "verdict", "evidence", "assumptions held",
        "zero-exclusion margin", "worst Re s (corners)", "reason"), tuple(rows))]
    return sec


def time_varying_section(ctx: Context) -> Section:
    """The time-varying LMI guarantee (per actuator sub-box) for the gain pairs."""
    tv = _module("timevarying")
    sc = ctx.scenario
    budget = 2.0 if ctx.fast else 15.0
    ctx.tolerances["time_varying.time_budget_s"] = budget
    ctx.tolerances["time_varying.eps"] = 1e-6
    ctx.tolerances["time_varying.decay_tol"] = None if ctx.fast else 0.01
    pairs = {k: v for k, v in ctx.gains.items() if v is not None}
    sec = Section("time_varying", "Time-varying guarantee", Evidence.NOT_CERTIFIED)
    verdicts = []
    assumptions: dict[str, str] = {}
    summary_rows, box_rows, res = [], [], {}
    for label, (kp, kd) in pairs.items():
        bar = ctx.progress(f"LMI certificates, {label}")
        r = tv.time_varying_certificate(
            kp, kd, scenario=sc, vehicle=sc.vehicle, time_budget=budget, eps=1e-6,
            decay_tol=None if ctx.fast else 0.01,
            progress=lambda done, total, msg, bar=bar: bar(done / max(total, 1)))
        bar(1.0)
        res[label.replace(" ", "_")] = r.to_dict()
        verdicts.append(r.certified)
        tests: dict[str, int] = {}
        for b in r.sub_boxes:
            tests[str(b.test)] = tests.get(str(b.test), 0) + 1
        summary_rows.append((f"{label} ({kp:.4g}, {kd:.4g})", r.verdict.value,
                             f"{100 * r.certified_fraction:.1f} %", str(len(r.sub_boxes)),
                             ", ".join(f"{'none' if k == 'None' else k}: {v}"
                                       for k, v in tests.items()),
                             fmt(None if np.isnan(r.decay_rate) else r.decay_rate),
                             fmt(r.a_rate), fmt(r.budget_exhausted), f"{r.elapsed:.1f}"))
        for b in r.sub_boxes[:_MAX_BOX_ROWS]:
            c = b.certificate
            box_rows.append((label, "; ".join(_interval_text(lo, hi) for lo, hi in b.box),
                             str(b.test or "-"), fmt(b.certified), c.method, c.status.value,
                             str(c.message or "-"), fmt(None if np.isnan(b.decay) else b.decay)))
        if len(r.sub_boxes) > _MAX_BOX_ROWS:
            box_rows.append((label, f"... {len(r.sub_boxes) - _MAX_BOX_ROWS} more sub-boxes in "
                             "results.json", "", "", "", "", "", ""))
        obstructions = getattr(r, "obstructions", None) or ()
        if obstructions:
            sec.paragraphs.append(
                f"{label} ({kp:.4g}, {kd:.4g}): neither LMI test (quadratic, rate-bounded "
                "parameter-dependent) certifies the time-varying burn even for these single "
                "actuators (tau1 s, tau2 s, zeta), so subdividing the box cannot help. This is "
                "not a proof of instability (both tests are only sufficient): "
                + "; ".join("(" + ", ".join(f"{x:.4g}" for x in o) + ")" for o in obstructions))
        for k, v in (getattr(r, "assumptions", None) or {}).items():
            assumptions[k] = str(v)
        drawable = any((b.box[1][1] - b.box[1][0]) * (b.box[2][1] - b.box[2][0]) > 0
                       for b in r.sub_boxes)
        if not drawable:
            continue
        fig, ax = new_figure(6.0, 4.0)
        r.plot(ax=ax)
        sec.figures.append(render(
            fig, key=f"time_varying_{label.split()[0]}",
            title=f"Time-varying certificates, {label} ({kp:.4g}, {kd:.4g})",
            caption="Actuator sub-boxes projected on (tau2, zeta): green boxes are certified "
                    "(re-verified Lyapunov certificates), red ones are not covered (zero-width "
                    "boxes, e.g. single corners, do not show).",
            evidence=(Evidence.CERTIFIED if r.certified else Evidence.NOT_CERTIFIED).label))
    if verdicts and all(verdicts):
        sec.evidence = Evidence.CERTIFIED
    elif any(verdicts):
        good = [lab for lab, ok in zip(pairs, verdicts, strict=True) if ok]
        bad = [lab for lab, ok in zip(pairs, verdicts, strict=True) if not ok]
        sec.paragraphs.insert(0, f"Mixed result: CERTIFIED for the {', '.join(good)}; NOT "
                                 f"certified for the {', '.join(bad)} (see the table).")
    sec.results = res
    sec.paragraphs[:0] = [
        "The guarantee covers the real burn: a_psidelta varies with time inside its range "
        "(and, for the rate-bounded test, with |a'| bounded), the actuator parameters are "
        "constant but unknown. A sub-box is certified only by a Lyapunov certificate that was "
        "re-verified from its own numbers; only the certified sub-boxes are proven, and the "
        f"gain pair is certified only when all of them are. Time budget {budget:g} s per pair.",
    ]
    sec.tables = [
        Table("Time-varying guarantee per gain pair", (
            "gain pair", "verdict", "certified volume", "sub-boxes", "tests used",
            "certified decay rate (1/s)", "|a'| bound (1/s^3)", "budget exhausted",
            "time (s)"), tuple(summary_rows)),
        Table("Sub-box certificates (tau1 s; tau2 s; zeta)", (
            "gain pair", "sub-box", "test", "certified (re-verified)", "method",
            "solver status", "message", "decay (1/s)"), tuple(box_rows)),
    ]
    if assumptions:
        sec.tables.append(Table("Assumptions of the time-varying guarantee",
                                ("item", "assumption"), tuple(assumptions.items())))
    _time_varying_region(ctx, sec, pairs, res)
    return sec


def _time_varying_region(ctx: Context, sec: Section, pairs, res) -> None:
    """Ray-bisection estimate of the gain region certified for the time-varying burn."""
    centre = pairs.get("recommended gains")
    region = ctx.store.get("region")
    tv_ok = res.get("recommended_gains", {}).get("certified")
    if ctx.fast or centre is None or region is None or not tv_ok:
        sec.paragraphs.append(
            "Time-varying gain region: not computed ("
            + ("fast mode" if ctx.fast else "needs recommended gains certified for the "
               "time-varying burn as the centre of the rays") + ").")
        return
    tvr_mod = _module("timevarying_region")
    sc = ctx.scenario
    n_rays, n_bisect = 16, 4
    ctx.tolerances["time_varying_region"] = {"n_rays": n_rays, "n_bisect": n_bisect}
    bar = ctx.progress("time-varying region (LMI ray bisection)")
    tvr = tvr_mod.time_varying_region(
        scenario=sc, vehicle=sc.vehicle, centre=centre, n_rays=n_rays, n_bisect=n_bisect,
        gain_window=(sc.kp_range, sc.kd_range), frozen_region=region.certified.geometry,
        progress=lambda done, total, msg: bar(done / max(total, 1)))
    bar(1.0)
    res["time_varying_region"] = tvr.to_dict()
    sec.paragraphs.append(
        f"Time-varying gain region: from the recommended gains, {n_rays} rays in the gain "
        f"window, each bisected {n_bisect} times with the LMI test above. "
        f"{len(tvr.certified_points)} gain pairs are CERTIFIED for the time-varying burn over "
        f"the whole box (green dots, each a re-verified certificate), "
        f"{len(tvr.rejected_points)} are not (red crosses). The polygon through the farthest "
        "certified point of each ray is an ESTIMATE (it assumes the certified set is an "
        f"interval along each ray): area {tvr.estimated_area:.3g}, against "
        f"{tvr.frozen_area:.4g} for the frozen-time certified region (ratio "
        f"{tvr.area_ratio:.2f}). Frozen-time stability at every instant does not imply "
        "stability of the time-varying burn; these points have both.")
    fig, axes = new_figure(10.0, 4.0, ncols=2)
    pts = np.array(tvr.certified_points + tvr.rejected_points)
    zoom = (0.0, 1.15 * max(np.array(tvr.certified_points)[:, 0].max(), 1e-9))
    for ax, xlim in zip(axes, (sc.kp_range, zoom), strict=True):
        for poly in region.certified.polygons:
            ax.plot(poly[:, 0], poly[:, 1], color="0.3", ls="--", lw=1.0)
        tvr.plot(ax=ax)
        ax.plot([], [], color="0.3", ls="--", lw=1.0, label="frozen-time certified region")
        ax.set_xlim(*xlim)
        ax.set_ylim(sc.kd_range[0] - 0.05, sc.kd_range[1] + 0.05)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
    axes[0].set_title("whole gain window", fontsize=9)
    axes[1].set_title(f"zoom: Kp up to {zoom[1]:.3g}", fontsize=9)
    fig.suptitle(f"Time-varying burn: LMI-certified gain pairs ({len(pts)} tested) vs the "
                 "frozen-time certified region", fontsize=9)
    sec.figures.append(render(
        fig, key="time_varying_region", title="Time-varying region (ray bisection)",
        caption="Green dots: gain pairs certified for the time-varying burn (re-verified LMI "
                "certificates); red crosses: not certified; green line through the ray "
                "endpoints: estimated boundary, not a proof. Outline: frozen-time certified "
                "region.", evidence=f"{Evidence.CERTIFIED.label} (points) / estimate (polygon)"))


_MAX_BOX_ROWS = 12


def _interval_text(lo: float, hi: float) -> str:
    return f"{lo:.4g}" if lo == hi else f"{lo:.4g}-{hi:.4g}"

"""Report sections in the time domain: simulations, Monte Carlo envelope, the witness.

Simulations are evidence for the simulated cases only; the Monte Carlo envelope is
sampled evidence over the actuator box. The witness is a gain pair outside the
certified region together with a frozen member that is unstable for it (a
counter-example, checked by its roots), simulated to show the divergence.
"""

from __future__ import annotations

import numpy as np

from robustyaw.analyses.polynomials import roots
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients
from robustyaw.report.data import Evidence, Section, Table, fmt
from robustyaw.report.figures import render
from robustyaw.report.sections import PAPER_ACTUATOR, PAPER_GAINS, Context, _module

__all__ = ["simulation_section", "monte_carlo_section", "witness_section", "find_witness"]

def _figure(width: float, height: float):
    """A pyplot-free Figure (safe in worker threads and without a display)."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height))


#: Published engine-angle range of the paper's simulation (section 6, Fig. 16), rad.
PUBLISHED_DELTA_RANGE = (-0.015, 0.081)


def _gain_label(label: str, g: tuple[float, float]) -> str:
    return f"{label} (Kp = {g[0]:.4g}, Kd = {g[1]:.4g})"


def simulation_section(ctx: Context) -> Section:
    """Time-varying simulation (eq. 20) of the paper's case and of the recommended gains."""
    sim = _module("sim")
    vehicle = ctx.scenario.vehicle
    t1, t2, z = PAPER_ACTUATOR
    runs = {"paper gains": PAPER_GAINS}
    if ctx.store.get("recommended") is not None:
        runs["recommended gains"] = ctx.store["recommended"]
    sec = Section("simulation", "Time-varying simulation", Evidence.SIMULATION)
    rows, res = [], {}
    for label, (kp, kd) in runs.items():
        r = sim.simulate(kp, kd, t1, t2, z, vehicle=vehicle)
        d = r.to_dict()
        res[label.replace(" ", "_")] = d
        pub = PUBLISHED_DELTA_RANGE if label == "paper gains" else (None, None)
        rows.append((_gain_label(label, (kp, kd)), fmt(r.delta_min), fmt(pub[0]),
                     fmt(r.delta_max), fmt(pub[1]), fmt(d["psi_final"], 3),
                     fmt(d["within_limit"])))
        sec.figures.append(render(
            r.plot(_figure(9.0, 6.5)), key=f"simulation_{label.split()[0]}",
            title=f"Simulation, {_gain_label(label, (kp, kd))}",
            caption=f"Time-varying model (eq. 20) with disturbances, tau1 = {t1} s, "
                    f"tau2 = {t2} s, zeta = {z}. Simulation of this one case, not a proof.",
            evidence=Evidence.SIMULATION.label))
    sec.results = res
    sec.paragraphs = [
        f"Paper's case (section 6): tau1 = {t1} s, tau2 = {t2} s, zeta = {z}, initial yaw "
        "0.044 rad and 0.044 rad/s, disturbances F_z(t), M_z(t), t from 0 to 0.7 s. The paper "
        f"publishes delta in [{PUBLISHED_DELTA_RANGE[0]}, {PUBLISHED_DELTA_RANGE[1]}] rad.",
    ]
    sec.tables = [Table("Engine deflection delta (rad) in the simulations",
                        ("gains", "delta min", "published min", "delta max", "published max",
                         "psi(0.7 s) (rad)", "within 5 deg"), tuple(rows),
                        Evidence.SIMULATION)]
    return sec


def monte_carlo_section(ctx: Context) -> Section:
    """Monte Carlo of the time-varying model over the actuator box (sampled evidence)."""
    mcm = _module("montecarlo")
    n = 40 if ctx.fast else 1000
    ctx.seeds["monte_carlo"] = ctx.seed
    runs = {"paper gains": PAPER_GAINS}
    if ctx.store.get("recommended") is not None:
        runs = {"recommended gains": ctx.store["recommended"], **runs}
    sec = Section("monte_carlo", "Monte Carlo over the actuator box", Evidence.SAMPLED)
    rows, res = [], {}
    design = ctx.store.get("design")
    reuse = getattr(design, "monte_carlo_runs", {}) or {}
    for label, (kp, kd) in runs.items():
        mc = reuse.get((float(kp), float(kd)))
        if mc is None or len(mc.samples) != n or mc.seed != ctx.seed:
            mc = mcm.monte_carlo(kp, kd, ctx.scenario, n=n, seed=ctx.seed,
                                 progress=ctx.progress(f"Monte Carlo, {label}"))
        d = mc.to_dict()
        res[label.replace(" ", "_")] = d
        rows.append((_gain_label(label, (kp, kd)), str(d["n_runs"]), fmt(mc.delta_abs_max),
                     fmt(mc.delta_limit), f"{100 * mc.fraction_within_limit:.1f}",
                     ", ".join(f"{k} = {v:.4g}" for k, v in mc.worst_params.items())))
        sec.figures.append(render(
            mc.plot(_figure(10.0, 3.6)), key=f"monte_carlo_{label.split()[0]}",
            title=f"Monte Carlo envelope, {_gain_label(label, (kp, kd))}",
            caption=f"Pointwise envelope of {d['n_runs']} time-varying runs (box corners plus "
                    f"uniform draws, seed {ctx.seed}). Sampled evidence, not a proof.",
            evidence=Evidence.SAMPLED.label))
    first = next(iter(runs))
    head = res[first.replace(" ", "_")]
    sec.results = {"delta_abs_max": head["delta_abs_max"], "gains": first,
                   "kp": head["kp"], "kd": head["kd"], "n_runs": head["n_runs"],
                   "seed": ctx.seed, "runs": res}
    sec.paragraphs = [
        f"{n} runs per gain pair (the 8 box corners and uniform draws, seed {ctx.seed}) of the "
        "time-varying model with disturbances. The largest |delta| over the runs is sampled "
        "evidence about the engine limit, not a bound: an untried actuator could deflect more.",
    ]
    sec.tables = [Table("Monte Carlo, engine deflection", (
        "gains", "runs", "max |delta| (rad)", "limit (rad)", "% runs within limit",
        "worst actuator"), tuple(rows), Evidence.SAMPLED)]
    return sec


def find_witness(scenario, kp_grid: np.ndarray, kd_grid: np.ndarray, *,
                 reference: tuple[float, float], min_abscissa: float = 1.0,
                 n_times: int = 9) -> dict | None:
    """Nearest gain pair to ``reference`` with a frozen member of spectral abscissa >= bound.

    Members: the actuator box corners and a 3-point grid, at ``n_times`` instants of the
    burn window. Gains on the window's lower edges are skipped (for the paper's window,
    Kp = 0 puts a root at s = 0 and Kd = 0 removes the rate feedback: trivial
    witnesses). Returns the gains, the member (t, tau1, tau2, zeta, a) and its roots, or
    ``None`` when every grid gain is stable for every member examined.

    Examples
    --------
    >>> from robustyaw.model.scenario import Scenario
    >>> w = find_witness(Scenario.paper(), np.linspace(0, 70, 15), np.linspace(0, 3, 7),
    ...                  reference=(1.33, 0.2))
    >>> w["abscissa"] >= 1.0
    True
    """
    params = np.unique(np.vstack([
        actuator_samples(*scenario.actuator_box, kind="vertices"),
        actuator_samples(*scenario.actuator_box, kind="grid", n=3)]), axis=0)
    times = np.linspace(scenario.t[0], scenario.t[1], n_times)
    a = np.asarray(scenario.vehicle.a_psidelta(times), dtype=float)
    p0, p1, p2 = characteristic_coefficients(params[None, :, 0], params[None, :, 1],
                                             params[None, :, 2], a[:, None])
    KP, KD = (x.ravel() for x in np.meshgrid(kp_grid, kd_grid, indexing="ij"))
    polys = p0 + KP[:, None, None, None] * p1 + KD[:, None, None, None] * p2
    absc = roots(polys).real.max(axis=-1)  # (n_gain, n_t, n_p)
    worst = absc.reshape(len(KP), -1).max(axis=1)
    # the window's lower edges (Kp = 0 or Kd = 0 for the paper) are trivially unstable
    # (a root at s = 0, or no rate feedback): look for a witness inside the window
    interior = (KP > kp_grid.min()) & (KD > kd_grid.min())
    cand = np.flatnonzero((worst >= min_abscissa) & interior)
    if cand.size == 0:
        return None
    span = np.array([np.ptp(kp_grid) or 1.0, np.ptp(kd_grid) or 1.0])
    dist = np.hypot((KP[cand] - reference[0]) / span[0], (KD[cand] - reference[1]) / span[1])
    g = int(cand[np.argmin(dist)])
    i_t, i_p = np.unravel_index(int(np.argmax(absc[g])), absc[g].shape)
    r = roots(polys[g, i_t, i_p])
    return {"kp": float(KP[g]), "kd": float(KD[g]), "t": float(times[i_t]),
            "tau1": float(params[i_p, 0]), "tau2": float(params[i_p, 1]),
            "zeta": float(params[i_p, 2]), "a_psidelta": float(a[i_t]),
            "abscissa": float(r.real.max()), "roots": np.sort_complex(r)}


#: Thresholds (1/s) tried in turn for the witness's largest real part.
_WITNESS_ABSCISSAE = (1.0, 0.3, 1e-3)


def witness_section(ctx: Context) -> Section:
    """A gain pair outside the certified region and the divergence of its unstable member."""
    sim = _module("sim")
    sc = ctx.scenario
    n = 21 if ctx.fast else 41
    ref = ctx.store.get("recommended") or PAPER_GAINS
    w = None
    for bound in _WITNESS_ABSCISSAE:  # prefer a clearly divergent member
        w = find_witness(sc, np.linspace(*sc.kp_range, n), np.linspace(*sc.kd_range, n),
                         reference=ref, min_abscissa=bound)
        if w is not None:
            break
    sec = Section("witness", "Witness: a destabilising member outside the region",
                  Evidence.MEMBER)
    if w is None:
        sec.mark_unavailable(
            f"no gain pair of the {n} x {n} window grid (lower edges excluded) has an examined "
            f"member with a root of real part >= {_WITNESS_ABSCISSAE[-1]:g} 1/s")
        return sec
    region = ctx.store.get("region")
    inside = None if region is None else bool(region.certified.contains(w["kp"], w["kd"]))
    t_final = float(min(20.0, max(0.7, 4.0 / w["abscissa"])))  # about e^4 growth
    r = sim.simulate(w["kp"], w["kd"], w["tau1"], w["tau2"], w["zeta"], vehicle=sc.vehicle,
                     freeze_at=w["t"], t_final=t_final, disturbances=False)
    psi = np.abs(r.x[2])
    growth = float(psi[-1] / max(psi[0], 1e-300))
    sec.results = {**w, "inside_certified_region": inside, "simulation": r.to_dict(),
                   "t_final": t_final, "psi_growth": growth}
    rows = [("gains", f"Kp = {w['kp']:.4g}, Kd = {w['kd']:.4g}"),
            ("inside the certified region", "-" if inside is None else fmt(inside)),
            ("destabilising member", f"t = {w['t']:.3g} s (a_psidelta = {w['a_psidelta']:.4g}),"
                                     f" tau1 = {w['tau1']:.4g} s, tau2 = {w['tau2']:.4g} s, "
                                     f"zeta = {w['zeta']:.3g}"),
            ("largest real part of its roots", f"{w['abscissa']:.4g} 1/s"),
            ("roots", "; ".join(fmt(z, 4) for z in w["roots"])),
            (f"|psi| growth over {t_final:.2g} s", f"x {growth:.3g}")]
    sec.paragraphs = [
        "A counter-example, checked by its roots: the gain pair below lies outside the "
        "certified region, and a member of the frozen family (box corner or grid point at one "
        "instant) has a root with positive real part, so this gain pair is NOT robustly "
        "stable. It is simulated with the coefficients frozen at that instant (LTI, no "
        "disturbances) from the paper's initial yaw state. Choice: among the gain pairs of a "
        f"{n} x {n} grid of the window (its lower edges excluded), the one nearest to the "
        f"{'recommended' if ctx.store.get('recommended') else 'paper'} gains whose worst "
        "examined member has a root with real part >= 1 1/s (so the divergence is visible; "
        "0.3 and then 0.001 1/s when no grid pair reaches it).",
    ]
    if inside:
        sec.paragraphs.append("CONTRADICTION: the witness lies inside the certified region; "
                              "the certification must be investigated.")
    sec.tables = [Table("Witness", ("item", "value"), tuple(rows), Evidence.MEMBER)]
    fig = r.plot(_figure(9.0, 6.5))
    fig.suptitle(f"Frozen-time simulation (coefficients frozen at t = {w['t']:.3g} s, no "
                 f"disturbances), Kp={w['kp']:.4g}, Kd={w['kd']:.4g}, tau1={w['tau1']:.3g} s, "
                 f"tau2={w['tau2']:.3g} s, zeta={w['zeta']:.3g}", fontsize=9)
    sec.figures = [render(
        fig, key="witness_simulation",
        title=f"Witness: divergent frozen member, Kp = {w['kp']:.4g}, Kd = {w['kd']:.4g}",
        caption="Frozen-time simulation of the destabilising member (coefficients at "
                f"t = {w['t']:.3g} s). A counter-example for this gain pair.",
        evidence=Evidence.MEMBER.label)]
    return sec

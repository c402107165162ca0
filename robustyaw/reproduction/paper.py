"""Reproduction of the source paper's results (figures and numbers), with the published values.

``reproduce(out_dir)`` writes the figures (PNG and SVG) and ``paper.json``; every number
stands beside the paper's published value where the paper gives one.

References
----------
Source paper: section 3 (roots after eq. 9, Figs. 7-8), section 4 (eq. 15 and the check
value a_psidelta(0.3) = -1.048), section 5 (Figs. 12-14, eq. 19), section 6 (eq. 20,
Figs. 15-16); docs/model.md restates them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from robustyaw.analyses.dpartition import stability_region
from robustyaw.family.frozen import actuator_coefficients, characteristic_coefficients
from robustyaw.model.actuator import PUBLISHED_ROOTS, DetailedSteeringMachine
from robustyaw.model.published import PAPER_ACTUATOR, PAPER_GAINS
from robustyaw.model.vehicle import Vehicle
from robustyaw.sim.integrate import simulate

__all__ = ["PAPER_GAINS", "PAPER_ACTUATOR", "member_region", "reproduce", "FIG12_TAUS",
           "PAPER_SIM_SPAN", "PAPER_SIM_NOTE"]

#: The paper's simulation span (section 6, Figs. 15-16): 0 to 0.7 s from t = 0. Its
#: coefficients were fitted on [0.3, 0.7] s, so t < 0.3 s extrapolates the fit; the
#: package's own analyses run on the scenario's burn window instead.
PAPER_SIM_SPAN: tuple[float, float] = (0.0, 0.7)
PAPER_SIM_NOTE = ("the paper's set-up: 0 to 0.7 s from t = 0; the coefficients were fitted on "
                  "[0.3, 0.7] s, so t < 0.3 s extrapolates the fit")

#: Section 5: "variation of tau1 [or tau2] inside the interval [0.1, 0.15]" with the
#: other fixed at 0.01 s, zeta = 0.3, drawn at t = 0.3 s (the instant the text uses).
FIG12_TAUS = (0.10, 0.11, 0.12, 0.13, 0.14, 0.15)
FIG12_T = 0.3
FIG12_ZETA = 0.3

FIG12_13_NOTE = (
    "Both trends reproduce, with tau1 and tau2 swapped against the text: varying tau1 in "
    "[0.10, 0.15] s (tau2 = 0.01 s) shrinks the area by about 25 % and shifts it towards "
    "larger Kd; varying tau2 the same way (tau1 = 0.01 s) shrinks it by about 70 %. The text "
    "says the tau2 areas 'decrease less ... but are a little dislocated'; the scan's legends "
    "(T2 = 0.09 ... 0.15 on Fig. 12, T1 = 0.09 ... 0.15 on Fig. 13) suggest the text swaps the "
    "two constants, and under that reading both statements match ours.")

PUBLISHED = {
    "a_psidelta_at_0_3": -1.048,
    "area_t0_6": {"kp_max": 340.0, "kd_max": 22.0, "note": "read off Fig. 14 (axes to 340, 22)"},
    "paper_gains_stable_t0_6": True,
    "simulation": {"delta_min": -0.015, "delta_max": 0.081, "psi_final": 0.0,
                   "psi_rate_final": 0.0,
                   "note": "Figs. 15-16: psi and psi' tend toward zero; delta in [-0.015, 0.081]"},
}


def _pairs(z) -> list[list[float]]:
    z = np.sort_complex(np.asarray(z, dtype=complex))
    return [[float(r.real), float(r.imag)] for r in z]


def gain_window(tau1: float, tau2: float, zeta: float, a: float, margin: float = 1.15):
    """A gain window that contains the whole stable area of one member.

    On s = jw the complex-root boundary of ``p = s^2 D(s) - a (Kp + Kd s)`` is
    ``Kp(w) = w^2 (1 - q4 w^2)/b``, ``Kd(w) = w^2 (q3 - q5 w^2)/b`` (b = -a), whose
    maxima are ``1/(4 q4 b)`` and ``q3^2/(4 q5 b)``.
    """
    b = -a
    q5, q4, q3 = (float(x) for x in actuator_coefficients(tau1, tau2, zeta))
    return ((0.0, margin / (4 * q4 * b)), (0.0, margin * q3**2 / (4 * q5 * b)))


def member_region(tau1: float, tau2: float, zeta: float, t: float, vehicle: Vehicle | None = None,
                  bounds=None, **kwargs):
    """D-partition stability area of one frozen member in the (Kp, Kd) plane."""
    vehicle = vehicle or Vehicle.paper()
    a = vehicle.a_psidelta(t)
    p0, p1, p2 = characteristic_coefficients(tau1, tau2, zeta, a)
    if bounds is None:
        bounds = gain_window(tau1, tau2, zeta, a)
    return stability_region(p0, p1, p2, bounds, **kwargs)


def _fig_steering_machine(sm: DetailedSteeringMachine):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    titles = ("open loop (Fig. 7)", "closed loop (Fig. 8)")
    for ax, closed, title in zip(axes, (False, True), titles, strict=True):
        resp = sm.step_response(closed_loop=closed, t_final=0.6)
        ax.plot(resp.time, np.squeeze(resp.outputs) * 1e3)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"Detailed steering machine, {title}, U = {sm.U:g} V step", fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _fig_areas(vehicle: Vehicle, vary: str):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    members = [(tau, 0.01) if vary == "tau1" else (0.01, tau) for tau in FIG12_TAUS]
    a = vehicle.a_psidelta(FIG12_T)
    wins = [gain_window(t1, t2, FIG12_ZETA, a) for t1, t2 in members]
    bounds = ((0.0, max(w[0][1] for w in wins)), (0.0, max(w[1][1] for w in wins)))
    areas = []
    for i, ((t1, t2), tau) in enumerate(zip(members, FIG12_TAUS, strict=True)):
        reg = member_region(t1, t2, FIG12_ZETA, FIG12_T, vehicle, bounds=bounds)
        areas.append(reg.area)
        for j, poly in enumerate(reg.polygons):
            ax.plot(poly[:, 0], poly[:, 1], color=plt.cm.viridis(i / len(FIG12_TAUS)),
                    label=f"{vary} = {tau:.2f} s" if j == 0 else None)
    fixed = "tau2" if vary == "tau1" else "tau1"
    ax.set_title(f"Stability areas at t = {FIG12_T} s, {fixed} = 0.01 s, zeta = {FIG12_ZETA} "
                 f"({'Fig. 12' if vary == 'tau1' else 'Fig. 13'})", fontsize=9)
    ax.set_xlabel("Kp")
    ax.set_ylabel("Kd")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig, areas


def reproduce(out_dir: str | Path | None = None, *, figures: bool = True) -> dict[str, Any]:
    """Reproduce the paper's numbers (and figures) and return the ``paper.json`` content.

    Parameters
    ----------
    out_dir : path, optional
        Where to write ``paper.json`` and the figures (PNG and SVG). Nothing is written
        when omitted.
    figures : bool
        Also draw the figures (requires ``out_dir``).
    """
    vehicle = Vehicle.paper()
    sm = DetailedSteeringMachine()
    t1, t2, z = PAPER_ACTUATOR
    kp, kd = PAPER_GAINS
    reg14 = member_region(t1, t2, z, 0.6, vehicle, bounds=((0.0, 400.0), (0.0, 25.0)))
    sim = simulate(kp, kd, t1, t2, z, vehicle=vehicle, t0=PAPER_SIM_SPAN[0],
                   t_final=PAPER_SIM_SPAN[1])
    out: dict[str, Any] = {
        "sm_open_loop_roots": _pairs(sm.open_loop_roots()),
        "sm_open_loop_roots_published": _pairs(PUBLISHED_ROOTS["open_loop"]),
        "sm_closed_loop_roots": _pairs(sm.closed_loop_roots()),
        "sm_closed_loop_roots_published": _pairs(PUBLISHED_ROOTS["closed_loop"]),
        "sm_closed_loop_note": (
            "closed loop in normalised form N(s) + L = 0 with L = -k1 ks K2 K4 = -1e-3 "
            "(k4 = 1e7 and the scan's positive-feedback sign, both inferred): the real split "
            "of the double root matches the paper to 0.03 %, the piston pair differs by "
            "0.03 % of its magnitude; see DetailedSteeringMachine's docstring"),
        "a_psidelta_at_0_3": vehicle.a_psidelta(0.3),
        "a_psidelta_at_0_3_published": PUBLISHED["a_psidelta_at_0_3"],
        "a_psidelta_range_0_3_0_7": list(vehicle.coefficient_range("a_psidelta", (0.3, 0.7))),
        "area_t0_6": {"kp_max": reg14.max_k1, "kd_max": reg14.max_k2, "area": reg14.area,
                      "window": [[0.0, 400.0], [0.0, 25.0]],
                      "member": {"t": 0.6, "tau1": t1, "tau2": t2, "zeta": z}},
        "area_t0_6_published": PUBLISHED["area_t0_6"],
        "paper_gains": list(PAPER_GAINS),
        "paper_gains_stable_t0_6": bool(reg14.contains(kp, kd)),
        "paper_gains_stable_t0_6_published": PUBLISHED["paper_gains_stable_t0_6"],
        "simulation": {k: v for k, v in sim.to_dict().items() if k != "params"},
        "simulation_published": PUBLISHED["simulation"],
        "reduced_model_error": [sm.approximation_error(bw) for bw in (1.0, 10.0, 30.0, 100.0)],
    }
    if out_dir is None:
        return out
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if figures:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        figs = {"fig07_08_steering_machine": _fig_steering_machine(sm)}
        f12, a12 = _fig_areas(vehicle, "tau1")
        f13, a13 = _fig_areas(vehicle, "tau2")
        figs["fig12_areas_tau1"] = f12
        figs["fig13_areas_tau2"] = f13
        out["fig12_areas"] = dict(zip([f"{x:.2f}" for x in FIG12_TAUS], a12, strict=True))
        out["fig13_areas"] = dict(zip([f"{x:.2f}" for x in FIG12_TAUS], a13, strict=True))
        out["fig12_13_note"] = FIG12_13_NOTE
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        reg14.plot(ax=ax, labels=("Kp", "Kd"))
        ax.plot([kp], [kd], "r*", ms=12, label="paper gains (1.33, 0.2)")
        ax.set_title("Stability area at t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4 "
                     "(Fig. 14)", fontsize=9)
        ax.legend(fontsize=7)
        figs["fig14_area_t0_6"] = fig
        figs["fig15_16_simulation"] = sim.plot()
        for name, f in figs.items():
            f.savefig(out_dir / f"{name}.png", dpi=120)
            f.savefig(out_dir / f"{name}.svg")
            plt.close(f)
        out["figures"] = sorted(f"{n}.{ext}" for n in figs for ext in ("png", "svg"))
    (out_dir / "paper.json").write_text(json.dumps(out, indent=2))
    return out

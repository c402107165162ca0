"""The control engineer's figures: Bode and Nyquist of the worst members with their margins
marked, the margins over the box, and the time-domain envelopes with their limits.

Drawn from result objects' own arrays and methods (``BoxMargins`` members, margins and
``loop``, a Monte Carlo envelope, a simulation); the loop is broken at the actuator
input. Legends sit outside the axes, so they never cover data. Everything here is
sampled evidence or simulation, as labelled by the sections that show them.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from robustyaw.report.data import gain_text

__all__ = ["loop_figure", "margins_box_figure", "envelope_figure", "simulation_figure"]

#: Rows of a simulation's state array ``x`` (z, z', psi, psi', delta, delta', delta'').
_STATE_ROWS = {"psi": 2, "psi_rate": 3, "delta": 4, "delta_rate": 5}

_WORST = (("pm", "worst phase margin", "C3"), ("gm_upper", "worst gain margin", "C0"),
          ("disk_alpha", "worst disk margin", "C2"))


def _member_text(m: dict) -> str:
    return (f"tau1 = {m['tau1']:.3g} s, tau2 = {m['tau2']:.3g} s, zeta = {m['zeta']:.3g}, "
            f"t = {m['t']:.3g} s")


def _outside_legend(fig: Figure, axes, ncols: int = 1) -> None:
    seen: dict[str, object] = {}
    for ax in np.atleast_1d(axes):
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(lab, h)
    if seen:
        fig.legend(list(seen.values()), list(seen), loc="outside lower center", ncols=ncols,
                   frameon=False, fontsize=8.5)


def loop_figure(bm) -> Figure:
    """Bode magnitude and phase and the Nyquist plot of the worst members of ``bm``.

    The members with the worst phase, gain and disk margins (of the sampled members of the
    box); the phase margin is marked at its gain crossover, the gain margin at its phase
    crossover, the disk of the worst disk margin around -1 on the Nyquist plot.
    """
    fig = Figure(figsize=(7.4, 6.4), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=(1.25, 1))
    mag, ph, nyq = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0]), \
        fig.add_subplot(gs[:, 1])
    w = np.logspace(np.log10(max(bm.omega[0], 1e-2)), np.log10(bm.omega[-1]), 800)
    done = set()
    for key, label, colour in _WORST:
        value, m = bm.worst(key)
        who = (m["tau1"], m["tau2"], m["zeta"], m["t"])
        if who in done:
            continue
        done.add(who)
        L = bm.loop(bm.worst_index(key), w)
        phase = np.degrees(np.unwrap(np.angle(L)))
        phase -= 360.0 * np.round((phase[0] + 180.0) / 360.0)  # start near -180 deg
        name = f"{label} member: {_member_text(m)}"
        mag.semilogx(w, 20 * np.log10(np.abs(L)), color=colour, lw=1.4, label=name)
        ph.semilogx(w, phase, color=colour, lw=1.4)
        nyq.plot(L.real, L.imag, color=colour, lw=1.4)
    # margins of the worst phase- and gain-margin members, marked where they are read
    pm, mp = bm.worst("pm")
    i = int(np.argmin(bm.values["pm"]))
    wgc = float(bm.values["wgc"][i])
    if np.isfinite(pm) and wgc > 0:
        ph.annotate("", xy=(wgc, -180.0 + pm), xytext=(wgc, -180.0),
                    arrowprops={"arrowstyle": "<->", "color": "C3", "lw": 1.4})
        ph.text(wgc * 1.15, -180.0 + pm / 2, f"PM {pm:.1f} deg", color="C3", fontsize=8.5,
                va="center")
        mag.axvline(wgc, color="C3", ls=":", lw=1.0)
    gm, _ = bm.worst("gm_upper")
    if np.isfinite(gm) and gm > 0:
        mag.axhline(-20 * np.log10(gm), color="C0", ls=":", lw=1.0,
                    label=f"1 / worst gain margin: {20 * np.log10(gm):.1f} dB below 0 dB")
    mag.axhline(0.0, color="k", lw=0.8)
    ph.axhline(-180.0, color="k", lw=0.8)
    alpha, _ = bm.worst("disk_alpha")
    th = np.linspace(0, 2 * np.pi, 200)
    if np.isfinite(alpha) and 0 < alpha < 2:  # balanced disk: -1 +- alpha-dependent circle
        lo, hi = (2 - alpha) / (2 + alpha), (2 + alpha) / (2 - alpha)
        c, r = -0.5 * (1 / lo + 1 / hi), 0.5 * (1 / lo - 1 / hi)
        nyq.fill(c + r * np.cos(th), r * np.sin(th), color="C2", alpha=0.15,
                 label=f"disk of the worst disk margin {alpha:.3f} (excluded region)")
    nyq.plot([-1], [0], "k+", ms=12, mew=1.5)
    nyq.plot(np.cos(th), np.sin(th), "k:", lw=0.8, label="unit circle")
    nyq.set_xlim(-2.5, 1.0)
    nyq.set_ylim(-2.5, 2.5)
    nyq.set_aspect("equal", adjustable="box")
    nyq.set_xlabel("Re L(jw)")
    nyq.set_ylabel("Im L(jw)")
    nyq.set_title("Nyquist near -1", fontsize=10)
    mag.set_ylabel("|L(jw)| (dB)")
    mag.set_ylim(-60, 60)
    ph.set_ylabel("arg L(jw) (deg)")
    ph.set_xlabel("w (rad/s)")
    ph.set_ylim(-360, 0)
    late = f", command {bm.loop_delay:g} s late" if getattr(bm, "loop_delay", 0.0) else ""
    mag.set_title(f"Kp = {gain_text(bm.kp)}, Kd = {gain_text(bm.kd)} s: loop at the actuator "
                  f"input{late}", fontsize=10)
    for ax in (mag, ph, nyq):
        ax.grid(alpha=0.3, which="both")
    _outside_legend(fig, [mag, ph, nyq])
    return fig


def margins_box_figure(bm, min_pm_deg: float | None = None) -> Figure:
    """Phase margin and disk margin of every sampled member, against tau1 and zeta."""
    fig = Figure(figsize=(7.4, 3.9), layout="constrained")
    a1, a2 = fig.subplots(1, 2, sharey=False)
    m = bm.members
    ok = bm.stable
    t = m[:, 3]
    sc = a1.scatter(m[ok, 0] * 1e3, bm.values["pm"][ok], c=t[ok], cmap="viridis", s=14)
    a1.set_xlabel("tau1 (ms)")
    a1.set_ylabel("phase margin (deg)")
    a2.scatter(m[ok, 2], bm.values["disk_alpha"][ok], c=t[ok], cmap="viridis", s=14)
    a2.set_xlabel("zeta (-)")
    a2.set_ylabel("disk margin alpha (-)")
    for ax, key in ((a1, "pm"), (a2, "disk_alpha")):
        v, mem = bm.worst(key)
        x = mem["tau1"] * 1e3 if ax is a1 else mem["zeta"]
        ax.plot([x], [v], "o", ms=10, mfc="none", mec="C3", mew=1.8,
                label="worst member (circled)")
        ax.grid(alpha=0.3)
    if min_pm_deg is not None:
        a1.axhline(min_pm_deg, color="#b03a2e", ls="--", lw=1.2,
                   label=f"required phase margin {min_pm_deg:g} deg")
    cb = fig.colorbar(sc, ax=[a1, a2], label="t of the member (s)")
    cb.solids.set_rasterized(False)  # vector in the PDF (matplotlib rasterises long bars)
    fig.suptitle(f"Margins over {len(m)} sampled members of the box\nKp = {gain_text(bm.kp)}, "
                 f"Kd = {gain_text(bm.kd)} s"
                 + (f", loop delay {bm.loop_delay:g} s" if getattr(bm, "loop_delay", 0.0) else "")
                 + f" ({int((~ok).sum())} unstable members left out)",
                 fontsize=10)
    _outside_legend(fig, [a1, a2], ncols=2)
    return fig


def envelope_figure(mc, limit: float, rate_limit: float | None = None,
                    title: str = "") -> Figure:
    """Envelopes of psi, delta and delta' of a Monte Carlo, with the limits drawn."""
    fig = Figure(figsize=(7.4, 3.6), layout="constrained")
    axes = fig.subplots(1, 3)
    n = len(mc.samples)
    specs = ((2, "psi (rad)", None), (4, "delta (rad)", limit), (5, "delta' (rad/s)",
                                                                   rate_limit))
    for ax, (i, label, lim) in zip(axes, specs, strict=True):
        ax.fill_between(mc.t, mc.lower[i], mc.upper[i], color="C0", alpha=0.35, lw=0,
                        label=f"envelope of {n} runs")
        ax.plot(mc.t, mc.upper[i], color="C0", lw=0.8)
        ax.plot(mc.t, mc.lower[i], color="C0", lw=0.8)
        if lim is not None:
            for s in (1, -1):
                ax.axhline(s * lim, color="#b03a2e", ls="--", lw=1.1,
                           label=(f"deflection limit +-{np.degrees(lim):.3g} deg" if i == 4
                                  else f"rate limit +-{np.degrees(lim):.3g} deg/s")
                           if s == 1 else None)
            lo, hi = min(mc.lower[i].min(), -lim), max(mc.upper[i].max(), lim)
            pad = 0.08 * (hi - lo)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    peak = float(np.max(np.abs(np.stack([mc.lower[5], mc.upper[5]]))))
    axes[2].set_title(f"peak |delta'| {np.degrees(peak):.3g} deg/s", fontsize=9)
    axes[1].set_title(f"peak |delta| {np.degrees(mc.delta_abs_max):.3g} deg", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    _outside_legend(fig, axes, ncols=3)
    return fig


def simulation_figure(sim, limit: float, title: str = "") -> Figure:
    """One simulation: psi, psi', delta and delta' against time, the deflection limit drawn."""
    fig = Figure(figsize=(7.4, 4.8), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    for ax, (name, label) in zip(axes, (("psi", "psi (rad)"), ("psi_rate", "psi' (rad/s)"),
                                        ("delta", "delta (rad)"),
                                        ("delta_rate", "delta' (rad/s)")), strict=True):
        x = sim.x[_STATE_ROWS[name]]
        ax.plot(sim.t, x, lw=1.5, color="C0", label="simulated")
        if name == "delta":
            for s in (1, -1):
                ax.axhline(s * limit, color="#b03a2e", ls="--", lw=1.1,
                           label=f"deflection limit +-{np.degrees(limit):.3g} deg"
                           if s == 1 else None)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    _outside_legend(fig, axes, ncols=2)
    return fig

"""Figures of the report: matplotlib figures rendered once to PNG and to vector PDF.

Every figure is a :class:`FigureAsset` (key, title, caption, evidence label, PNG bytes
and a one-page vector PDF of the same drawing). The HTML report embeds the PNG as a
base64 data URI; the PDF report places the vector PDF page, so both show the same
picture and the PDF's figures stay sharp at any zoom. Figures are drawn from the
``results.json`` data (polygons, points) or from a result object's arrays; fonts are at
least 8 pt at the size the figure is shown.

Examples
--------
>>> fig, ax = new_figure(2, 1)
>>> _ = ax.plot([0, 1], [0, 1])
>>> a = render(fig, key="k", title="t", caption="c", evidence="model", dpi=50)
>>> a.png[:8] == b"\\x89PNG\\r\\n\\x1a\\n", a.size_px(), a.pdf[:5], a.size_in()
(True, (100, 50), b'%PDF-', (2.0, 1.0))
"""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from robustyaw.report.data import gain_text

__all__ = ["FigureAsset", "new_figure", "render", "roots_figure",
           "stability_areas_figure", "witness_figure", "tv_region_figure", "damping_figure",
           "pareto_figure", "DPI",
           "MIN_FONT_PT", "pdf_scale", "PDF_BOX_IN"]

#: Raster resolution of embedded figures (dots per inch).
DPI = 110
#: Smallest font size used in any figure (points, at the size the figure is shown).
MIN_FONT_PT = 8.0

_RC = {"font.size": 10.0, "axes.titlesize": 10.5, "axes.labelsize": 10.0,
       "xtick.labelsize": 9.0, "ytick.labelsize": 9.0, "legend.fontsize": 8.5}

_COLOURS = {"certified": "#2e8b3e", "sampled": "#d9822b", "time_varying": "#6a3d9a",
            "recommended": "#1f4fd1", "paper": "#c0392b"}


@dataclass(frozen=True)
class FigureAsset:
    """One rendered figure: ``key`` (placement), ``title``, ``caption``, ``evidence``
    label of its content, and the ``png`` bytes."""

    key: str
    title: str
    caption: str
    evidence: str
    png: bytes
    pdf: bytes = b""

    def size_in(self) -> tuple[float, float]:
        """(width, height) of the drawing in inches (the PNG's pixels over its resolution)."""
        w, h = self.size_px()
        return round(w / self.dpi(), 3), round(h / self.dpi(), 3)

    def dpi(self) -> float:
        """Resolution of the PNG (dots per inch, from its pHYs chunk; ``DPI`` without)."""
        i = self.png.find(b"pHYs")
        if i < 0:
            return float(DPI)
        ppm = int.from_bytes(self.png[i + 4:i + 8], "big")
        return ppm * 0.0254 if ppm else float(DPI)

    def data_uri(self) -> str:
        """The PNG as a ``data:image/png;base64,...`` URI (self-contained HTML)."""
        return "data:image/png;base64," + base64.b64encode(self.png).decode("ascii")

    def size_px(self) -> tuple[int, int]:
        """(width, height) in pixels, read from the PNG header."""
        return int.from_bytes(self.png[16:20], "big"), int.from_bytes(self.png[20:24], "big")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (without the image bytes)."""
        return {"key": self.key, "title": self.title, "caption": self.caption,
                "evidence": self.evidence}


def new_figure(width: float = 7.5, height: float = 4.2, ncols: int = 1,
               nrows: int = 1) -> tuple[Figure, Any]:
    """A pyplot-free figure with readable fonts and a constrained layout."""
    import matplotlib

    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=(width, height), layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=True)
    return fig, axes


#: Largest width and height (inches) of a figure on a PDF page (A4, 1.6 cm margins).
PDF_BOX_IN = (17.8 / 2.54, 17.0 / 2.54)


def pdf_scale(width_in: float, height_in: float) -> float:
    """Scale factor of a figure of that size on a PDF page (never enlarged).

    Examples
    --------
    >>> round(pdf_scale(14.0, 3.0), 3)
    0.501
    """
    return min(1.0, PDF_BOX_IN[0] / width_in, PDF_BOX_IN[1] / height_in)


def _fonts(fig: Figure) -> None:
    """Raise every text of ``fig`` so that it is >= MIN_FONT_PT once scaled onto a PDF page."""
    w, h = fig.get_size_inches()
    floor = MIN_FONT_PT / pdf_scale(w, h)
    for ax in fig.axes:  # tick labels are made at draw time, from these sizes
        for axis in (ax.xaxis, ax.yaxis):
            # the first tick's label (every later tick copies its properties), without
            # formatting every label as get_ticklabels() does
            size = axis.get_major_ticks(1)[0].label1.get_fontsize()
            if size < floor:
                ax.tick_params(axis="x" if axis is ax.xaxis else "y", labelsize=floor)
    for t in fig.findobj(lambda o: hasattr(o, "get_fontsize") and hasattr(o, "set_fontsize")):
        try:
            if float(t.get_fontsize()) < floor:
                t.set_fontsize(floor)
        except (TypeError, ValueError):
            continue


def render(fig: Any, *, key: str, title: str, caption: str, evidence: str,
           dpi: int = DPI) -> FigureAsset:
    """Render ``fig`` (a matplotlib Figure) to PNG and vector PDF bytes and release it."""
    import sys

    import matplotlib

    _fonts(fig)
    # the layout is solved once, at the raster's resolution (savefig would draw the whole
    # figure once more without output to solve it, then solve it again while drawing); it
    # is in figure fractions, so the vector drawing reuses it as well
    fig.set_dpi(dpi)
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
        fig.set_layout_engine(None)  # no engine: savefig draws once ("none" still predraws)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    vec = io.BytesIO()
    # Type 3 fonts: subset glyphs drawn as vector paths, text still extractable (ToUnicode);
    # about half the time of embedding TrueType subsets (Type 42) for every figure
    with matplotlib.rc_context({"pdf.fonttype": 3}):
        fig.savefig(vec, format="pdf", metadata={"CreationDate": None})
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None and getattr(fig, "number", None) is not None:
        plt.close(fig)  # a figure made by pyplot (e.g. a result's own plot()) is released
    return FigureAsset(key=key, title=title, caption=caption, evidence=evidence,
                       png=buf.getvalue(), pdf=vec.getvalue())


def _legend_below(fig: Figure, ax, ncols: int = 2) -> None:
    """The legend under the axes (constrained layout makes room): it never covers data."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=ncols, frameon=False)


def _fill(ax, polys, **kw) -> None:
    label = kw.pop("label", None)
    for i, p in enumerate(polys):
        p = np.asarray(p, float)
        ax.fill(p[:, 0], p[:, 1], label=label if i == 0 else None, **kw)


def _outline(ax, polys, **kw) -> None:
    label = kw.pop("label", None)
    for i, p in enumerate(polys):
        p = np.asarray(p, float)
        ax.plot(p[:, 0], p[:, 1], label=label if i == 0 else None, **kw)


def _cells(ax, cells, **kw) -> None:
    """Rectangles (kp_lo, kp_hi, kd_lo, kd_hi), one legend entry."""
    from matplotlib.patches import Rectangle

    label = kw.pop("label", None)
    for i, (k0, k1, d0, d1) in enumerate(np.asarray(cells, float).reshape(-1, 4)):
        ax.add_patch(Rectangle((k0, d0), k1 - k0, d1 - d0, label=label if i == 0 else None,
                               **kw))


def _draw_region(ax, region: dict, tvr: dict | None, gains: dict[str, tuple[float, float]],
                 legend: bool) -> None:
    samp, cert = region["sampled"], region["certified"]
    _fill(ax, samp["polygons"], color=_COLOURS["sampled"], alpha=0.18, lw=0)
    _fill(ax, cert["polygons"], color=_COLOURS["certified"], alpha=0.55, lw=0,
          label="certified (proof)")
    _outline(ax, samp["polygons"], color=_COLOURS["sampled"], lw=1.8, ls="--",
             label="sampled (evidence)")
    if region.get("sampled_delayed_polygons"):
        _outline(ax, region["sampled_delayed_polygons"], color=_COLOURS["sampled"], lw=1.4,
                 ls=":", label="sampled, with the loop delay (evidence)")
    if tvr and tvr.get("available") and tvr.get("cells"):
        _cells(ax, tvr["cells"], fc=_COLOURS["time_varying"], ec="white", lw=0.4, alpha=0.85,
               zorder=4, label="time-varying certified cells (one LMI each)")
    styles = {"recommended": ("D", 8), "paper": ("*", 13)}
    for label, g in gains.items():
        marker, size = styles.get(label, ("s", 8))
        ax.plot([g[0]], [g[1]], marker=marker, ms=size, color=_COLOURS.get(label, "k"),
                mec="k", ls="none", zorder=6,
                label=f"{label} gains ({gain_text(g[0])}, {gain_text(g[1])})")
    if legend:
        _legend_below(ax.get_figure(), ax)


def tv_region_figure(region: dict, tvr: dict, window) -> Figure:
    """Certified time-varying cells against the frozen-time certified region (zoomed)."""
    fig, ax = new_figure(7.0, 4.0)
    _fill(ax, region["certified"]["polygons"], color=_COLOURS["certified"], alpha=0.25, lw=0,
          label="frozen-time certified region")
    _cells(ax, tvr["cells"], fc=_COLOURS["time_varying"], ec="white", lw=0.4, alpha=0.85,
           zorder=4, label="certified for the time-varying burn (one LMI per cell)")
    _cells(ax, tvr.get("failed_cells") or [], fill=False, ec="#b03a2e", lw=0.6, zorder=3,
           label="tested, not certified (proves nothing)")
    _cells(ax, tvr.get("untested_cells") or [], fill=False, ec="0.55", lw=0.6, ls="--",
           zorder=3, label="left untested at the solve budget")
    rows = [np.asarray(tvr[k], float).reshape(-1, 4) for k in
            ("cells", "failed_cells", "untested_cells") if tvr.get(k)]
    allc = np.vstack(rows) if rows else np.array([[window[0][0], window[0][1],
                                                   window[1][0], window[1][1]]])
    ax.set_xlim(window[0][0], min(window[0][1], 1.15 * allc[:, 1].max() + 1e-9))
    ax.set_ylim(window[1][0], min(window[1][1], 1.15 * allc[:, 3].max() + 1e-9))
    ax.set_xlabel("Kp (-)")
    ax.set_ylabel("Kd (s)")
    ax.grid(alpha=0.3)
    _legend_below(fig, ax)
    return fig


def witness_figure(t: np.ndarray, psi: np.ndarray, title: str) -> Figure:
    """|psi(t)| of the divergent frozen member on a log axis (growth is a straight line)."""
    fig, ax = new_figure(7.0, 3.2)
    ax.semilogy(t, np.maximum(np.abs(psi), 1e-300), lw=1.6)
    ax.set_xlabel("time since the initial state, coefficients frozen (s)")
    ax.set_ylabel("|psi| (rad)")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    return fig


def roots_figure(published: dict[str, Sequence[complex]],
                 computed: dict[str, Sequence[complex]]) -> Figure:
    """Steering-machine root maps: published (x) against computed (o), per model."""
    fig, axes = new_figure(8.0, 3.6, ncols=len(published))
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, published, strict=True):
        pub = np.asarray(published[name], dtype=complex)
        com = np.asarray(computed[name], dtype=complex)
        ax.scatter(com.real, com.imag, s=70, facecolors="none", edgecolors="C0",
                   label="computed (this package)")
        ax.scatter(pub.real, pub.imag, s=40, marker="x", color="C3", label="published")
        ax.set_yscale("symlog", linthresh=10.0)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("Re s (1/s)")
        ax.set_ylabel("Im s (1/s)")
        ax.set_title(name.replace("_", " "))
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="lower left")
    return fig


def stability_areas_figure(areas: list[dict[str, Any]], mark: tuple[float, float]) -> Figure:
    """Single-member stability areas, one panel per figure of the paper (Figs. 12-14)."""
    panels: dict[str, list[dict]] = {}
    for a in areas:
        panels.setdefault(a["figure"], []).append(a)
    fig, axes = new_figure(7.2, 4.4, ncols=len(panels))
    axes = np.atleast_1d(axes)
    for ax, (name, cases) in zip(axes, panels.items(), strict=True):
        for i, c in enumerate(cases):
            col = f"C{i}"
            _fill(ax, c["polygons"], color=col, alpha=0.1, lw=0)
            _outline(ax, c["polygons"], color=col, lw=1.2, label=c["label"])
        (kp0, kp1), (kd0, kd1) = cases[0]["bounds"]
        ax.set_xlim(kp0, kp1)
        ax.set_ylim(kd0, kd1)
        ax.set_xlabel("Kp (-)")
        ax.set_ylabel("Kd (s)")
        c0 = cases[0]
        sub = (f"t = {c0['t_s']:g} s, zeta = {c0['zeta']:g}" if name != "Fig. 14" else
               f"tau1 = {c0['tau1_s']:g} s, tau2 = {c0['tau2_s']:g} s,\nzeta = {c0['zeta']:g}")
        ax.set_title(f"{name}\n{sub}", fontsize=9)
        ax.grid(True, alpha=0.3)
        if name == "Fig. 14":
            ax.plot(*mark, "*", ms=12, color=_COLOURS["paper"], mec="k",
                    label=f"paper gains ({gain_text(mark[0])}, {gain_text(mark[1])})")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncols=2, fontsize=8,
                  handlelength=1.2, columnspacing=0.8, frameon=False)
    return fig


def damping_figure(grid, certified_polygons, gains: dict[str, tuple[float, float]]) -> Figure:
    """Worst-case dominant damping contours (sampled) with the certified boundary and gains."""
    KP, KD, zmin = (np.asarray(g, float) for g in grid[:3])
    fig, ax = new_figure(7.0, 4.4)
    levels = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0]
    cf = ax.contourf(KP, KD, np.clip(zmin, 0.0, 1.0), levels=levels, cmap="RdYlGn", alpha=0.6)
    fig.colorbar(cf, ax=ax, label="worst dominant damping ratio")
    cs = ax.contour(KP, KD, zmin, levels=[0.1, 0.3], colors="k", linewidths=0.8)
    ax.clabel(cs, fmt="%.1f", fontsize=9)
    _outline(ax, certified_polygons, color=_COLOURS["certified"], lw=1.8,
             label="certified region boundary")
    styles = {"recommended": ("D", 8), "paper": ("*", 13)}
    for label, g in gains.items():
        marker, size = styles.get(label, ("s", 8))
        ax.plot([g[0]], [g[1]], marker=marker, ms=size, color=_COLOURS.get(label, "k"),
                mec="k", ls="none", label=f"{label} gains ({gain_text(g[0])}, {gain_text(g[1])})")
    ax.set_xlim(KP.min(), KP.max())
    ax.set_ylim(KD.min(), KD.max())
    ax.set_xlabel("Kp (-)")
    ax.set_ylabel("Kd (s)")
    _legend_below(fig, ax)
    return fig


def pareto_figure(trade: dict) -> Figure:
    """The design trade-off from ``results.json``: Pareto fronts, engine limit, marked pairs."""
    fig, ax = new_figure(7.0, 4.2)
    f, fd = trade["front"], trade["front_damped"]
    ax.plot(f["peak_delta_rad"], f["psi_ratio"], "--", color="0.5", lw=1.0,
            label="Pareto front, all certified pairs")
    ax.plot(fd["peak_delta_rad"], fd["psi_ratio"], "-", color="C0", lw=1.8,
            label=f"Pareto front, worst damping >= {trade.get('min_damping') or 0:g}")
    if trade.get("limit_rad"):
        ax.axvline(trade["limit_rad"], color="#b03a2e", ls="--", lw=1.2,
                   label=f"engine limit {np.degrees(trade['limit_rad']):.3g} deg")
    styles = {"recommended": ("D", 8), "paper": ("*", 13)}
    for m in trade["marks"]:
        marker, size = styles.get(m["label"], ("s", 8))
        ax.plot(m["peak_delta_rad"], m["psi_ratio"], marker, ms=size, mec="k", ls="none",
                color=_COLOURS.get(m["label"], "k"),
                label=f"{m['label']} gains ({gain_text(m['kp'])}, {gain_text(m['kd_s'])})")
    xs = list(f["peak_delta_rad"]) + [m["peak_delta_rad"] for m in trade["marks"]]
    ax.set_xlim(0.0, min(max(xs + [0.0]) * 1.05 + 1e-9, 3.2 * (trade.get("limit_rad") or 1)))
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("worst peak |delta| (rad)")
    t0, t1 = trade.get("t_span_s") or ("t0", "t1")
    ax.set_ylabel(f"worst |psi({t1:g} s)| / |psi({t0:g} s)|" if trade.get("t_span_s")
                  else "worst |psi(t1)| / |psi(t0)|")
    ax.grid(alpha=0.3)
    _legend_below(fig, ax)
    return fig


def actuator_map_figure(amap: dict, box: tuple[tuple[float, float], tuple[float, float]]
                        ) -> Figure:
    """Certified (tau1, zeta) cells for the recommended gains, with the scenario's box."""
    from matplotlib.patches import Rectangle

    fig, ax = new_figure(7.0, 4.2)
    ms = 1e3  # tau1 in ms on the axis
    for key, colour, label in (("cells", _COLOURS["certified"], "certified (proof)"),
                               ("unstable_cells", "#c0392b", "cell with an unstable member"),
                               ("undecided_cells", "#bbbbbb", "undecided")):
        cells = np.asarray(amap[key], float).reshape(-1, 4)
        if cells.shape[0]:
            cells = cells * np.array([ms, ms, 1.0, 1.0])
            _cells(ax, cells, fc=colour, ec="none", alpha=0.55 if key == "cells" else 0.45,
                   label=label)
    (t0, t1), (z0, z1) = box
    ax.add_patch(Rectangle((t0 * ms, z0), (t1 - t0) * ms, z1 - z0, fill=False, ec="k", lw=2.0,
                           ls="--", label="scenario's actuator box (tau1, zeta)"))
    (x0, x1), (y0, y1) = amap["tau1_bounds_s"], amap["zeta_bounds"]
    ax.set_xscale("log")  # the plane spans 200 times the box's tau1 range
    ax.set_xlim(x0 * ms, x1 * ms)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("tau1 (ms, log scale)")
    ax.set_ylabel("zeta (-)")
    _legend_below(fig, ax)
    return fig

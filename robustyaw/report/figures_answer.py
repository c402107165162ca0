"""The first-screen figure, drawn for the study's outcome (region, sliver, nothing certified).

- **region**: the whole gain window on top; below, a zoom on the recommended gains wide
  enough to show their distance to the certified boundary (a circle of that radius is
  drawn around them), and the legend in its own panel beside it, never over data;
- **sliver**: on top the certified region at its own extent (the window would show
  nothing); below, the whole window with the zoomed rectangle marked;
- **nothing certified**: the whole window with the sampled region, if any, and the
  witness (an unstable gain pair) marked.

Examples
--------
>>> reg = {"certified": {"polygons": [[[1, 0.1], [3, 0.1], [3, 0.5], [1, 0.5], [1, 0.1]]],
...        "area_s": 0.8, "kp_extent": [1, 3], "kd_extent_s": [0.1, 0.5]},
...        "sampled": {"polygons": []}}
>>> fig = first_screen_figure("region", reg, ((0, 70), (0, 3)), {"recommended": (2, 0.3)},
...                           margin=0.2)
>>> [ax.get_title() for ax in fig.axes][:2]
['whole gain window', 'zoom: distance 0.2 to the boundary']
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from robustyaw.report.data import gain_text
from robustyaw.report.figures import _COLOURS, _draw_region
from robustyaw.report.first_screen import zoom_box

__all__ = ["first_screen_figure", "margin_zoom"]


def _frame(ax, xlim, ylim, title: str) -> None:
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel("Kp (-)")
    ax.set_ylabel("Kd (s)")
    ax.set_title(title)
    ax.grid(alpha=0.3)


def margin_zoom(centre, radius: float | None, window, others=()) -> tuple:
    """Limits of a zoom around ``centre`` that shows a circle of ``radius`` whole.

    Half-width 2.5 radii in both gains (same unit scale, so the distance reads as it
    is), widened to take in the ``others`` points closer than 10 radii; clipped to the
    window.

    Examples
    --------
    >>> margin_zoom((1.0, 0.2), 0.1, ((0, 70), (0, 3)))
    ((0.75, 1.25), (0.0, 0.45))
    """
    (k0, k1), (d0, d1) = window
    h = 2.5 * radius if radius and radius > 0 else 0.05 * min(k1 - k0, d1 - d0)
    lo = np.array(centre, float) - h
    hi = np.array(centre, float) + h
    for p in others:
        p = np.asarray(p, float)
        if np.hypot(*(p - centre)) <= 4 * h:
            lo, hi = np.minimum(lo, p - 0.2 * h), np.maximum(hi, p + 0.2 * h)
    return ((float(max(k0, lo[0])), float(min(k1, hi[0]))),
            (float(max(d0, lo[1])), float(min(d1, hi[1]))))


def _legend_panel(fig: Figure, ax_legend, axes) -> None:
    handles, labels = {}, {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                labels[lab], handles[lab] = lab, h
    ax_legend.axis("off")
    if handles:
        ax_legend.legend(list(handles.values()), list(labels), loc="center left",
                         frameon=False, fontsize=9, borderaxespad=0.0)


def first_screen_figure(kind: str, region: dict, window, gains: dict[str, tuple[float, float]],
                        tvr: dict | None = None, margin: float | None = None,
                        witness: dict | None = None) -> Figure:
    """The first-screen figure for outcome ``kind`` (module docstring)."""
    import matplotlib

    (k0, k1), (d0, d1) = window
    with matplotlib.rc_context({"font.size": 10.0, "legend.fontsize": 9.0}):
        fig = Figure(figsize=(7.2, 5.2), layout="constrained")
        if kind == "none":
            gs = fig.add_gridspec(1, 2, width_ratios=(2.1, 1))
            ax = fig.add_subplot(gs[0, 0])
            leg = fig.add_subplot(gs[0, 1])
            _draw_region(ax, region, None, {}, legend=False)
            if witness and witness.get("available"):
                ax.plot([witness["kp"]], [witness["kd_s"]], "X", ms=11, color="#b03a2e",
                        mec="k", ls="none", zorder=6,
                        label=f"witness ({gain_text(witness['kp'])}, "
                              f"{gain_text(witness['kd_s'])}): unstable member")
            ax.fill([k0, k1, k1, k0], [d0, d0, d1, d1], color="0.85", alpha=0.35, zorder=0,
                    label="gain window: nothing certified")
            _frame(ax, (k0, k1), (d0, d1), "whole gain window: no certified gain pair")
            _legend_panel(fig, leg, [ax])
            return fig
        gs = fig.add_gridspec(2, 2, height_ratios=(1.0, 1.0), width_ratios=(1.35, 1))
        top = fig.add_subplot(gs[0, :])
        low = fig.add_subplot(gs[1, 0])
        leg = fig.add_subplot(gs[1, 1])
        c = region["certified"]
        _draw_region(top, region, tvr, gains, legend=False)
        _draw_region(low, region, tvr, gains, legend=False)
        if kind == "sliver":
            (zx, zy) = zoom_box(c["kp_extent"], c["kd_extent_s"], window)
            for p in gains.values():  # the marked gains inside the zoom
                zx = (min(zx[0], p[0]), max(zx[1], p[0]))
                zy = (min(zy[0], p[1]), max(zy[1], p[1]))
            _frame(top, zx, zy, "certified region at its own extent (zoomed)")
            _frame(low, (k0, k1), (d0, d1), "whole gain window: the zoomed area outlined")
            low.add_patch(matplotlib.patches.Rectangle(
                (zx[0], zy[0]), zx[1] - zx[0], zy[1] - zy[0], fill=False, ec="k", lw=1.6,
                zorder=7, label="area shown above"))
            low.annotate("certified region", xy=(zx[1], zy[1]),
                         xytext=(k0 + 0.35 * (k1 - k0), d0 + 0.75 * (d1 - d0)),
                         arrowprops={"arrowstyle": "->", "lw": 1.0}, fontsize=9)
            if "recommended" in gains and margin:
                _circle(top, gains["recommended"], margin)
        else:
            _frame(top, (k0, k1), (d0, d1), "whole gain window")
            rec = gains.get("recommended")
            if rec is not None:
                others = [g for name, g in gains.items() if name != "recommended"]
                zx, zy = margin_zoom(rec, margin, window, others)
                title = "zoom" + (f": distance {margin:.3g} to the boundary" if margin
                                  else " on the recommended gains")
                if margin:
                    _circle(low, rec, margin)
                    low.set_aspect("equal", adjustable="box")  # the distance reads true
            else:
                zx, zy = zoom_box(c["kp_extent"], c["kd_extent_s"], window)
                title = "certified region"
            _frame(low, zx, zy, title)
            top.add_patch(matplotlib.patches.Rectangle(
                (zx[0], zy[0]), zx[1] - zx[0], zy[1] - zy[0], fill=False, ec="k", lw=1.0,
                zorder=7, label="area of the zoom"))
        _legend_panel(fig, leg, [top, low])
    return fig


def _circle(ax, centre, radius: float) -> None:
    from matplotlib.patches import Circle

    ax.add_patch(Circle(centre, radius, fill=False, ec=_COLOURS["recommended"], lw=1.2,
                        ls=":", zorder=5, label="distance to the certified boundary"))

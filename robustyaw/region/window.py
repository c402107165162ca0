"""Where the gain window, not the stability boundary, bounds a region in the gain plane."""

from __future__ import annotations

from typing import Any

import numpy as np
from shapely.geometry import LineString
from shapely.geometry import box as shapely_box  # noqa: F401  (used in the example)

__all__ = ["window_edges_reached", "cells_contain"]


def window_edges_reached(geometry, kp_range, kd_range, rtol: float = 1e-3
                         ) -> list[dict[str, Any]]:
    """Edges of the gain window along which the region's boundary runs (the window, not
    the stability boundary, bounds the region there: it continues beyond the window).

    The lower edges count only above 0 (at Kp = 0 or Kd = 0 the closed loop has a pole at
    the origin: the region ends there whatever the window). An edge counts when the
    boundary runs along it for more than ``rtol`` of its length.

    Returns
    -------
    list of dict
        ``{"edge": "kp_max" | "kd_max" | "kp_min" | "kd_min", "value": float,
        "share": float}`` (``share``: the part of the edge's length on the boundary).

    Examples
    --------
    >>> window_edges_reached(shapely_box(0, 0, 2, 1), (0, 4), (0, 1))
    [{'edge': 'kd_max', 'value': 1.0, 'share': 0.5}]
    """
    (p0, p1), (d0, d1) = (map(float, kp_range)), (map(float, kd_range))
    if geometry.is_empty:
        return []
    edges = [("kp_max", p1, [(p1, d0), (p1, d1)]), ("kd_max", d1, [(p0, d1), (p1, d1)])]
    if p0 > 0:
        edges.append(("kp_min", p0, [(p0, d0), (p0, d1)]))
    if d0 > 0:
        edges.append(("kd_min", d0, [(p0, d0), (p1, d0)]))
    out = []
    boundary = geometry.boundary
    for name, value, pts in edges:
        line = LineString(pts)
        if line.length <= 0:
            continue
        share = float(boundary.intersection(line).length / line.length)
        if share > rtol:
            out.append({"edge": name, "value": value, "share": round(share, 6)})
    return out


def cells_contain(cells, x, y) -> np.ndarray:
    """True where ``(x, y)`` lies in one of the closed rectangles ``cells`` (N, 4)
    ``(x_lo, x_hi, y_lo, y_hi)``; broadcast over ``x`` and ``y``.

    Examples
    --------
    >>> cells_contain(np.array([[0.0, 1.0, 0.0, 1.0]]), [0.5, 2.0], 1.0).tolist()
    [True, False]
    """
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    c = np.asarray(cells, dtype=float).reshape(-1, 4)
    if not c.shape[0]:
        return np.zeros(x.shape, dtype=bool)
    inside = ((x[..., None] >= c[:, 0]) & (x[..., None] <= c[:, 1])
              & (y[..., None] >= c[:, 2]) & (y[..., None] <= c[:, 3]))
    return inside.any(axis=-1)

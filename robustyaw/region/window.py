"""Where the gain window, not the stability boundary, bounds a region in the gain plane."""

from __future__ import annotations

from typing import Any

import numpy as np
from shapely.geometry import LineString
from shapely.geometry import box as shapely_box  # noqa: F401  (used in the example)

__all__ = ["window_edges_reached", "cells_contain", "cells_well_formed", "cells_disjoint"]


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


def cells_well_formed(cells) -> np.ndarray:
    """Per cell ``(x_lo, x_hi, y_lo, y_hi)``: finite bounds with ``lo <= hi`` on both axes."""
    c = np.asarray(cells, dtype=float).reshape(-1, 4)
    return np.all(np.isfinite(c), axis=1) & (c[:, 0] <= c[:, 1]) & (c[:, 2] <= c[:, 3])


def cells_disjoint(cells, chunk: int = 512) -> int:
    """Number of pairs of closed rectangles ``cells`` (N, 4) whose interiors overlap.

    Shared edges and corners do not count; 0 means the area of the union is the sum
    of the areas. Pairwise in chunks of ``chunk`` rows (numpy; N = 5000 takes about
    0.1 s).

    Examples
    --------
    >>> cells_disjoint(np.array([[0, 1, 0, 1], [1, 2, 0, 1], [0.5, 1.5, 0.5, 2]]))
    2
    """
    c = np.asarray(cells, dtype=float).reshape(-1, 4)
    n = 0
    for i0 in range(0, c.shape[0], chunk):
        a = c[i0:i0 + chunk, None, :]
        over = ((np.minimum(a[..., 1], c[None, :, 1]) > np.maximum(a[..., 0], c[None, :, 0]))
                & (np.minimum(a[..., 3], c[None, :, 3]) > np.maximum(a[..., 2], c[None, :, 2])))
        rows = np.arange(i0, i0 + a.shape[0])[:, None]
        n += int(np.sum(over & (np.arange(c.shape[0])[None, :] > rows)))
    return n

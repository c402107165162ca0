"""Gain cells ``(k1_lo, k1_hi, k2_lo, k2_hi)``: regular grid, quadrant split, union, area.

The quadtree geometry of :func:`robustyaw.region.certified.certified_region`: cells are
rows of an ``(n, 4)`` array; their union is built exactly on the grid of their edges.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["cell_grid", "split4", "cell_boxes", "cells_union", "area_in_cells"]


def cell_grid(bounds, n) -> np.ndarray:
    """The ``n[0] * n[1]`` cells of a regular grid of ``bounds = ((k1_lo, k1_hi), (k2_lo, k2_hi))``,
    k1 index major."""
    (p0, p1), (d0, d1) = bounds
    kp = np.linspace(p0, p1, n[0] + 1)
    kd = np.linspace(d0, d1, n[1] + 1)
    P0, D0 = np.meshgrid(kp[:-1], kd[:-1], indexing="ij")
    P1, D1 = np.meshgrid(kp[1:], kd[1:], indexing="ij")
    return np.stack([P0.ravel(), P1.ravel(), D0.ravel(), D1.ravel()], 1)


def split4(c: np.ndarray) -> np.ndarray:
    """The four quadrants of every cell: all lower-left quadrants first, then lower-right,
    upper-left, upper-right."""
    pm = 0.5 * (c[:, 0] + c[:, 1])
    dm = 0.5 * (c[:, 2] + c[:, 3])
    return np.concatenate([np.stack([c[:, 0], pm, c[:, 2], dm], 1),
                           np.stack([pm, c[:, 1], c[:, 2], dm], 1),
                           np.stack([c[:, 0], pm, dm, c[:, 3]], 1),
                           np.stack([pm, c[:, 1], dm, c[:, 3]], 1)])


def cell_boxes(c):
    """The cells as shapely boxes."""
    return shapely.box(c[:, 0], c[:, 2], c[:, 1], c[:, 3])


def cells_union(cells: np.ndarray):
    """Union of axis-aligned boxes ``(x0, x1, y0, y1)``, as one shapely geometry.

    The boxes are rasterised on the grid of their own edges (exact coordinates), the
    covered runs of each row merged with the same runs of the next rows into
    rectangles, and those (far fewer than the boxes) are united by GEOS. Falls back
    to uniting the boxes when that grid would be large.
    """
    if not cells.shape[0]:
        return shapely.Polygon()
    xs = np.unique(cells[:, :2])
    ys = np.unique(cells[:, 2:])
    nx, ny = xs.size - 1, ys.size - 1
    if nx * ny > 4_000_000:
        return shapely.union_all(cell_boxes(cells))
    i0, i1 = np.searchsorted(xs, cells[:, 0]), np.searchsorted(xs, cells[:, 1])
    j0, j1 = np.searchsorted(ys, cells[:, 2]), np.searchsorted(ys, cells[:, 3])
    D = np.zeros((ny + 1, nx + 1), np.int64)
    for a, b, v in ((j0, i0, 1), (j0, i1, -1), (j1, i0, -1), (j1, i1, 1)):
        np.add.at(D, (a, b), v)
    covered = np.cumsum(np.cumsum(D, axis=0), axis=1)[:ny, :nx] > 0
    pad = np.zeros((ny, nx + 2), np.int8)
    pad[:, 1:-1] = covered
    step = np.diff(pad, axis=1)
    rows, starts = np.nonzero(step == 1)
    _, ends = np.nonzero(step == -1)
    order = np.lexsort((rows, ends, starts))
    rows, starts, ends = rows[order], starts[order], ends[order]
    new = np.ones(rows.size, dtype=bool)
    new[1:] = ~((starts[1:] == starts[:-1]) & (ends[1:] == ends[:-1])
                & (rows[1:] == rows[:-1] + 1))
    group = np.cumsum(new) - 1
    top = np.zeros(int(new.sum()), dtype=np.int64)
    np.maximum.at(top, group, rows)
    rects = shapely.box(xs[starts[new]], ys[rows[new]], xs[ends[new]], ys[top + 1])
    return shapely.union_all(rects)


def area_in_cells(cells: np.ndarray, region) -> float:
    """Area of ``region`` (prepared) inside the union of disjoint ``cells``."""
    if not cells.shape[0]:
        return 0.0
    boxes = cell_boxes(cells)
    inside = shapely.contains_properly(region, boxes)
    area = float(np.sum((cells[inside, 1] - cells[inside, 0])
                        * (cells[inside, 3] - cells[inside, 2])))
    if not inside.all():
        area += float(np.sum(shapely.area(shapely.intersection(boxes[~inside], region))))
    return area

"""D-partition (D-decomposition) of a two-gain plane for an affine polynomial family.

For ``p(s) = p0(s) + k1 p1(s) + k2 p2(s)`` the gain plane splits into cells on which
the number of roots outside the target region D is constant. The cell walls are the
gains giving a root *on* the boundary of D:

- the **complex-root boundary**: ``p(j w) = 0`` for some ``w > 0``; two real linear
  equations in ``(k1, k2)`` solved by Cramer's rule (curves ``k(w)``), plus singular
  lines at frequencies where the equations become dependent;
- the **real-root boundary**: ``p(0) = 0`` (a line);
- the **infinite-root boundary**: the leading coefficient vanishes (a line, present
  only when it can vanish in the window).

The cells are built with shapely (polygonize), one representative interior point per
cell is tested by counting roots, and the stable cells form the :class:`Region`.
Gamma-stability uses the same machinery on other boundaries of D: ``decay = sigma``
on the shifted axis ``s = -sigma + j w`` (real boundary ``p(-sigma) = 0``) and
``damping = zeta`` on the ray ``s = r exp(j(pi/2 + asin zeta))``.

References
----------
Yu. I. Neimark, "Search for the parameter values that make automatic control
systems stable", Avtomatika i Telemekhanika 9 (1948).
E. N. Gryazina and B. T. Polyak, "Stability regions in the parameter space:
D-decomposition revisited", Automatica 42 (2006) 13-26.
J. Ackermann, *Robust Control: The Parameter Space Approach*, 2nd ed., Springer 2002,
ch. 4 (Gamma-stability, boundary mapping).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon, box

from robustyaw.analyses._dpartition_geometry import Contour, RawCurve, contour_curves, line_segment
from robustyaw.analyses.polynomials import hurwitz_stable, roots
from robustyaw.errors import PolynomialError, RegionError
from robustyaw.validation import (
    coefficients,
    finite_float,
    interval,
    positive_float,
    scalar_or_array,
)

__all__ = ["BoundaryKind", "BoundaryCurve", "Cell", "Region", "stability_region"]

BoundaryKind = Literal["complex", "real", "infinite"]

_GRID = 1e-10  # snap-rounding grid (normalised units) if floating-point noding fails
_MIN_CELL = 1e-14  # cells below this normalised area are round-off slivers


@dataclass(frozen=True)
class BoundaryCurve:
    """One piece of the D-partition boundary, in gain coordinates.

    Attributes
    ----------
    kind : {"complex", "real", "infinite"}
        Complex-root (``p(s) = 0`` at a point of the contour with ``w > 0``), real-root
        (``p(s0) = 0`` at the contour's real origin) or infinite-root (vanishing leading
        coefficient) boundary.
    contour : str
        Where the root sits in the s-plane: on the ``"imaginary axis"``, the shifted
        axis ``"Re s = -sigma"`` or the ``"damping ray"`` (complex kind); at
        ``"s = 0"`` or ``"s = -sigma"`` (real kind); at ``"infinity"``.
    points : numpy.ndarray, shape (N, 2)
        Polyline vertices ``(k1, k2)``; may reach slightly outside the window.
    omega : numpy.ndarray, shape (N,), or None
        Contour parameter of each vertex (frequency ``w`` on an axis, modulus ``r`` on
        a damping ray); ``0`` and ``inf`` mark exact end limits; constant along a
        singular line; None for real/infinite lines. The first and last vertex of a
        curve are overshoots of 1e-6 window units (so that curves node where they
        meet) and repeat their neighbour's parameter.
    """

    kind: BoundaryKind
    contour: str
    points: np.ndarray
    omega: np.ndarray | None = None


@dataclass(frozen=True)
class Cell:
    """One cell of the partition: a representative interior point and its root count.

    ``rhp_count`` is the number of roots outside the target region D (the open left
    half-plane, shifted by ``decay`` and narrowed to the damping sector if requested);
    the cell is stable when it is 0.
    """

    point: tuple[float, float]
    rhp_count: int
    area: float

    @property
    def stable(self) -> bool:
        """True when no root lies outside D."""
        return self.rhp_count == 0


@dataclass(frozen=True)
class Region:
    """Gains ``(k1, k2)`` in a window for which every root of ``p`` lies in D.

    Attributes
    ----------
    bounds : ((float, float), (float, float))
        The window ``((k1_lo, k1_hi), (k2_lo, k2_hi))``.
    geometry : shapely Polygon or MultiPolygon
        The stable set (open; holes kept as polygon interiors), in gain coordinates.
    boundaries : tuple of BoundaryCurve
    cells : tuple of Cell
        Every cell of the partition of the window (stable or not).
    decay, damping : float, float or None
        The Gamma-stability request (``decay = 0`` and ``damping = None`` is Hurwitz).
    details : dict
        Sweep diagnostics per contour (largest frequency, whether that bound is
        rigorous, poles and singular frequencies, sample count) and ``coverage``, the
        total cell area over the window area (1 for a complete partition).
    """

    bounds: tuple[tuple[float, float], tuple[float, float]]
    geometry: Polygon | MultiPolygon
    boundaries: tuple[BoundaryCurve, ...]
    cells: tuple[Cell, ...]
    decay: float = 0.0
    damping: float | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        shapely.prepare(self.geometry)

    @property
    def is_empty(self) -> bool:
        """True when no gain of the window is stable."""
        return bool(self.geometry.is_empty)

    @property
    def area(self) -> float:
        """Area of the stable set in the gain plane."""
        return float(self.geometry.area)

    @property
    def polygons(self) -> list[np.ndarray]:
        """Exterior rings of the stable polygons as (N, 2) arrays (holes: ``geometry``)."""
        return [np.asarray(g.exterior.coords) for g in shapely.get_parts(self.geometry)]

    def _extent(self, k: int) -> float | None:
        return None if self.is_empty else float(self.geometry.bounds[k])

    @property
    def max_k1(self) -> float | None:
        """Largest ``k1`` of the stable set (None if empty)."""
        return self._extent(2)

    @property
    def max_k2(self) -> float | None:
        """Largest ``k2`` of the stable set (None if empty)."""
        return self._extent(3)

    @property
    def min_k1(self) -> float | None:
        """Smallest ``k1`` of the stable set (None if empty)."""
        return self._extent(0)

    @property
    def min_k2(self) -> float | None:
        """Smallest ``k2`` of the stable set (None if empty)."""
        return self._extent(1)

    def contains(self, k1: Any, k2: Any) -> np.ndarray | bool:
        """Vectorised membership test (broadcast); boundary and outside points are False
        (a ``bool`` for scalar ``k1`` and ``k2``).

        Examples
        --------
        >>> r = stability_region([1, 0, 0], [0, 0, 1], [0, 1, 0], ((-1, 2), (-1, 2)))
        >>> r.contains([0.5, -0.5], 1.0).tolist()
        [True, False]
        """
        x, y = np.broadcast_arrays(np.asarray(k1, dtype=float), np.asarray(k2, dtype=float))
        out = shapely.contains_xy(self.geometry, x.ravel(), y.ravel())
        return scalar_or_array(np.asarray(out, dtype=bool).reshape(x.shape))

    def distance_to_boundary(self, k1: Any, k2: Any) -> np.ndarray:
        """Distance of each point to the boundary of the stable set (inf if empty)."""
        x, y = np.broadcast_arrays(np.asarray(k1, dtype=float), np.asarray(k2, dtype=float))
        if self.is_empty:
            return np.full(x.shape, np.inf)
        pts = shapely.points(x.ravel(), y.ravel())
        return shapely.distance(self.geometry.boundary, pts).reshape(x.shape)

    def summary(self) -> str:
        """A short human-readable account."""
        (a, b), (c, d) = self.bounds
        lines = [
            f"D-partition of k1 in [{a:g}, {b:g}], k2 in [{c:g}, {d:g}]"
            f" (decay {self.decay:g}, damping {self.damping if self.damping else 'none'})",
            f"  cells: {len(self.cells)}, stable: {sum(c.stable for c in self.cells)}",
        ]
        if self.is_empty:
            lines.append("  stable region: empty")
        else:
            lines.append(f"  stable area: {self.area:.6g}")
            lines.append(f"  k1 up to {self.max_k1:.6g}, k2 up to {self.max_k2:.6g}")
        kinds = sorted({b.kind for b in self.boundaries})
        lines.append(f"  boundaries: {', '.join(kinds) if kinds else 'none'}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (lists and floats only)."""
        parts = shapely.get_parts(self.geometry)
        return {
            "bounds": [list(self.bounds[0]), list(self.bounds[1])],
            "decay": self.decay,
            "damping": self.damping,
            "is_empty": self.is_empty,
            "area": self.area,
            "max_k1": self.max_k1,
            "max_k2": self.max_k2,
            "polygons": [np.asarray(g.exterior.coords).tolist() for g in parts],
            "holes": [[np.asarray(h.coords).tolist() for h in g.interiors] for g in parts],
            "cells": [
                {"point": list(c.point), "rhp_count": c.rhp_count, "area": c.area,
                 "stable": c.stable}
                for c in self.cells
            ],
            "boundaries": [
                {"kind": b.kind, "contour": b.contour, "points": b.points.tolist(),
                 "omega": None if b.omega is None else
                 [float(w) if math.isfinite(w) else None for w in b.omega]}
                for b in self.boundaries
            ],
            "details": _jsonable(self.details),
        }

    def plot(self, ax: Any = None, *, labels: tuple[str, str] = ("k1", "k2")) -> Any:
        """Draw the stable region (filled) and the boundaries; return the Axes.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> r = stability_region([1, 0, 0], [0, 0, 1], [0, 1, 0], ((-1, 2), (-1, 2)))
        >>> ax = r.plot(labels=("Kp", "Kd"))
        >>> ax.get_xlabel()
        'Kp'
        """
        import matplotlib.pyplot as plt
        from matplotlib.patches import PathPatch
        from matplotlib.path import Path

        if ax is None:
            _, ax = plt.subplots()
        for i, g in enumerate(shapely.get_parts(self.geometry)):
            rings = [np.asarray(g.exterior.coords)] + [np.asarray(h.coords) for h in g.interiors]
            path = Path.make_compound_path(*[Path(r, closed=True) for r in rings])
            ax.add_patch(PathPatch(path, facecolor="tab:green", alpha=0.35, lw=0,
                                   label="stable" if i == 0 else None))
        styles = {"complex": ("tab:blue", "-"), "real": ("tab:red", "--"),
                  "infinite": ("tab:purple", ":")}
        seen: set[str] = set()
        for b in self.boundaries:
            color, ls = styles[b.kind]
            label = f"{b.kind}-root boundary" if b.kind not in seen else None
            seen.add(b.kind)
            ax.plot(b.points[:, 0], b.points[:, 1], color=color, ls=ls, lw=1.2, label=label)
        (a, bb), (c, d) = self.bounds
        ax.set_xlim(a, bb)
        ax.set_ylim(c, d)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.legend(loc="best", fontsize="small")
        return ax


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _validate(p0, p1, p2, bounds, decay, damping, n_freq, omega_max):
    polys = [coefficients(p, name) for p, name in ((p0, "p0"), (p1, "p1"), (p2, "p2"))]
    n1 = max(p.size for p in polys)
    P = np.zeros((3, n1))
    for i, p in enumerate(polys):
        P[i, n1 - p.size :] = p
    if np.all(P[:, 0] == 0.0):
        raise PolynomialError(
            "`p0, p1, p2` all have a zero leading coefficient after padding to a common "
            "length: the degree of p is undefined (strip the leading zeros)"
        )
    try:
        b1, b2 = bounds
    except (TypeError, ValueError):
        raise RegionError(f"`bounds` must be ((k1_lo, k1_hi), (k2_lo, k2_hi)), got {bounds!r}"
                          ) from None
    w1 = interval(b1, "bounds[0]", RegionError, allow_degenerate=False)
    w2 = interval(b2, "bounds[1]", RegionError, allow_degenerate=False)
    decay = finite_float(decay, "decay", RegionError)
    if decay < 0.0:
        raise RegionError(f"`decay` must be >= 0 (a decay rate sigma), got {decay!r}")
    if damping is not None:
        damping = finite_float(damping, "damping", RegionError)
        if not 0.0 < damping < 1.0:
            raise RegionError(f"`damping` must lie in the open interval (0, 1), got {damping!r}")
    if isinstance(n_freq, bool) or not isinstance(n_freq, (int, np.integer)) or n_freq < 16:
        raise RegionError(f"`n_freq` must be an integer >= 16, got {n_freq!r}")
    if omega_max is not None:
        omega_max = positive_float(omega_max, "omega_max", RegionError)
    return P, (w1, w2), decay, damping, int(n_freq), omega_max


def stability_region(
    p0: Any,
    p1: Any,
    p2: Any,
    bounds: Any,
    *,
    decay: float = 0.0,
    damping: float | None = None,
    n_freq: int = 2000,
    omega_max: float | None = None,
) -> Region:
    """Stable gains of ``p(s) = p0(s) + k1 p1(s) + k2 p2(s)`` in a window, by D-partition.

    Parameters
    ----------
    p0, p1, p2 : array_like
        Real coefficients, highest power first (``numpy.polyval`` order); padded with
        leading zeros to a common length.
    bounds : ((float, float), (float, float))
        Window ``((k1_lo, k1_hi), (k2_lo, k2_hi))``, each with ``lo < hi``.
    decay : float, optional
        ``sigma >= 0``: require every root to satisfy ``Re s < -sigma``.
    damping : float, optional
        ``zeta_min`` in (0, 1): require every root to have damping ratio
        ``-Re s / |s| >= zeta_min`` (and ``s != 0``). Combined with ``decay``, both hold.
    n_freq : int, optional
        Initial number of log-spaced frequency samples per contour; the sweep is then
        refined adaptively until consecutive boundary points near the window are at
        most 0.25 % of the window size apart.
    omega_max : float, optional
        Largest frequency swept. By default a rigorous bound is used: Fujiwara's root
        bound over the window, beyond which no member has a root, so no crossing can
        occur. If the leading coefficient can vanish in the window no such bound exists;
        the sweep then runs far (1e8 times) beyond the finite-root scale.

    Returns
    -------
    Region

    Raises
    ------
    PolynomialError
        NaN/inf coefficients, or all three leading coefficients zero.
    RegionError
        Malformed, inverted or empty ``bounds``; ``decay < 0``; ``damping`` outside
        (0, 1); ``omega_max <= 0``; ``n_freq < 16``.

    Notes
    -----
    The stable set is a union of open cells; a point is tested with one root count at
    a representative point of its cell (``robustyaw.analyses.polynomials.roots``, confirmed by
    Routh-Hurwitz for plain stability). Cells are closed by polygonizing the union of
    all boundary polylines clipped to the window and the window frame (shapely).

    Singular frequencies (the Cramer determinant vanishes) are found as real roots of
    the determinant polynomial: a pole breaks the curve (it leaves the window), a
    consistent system adds a singular line. A contour on which the equations are
    dependent at *every* frequency (e.g. an all-even family on the imaginary axis) is
    mapped as a sampled family of lines (``details["contours"][i]["degenerate"]``).
    Isolated frequencies where both ``p1`` and ``p2`` vanish on the contour (rank 0:
    the root there does not depend on the gains) add no boundary.

    ``omega_max`` bounds the contour parameter of every contour: the frequency on the
    (shifted) axis and the modulus ``r`` on a damping ray. A value below the proven
    root bound is checked: if the boundary enters the gain window between ``omega_max``
    and that bound, :class:`~robustyaw.errors.RegionError` is raised instead of
    silently truncating the boundary.

    Examples
    --------
    Third order ``s^3 + k2 s^2 + k1 s + 1`` (Routh: ``k1 k2 > 1``, ``k1, k2 > 0``):

    >>> r = stability_region([1, 0, 0, 1], [0, 0, 1, 0], [0, 1, 0, 0], ((0, 4), (0, 4)))
    >>> round(r.area, 2)      # 16 - (1 + 2 ln 4) = 12.227...
    12.23
    >>> r.contains([2.0, 0.5], [2.0, 0.5]).tolist()
    [True, False]
    """
    P, window, decay, damping, n_freq, omega_max = _validate(
        p0, p1, p2, bounds, decay, damping, n_freq, omega_max)
    (lo1, hi1), (lo2, hi2) = window
    w1, w2 = hi1 - lo1, hi2 - lo2
    # Normalised family on the unit square: k1 = lo1 + w1 x, k2 = lo2 + w2 y.
    Q = np.stack([P[0] + lo1 * P[1] + lo2 * P[2], w1 * P[1], w2 * P[2]])

    contours = [Contour("imaginary axis" if decay == 0.0 else "Re s = -sigma", -decay, 1j)]
    if damping is not None:
        theta = 0.5 * np.pi + math.asin(damping)
        contours.append(Contour("damping ray", 0.0, complex(math.cos(theta), math.sin(theta))))
    raw: list[RawCurve] = []
    details: dict[str, Any] = {"contours": []}
    n = Q.shape[1] - 1
    if n >= 1:
        for c in contours:
            curves, info = contour_curves(Q, c, n_freq, omega_max)
            raw += curves
            details["contours"].append(info)
    origins = sorted({c.origin.real for c in contours})
    for s0 in origins:
        vals = [np.polyval(Q[i], s0) for i in (1, 2, 0)]
        seg = line_segment(*vals)
        name = "s = 0" if s0 == 0.0 else "s = -sigma"
        if seg is not None and n >= 1:
            raw.append(RawCurve("real", name, seg, None))
    seg = line_segment(Q[1, 0], Q[2, 0], Q[0, 0])
    if seg is not None:
        raw.append(RawCurve("infinite", "infinity", seg, None))

    unit = box(0.0, 0.0, 1.0, 1.0)
    raw = [r for r in (_clip_line(r, unit) for r in raw) if r is not None]
    cells_geom = _polygonize(raw, unit)
    reps = np.array([g.representative_point().coords[0] for g in cells_geom]).reshape(-1, 2)
    counts = _bad_root_counts(Q, reps, decay, damping)
    stable = [g for g, k in zip(cells_geom, counts, strict=True) if k == 0]
    if len(stable) > 1:  # the cells form a coverage (shared edges, no overlaps)
        geom_unit = shapely.coverage_union_all(stable)
    else:
        geom_unit = stable[0] if stable else Polygon()
    geom_unit = shapely.make_valid(geom_unit) if not geom_unit.is_valid else geom_unit
    back = [w1, 0.0, 0.0, w2, lo1, lo2]
    geometry = affinity.affine_transform(geom_unit, back)
    if isinstance(geometry, shapely.GeometryCollection) and not isinstance(
            geometry, MultiPolygon):
        polys = [g for g in shapely.get_parts(geometry) if isinstance(g, Polygon)]
        geometry = MultiPolygon(polys) if polys else Polygon()
    cells = tuple(
        Cell((lo1 + w1 * float(p[0]), lo2 + w2 * float(p[1])), int(k), float(g.area) * w1 * w2)
        for g, p, k in zip(cells_geom, reps, counts, strict=True))
    details["coverage"] = float(sum(g.area for g in cells_geom))
    scale = np.array([w1, w2])
    offset = np.array([lo1, lo2])
    boundaries = tuple(
        BoundaryCurve(r.kind, r.contour, offset + scale * r.points, r.omega) for r in raw)
    return Region(((lo1, hi1), (lo2, hi2)), geometry, boundaries, cells, decay, damping,
                  details)


def _clip_line(r: RawCurve, unit: Polygon) -> RawCurve | None:
    """Clip a straight boundary (two points) to the window; None if it misses it."""
    if len(r.points) != 2:
        return r
    piece = LineString(r.points).intersection(unit)
    if not isinstance(piece, LineString) or piece.is_empty:
        return None
    omega = None if r.omega is None else r.omega[:2]
    return RawCurve(r.kind, r.contour, np.asarray(piece.coords), omega)


def _polygonize(raw: list[RawCurve], unit: Polygon) -> list[Polygon]:
    lines = [LineString(r.points) for r in raw if len(r.points) >= 2]
    inside = shapely.intersection(MultiLineString(lines), unit) if lines else LineString()
    parts = [g for g in shapely.get_parts(inside)
             if isinstance(g, LineString) and not g.is_empty]
    try:
        noded = shapely.node(MultiLineString(parts + [unit.exterior]))
    except shapely.errors.GEOSException:  # floating noding failed: snap-round to a grid
        noded = shapely.union_all(parts + [unit.exterior], grid_size=_GRID)
    faces = shapely.polygonize(list(shapely.get_parts(noded)))
    return [g for g in shapely.get_parts(faces) if g.area > _MIN_CELL]


def _bad_root_counts(Q: np.ndarray, pts: np.ndarray, decay: float,
                     damping: float | None) -> np.ndarray:
    """Number of roots outside D at each normalised point (batched)."""
    if pts.size == 0:
        return np.zeros(0, dtype=int)
    c = Q[0] + pts[:, :1] * Q[1] + pts[:, 1:] * Q[2]
    # A representative point on a vanishing leading coefficient (degree drop) cannot
    # occur for a proper cell; if round-off puts one there, call the cell unstable.
    degenerate = np.abs(c[:, 0]) <= 1e-13 * np.max(np.abs(Q[:, 0]))
    c[degenerate] = 0.0
    c[degenerate, 0] = 1.0
    r = roots(c)
    bad = r.real >= -decay
    if damping is not None:
        bad |= -r.real < damping * np.abs(r)
    count = np.sum(bad, axis=-1)
    if decay == 0.0:  # exact zero constant term etc.: let Routh-Hurwitz overrule
        count = np.where((count == 0) & ~hurwitz_stable(c), 1, count)
    return np.where(degenerate, Q.shape[1], count)  # degree drop on the cell: unstable

"""The sampled gain region of the yaw PD loop (an outer estimate, sampled evidence).

The intersection of the D-partition stability regions of a dense sample of the family:
a grid of ``n_actuator`` values per steering-machine parameter (the box vertices and
points on every edge) times ``n_times`` instants of the burn window plus the two
instants where ``a_psidelta`` is extreme. Since ``a`` enters only through
``b (Kp + Kd s)`` with ``b = -a > 0``, the region of member ``(theta, b)`` is the region
of ``(theta, b = 1)`` scaled by ``1/b`` in both gains: one D-partition per actuator
sample, scaled exactly. :class:`RegionResolution` holds the resolutions of both the
sampled and the certified region (:mod:`robustyaw.region.gain_region`).

References
----------
Source paper, section 5 (D-partition, eq. 19; Figs. 12-14), see ``docs/model.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry import box as shapely_box
from shapely.geometry.polygon import orient

from robustyaw.analyses.dpartition import Region, stability_region
from robustyaw.errors import RegionError
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import MAX_BOXES, RefinementBudget
from robustyaw.region.window import window_edges_reached
from robustyaw.validation import scalar_or_array

__all__ = ["RegionResolution", "BoundaryStretch", "SampledRegion", "sampled_region"]


@dataclass(frozen=True)
class RegionResolution:
    """How finely the region is computed.

    Parameters
    ----------
    n_actuator : int
        Values per steering-machine parameter in the sample grid (``n**3`` samples,
        vertices and edge points included).
    n_times : int
        Uniform instants of the burn window (the two instants of extreme
        ``a_psidelta`` are added).
    n_freq : int
        Initial frequency samples of each D-partition sweep.
    grid : (int, int)
        Initial cell grid (Kp, Kd) over the sampled region's bounding box.
    max_depth : int
        Most quadtree refinements below the initial grid.
    target : float
        Stop refining when the undecided share of the sampled area is at most this.
    max_boxes : int
        Work budget of the certified search: boxes evaluated by the oracle
        (:class:`~robustyaw.region.certified.RefinementBudget`); a budget stop is
        reported as such.
    time_limit : float or None
        Optional wall-clock limit (s), an explicit opt-in; a stop by it is reported as
        machine-dependent. ``None`` (default): none.
    oracle : {"exact", "bernstein"}
        Bounds of the certified engine: the yaw family's exact minimisation over the
        actuator box (fast) or the generic Bernstein bounds any family can use.
    recheck : {"float", "rigorous", "none"}
        Re-verification of every certificate before the region is returned (ball
        arithmetic with ``"rigorous"``; about 60 us per stored box).
    n_boundary_samples : int
        Points along the sampled boundary used to label the active members.
    """

    n_actuator: int = 5
    n_times: int = 17
    n_freq: int = 500
    grid: tuple[int, int] = (16, 16)
    max_depth: int = 9
    target: float = 0.01
    max_boxes: int = MAX_BOXES
    time_limit: float | None = None
    oracle: str = "exact"
    recheck: str = "float"
    n_boundary_samples: int = 400

    def __post_init__(self) -> None:
        for name in ("n_actuator", "n_times"):
            if int(getattr(self, name)) < 2:
                raise RegionError(f"`{name}` must be >= 2, got {getattr(self, name)!r}")
        if int(self.n_freq) < 10:
            raise RegionError(f"`n_freq` must be >= 10, got {self.n_freq!r}")
        if self.oracle not in ("exact", "bernstein"):
            raise RegionError("`oracle` must be one of 'exact', 'bernstein', "
                              f"got {self.oracle!r}")
        if self.recheck not in ("float", "rigorous", "none"):
            raise RegionError("`recheck` must be one of 'float', 'rigorous', 'none', "
                              f"got {self.recheck!r}")
        if int(self.n_boundary_samples) < 10:
            raise RegionError(
                f"`n_boundary_samples` must be >= 10, got {self.n_boundary_samples!r}")
        self.budget()  # validates grid, max_depth, target, max_boxes, time_limit

    def budget(self) -> RefinementBudget:
        """The refinement target and limits."""
        return RefinementBudget(target=self.target, max_boxes=self.max_boxes,
                                max_depth=self.max_depth, grid=tuple(self.grid),
                                time_limit=self.time_limit)

    def to_dict(self) -> dict[str, Any]:
        """Plain data."""
        return {"n_actuator": self.n_actuator, "n_times": self.n_times,
                "n_freq": self.n_freq, "grid": list(self.grid), "max_depth": self.max_depth,
                "target": self.target, "max_boxes": self.max_boxes,
                "time_limit_s": self.time_limit,
                "oracle": self.oracle, "recheck": self.recheck,
                "n_boundary_samples": self.n_boundary_samples}


@dataclass(frozen=True, eq=False)
class BoundaryStretch:
    """A stretch of the sampled region's boundary and what shapes it.

    ``kind``: ``"member"`` (one sampled member's D-partition boundary; ``member``
    gives ``t``, ``tau1``, ``tau2``, ``zeta``), ``"shared"`` (a wall every member
    shares, e.g. the real-root boundary Kp = 0) or ``"window"`` (the gain window's
    frame). ``points`` (N, 2) are boundary samples, ``length`` their polyline length.
    """

    kind: str
    member: dict[str, float] | None
    points: np.ndarray
    length: float

    def label(self) -> str:
        """Short text for plots."""
        if self.member is None:
            return self.kind
        m = self.member
        return (f"t={m['t']:.3g}, tau1={m['tau1']:.3g}, tau2={m['tau2']:.3g}, "
                f"zeta={m['zeta']:.3g}")


@dataclass(frozen=True, eq=False)
class SampledRegion:
    """Intersection of the sampled members' stability regions (outer estimate).

    Attributes
    ----------
    geometry : shapely geometry
        The region in the (Kp, Kd) plane.
    members : numpy.ndarray, shape (M, 5)
        Sampled members ``(t, tau1, tau2, zeta, b)`` with ``b = -a_psidelta`` (equal
        to ``-a_psidelta(t)`` unless the scenario has a relative error on it).
    stretches : tuple of BoundaryStretch
        The boundary, labelled by the member active along each stretch.
    provenance : str
        ``"sampled evidence, not proof"``.
    """

    geometry: Any
    members: np.ndarray
    stretches: tuple[BoundaryStretch, ...]
    provenance: str = "sampled evidence, not proof"
    details: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        shapely.prepare(self.geometry)

    @property
    def area(self) -> float:
        """Area in the gain plane."""
        return float(self.geometry.area)

    @property
    def polygons(self) -> list[np.ndarray]:
        """Exterior rings as (N, 2) arrays."""
        return [np.asarray(g.exterior.coords) for g in shapely.get_parts(self.geometry)
                if isinstance(g, Polygon) and not g.is_empty]

    @property
    def max_kp(self) -> float:
        """Largest Kp of the region."""
        return float(self.geometry.bounds[2])

    @property
    def max_kd(self) -> float:
        """Largest Kd of the region."""
        return float(self.geometry.bounds[3])

    def contains(self, kp, kd) -> np.ndarray | bool:
        """Vectorised membership (interior; broadcast); a ``bool`` for scalar gains."""
        x, y = np.broadcast_arrays(np.asarray(kp, dtype=float), np.asarray(kd, dtype=float))
        return scalar_or_array(np.asarray(shapely.contains_xy(self.geometry, x.ravel(),
                                                              y.ravel()),
                                          dtype=bool).reshape(x.shape))

    def summary(self) -> str:
        """A short human-readable account."""
        return (f"sampled region ({self.provenance}): area {self.area:.4g}, Kp up to "
                f"{self.max_kp:.4g}, Kd up to {self.max_kd:.4g}, "
                f"{self.members.shape[0]} members, {len(self.stretches)} boundary stretches")

    def plot(self, ax: Any = None, **fill_kwargs) -> Any:
        """Fill the sampled region; return the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        kw = {"color": "tab:blue", "alpha": 0.2, **fill_kwargs}
        for i, p in enumerate(self.polygons):
            ax.fill(p[:, 0], p[:, 1], label="sampled (evidence, not proof)" if i == 0 else None,
                    **kw)
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        return ax

    def worst_members(self) -> list[dict[str, Any]]:
        """Members shaping the boundary, by share of the boundary length (largest first)."""
        agg: dict[tuple, float] = {}
        total = sum(s.length for s in self.stretches) or 1.0
        for s in self.stretches:
            if s.member is None:
                continue
            key = tuple(s.member[k] for k in ("t", "tau1", "tau2", "zeta"))
            agg[key] = agg.get(key, 0.0) + s.length
        box = self.details.get("box", {})
        out = []
        for key, length in sorted(agg.items(), key=lambda kv: -kv[1]):
            m = dict(zip(("t", "tau1", "tau2", "zeta"), key, strict=True))
            where = {}
            for k in ("t", "tau1", "tau2", "zeta"):
                lo, hi = box.get(k, (np.nan, np.nan))
                where[k] = "lo" if np.isclose(m[k], lo) else "hi" if np.isclose(m[k], hi) \
                    else "interior"
            vertex = all(where[k] != "interior" for k in ("tau1", "tau2", "zeta"))
            out.append({"member": m, "position": where, "actuator_vertex": vertex,
                        "boundary_share": length / total})
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "provenance": self.provenance,
            "area": self.area,
            "max_kp": self.max_kp,
            "max_kd": self.max_kd,
            "n_members": int(self.members.shape[0]),
            "polygons": [p.tolist() for p in self.polygons],
            "stretches": [{"kind": s.kind, "member": s.member, "length": s.length,
                           "points": s.points.tolist()} for s in self.stretches],
            "worst_members": self.worst_members(),
        }


def _sample_members(scenario: Scenario, res: RegionResolution):
    params = actuator_samples(scenario.tau1, scenario.tau2, scenario.zeta, kind="grid",
                              n=res.n_actuator)
    t0, t1 = scenario.t
    times = np.linspace(t0, t1, res.n_times)
    dense = np.linspace(t0, t1, 4001)
    a = scenario.vehicle.a_psidelta(dense)
    times = np.unique(np.r_[times, dense[np.argmin(a)], dense[np.argmax(a)]])
    e = scenario.a_rel_error
    a_t = np.asarray(scenario.vehicle.a_psidelta(times), dtype=float)
    b = -a_t
    if e > 0:  # the relative error widens every instant's a to [a (1 + e), a (1 - e)]
        times = np.r_[times, times]
        b = np.r_[b * (1 + e), b * (1 - e)]
    return params, times, b


def sampled_region(scenario: Scenario, resolution: RegionResolution | None = None,
                   progress: Callable[[str, int, int], None] | None = None) -> SampledRegion:
    """Intersection of the D-partition regions of the sampled members (outer estimate).

    Examples
    --------
    >>> sc = Scenario(tau1=(0.001, 0.001), tau2=(0.02, 0.02), zeta=(0.4, 0.4), t=(0.6, 0.6))
    >>> r = sampled_region(sc, RegionResolution(n_actuator=2, n_times=2))
    >>> bool(r.contains(1.33, 0.2)), bool(r.contains(1.33, 5.0))
    (True, False)
    """
    res = resolution or RegionResolution()
    if not isinstance(scenario, Scenario):
        raise RegionError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
    params, times, b = _sample_members(scenario, res)
    (p_lo, p_hi), (d_lo, d_hi) = scenario.kp_range, scenario.kd_range
    bmin, bmax = float(b.min()), float(b.max())
    def padded(lo: float, hi: float) -> tuple[float, float]:  # 0.1 % outwards
        return lo - 1e-3 * abs(lo), hi + 1e-3 * abs(hi)

    # the members' window in the scaled gains (k b); padded outwards, so that the
    # region reaches the window's own edges after scaling back (a lower bound > 0
    # scaled by 1.001 once left a sliver of the window out)
    win1 = (padded(min(p_lo * bmin, p_lo * bmax), max(p_hi * bmin, p_hi * bmax)),
            padded(min(d_lo * bmin, d_lo * bmax), max(d_hi * bmin, d_hi * bmax)))
    window = shapely_box(p_lo, d_lo, p_hi, d_hi)
    regions: list[Region] = []
    for i, th in enumerate(params):
        p0, p1, p2 = characteristic_coefficients(th[0], th[1], th[2], -1.0)
        regions.append(stability_region(p0, p1, p2, win1, n_freq=res.n_freq))
        if progress is not None:
            progress("sampled", i + 1, len(params))
    ub = np.unique(b)
    # Scale every (sample, b) copy at once: coordinates divided by b (exact).
    base = np.array([r.geometry for r in regions for _ in ub], dtype=object)
    coords, idx = shapely.get_coordinates(base, return_index=True)
    scaled = shapely.set_coordinates(base.copy(), coords / np.tile(ub, len(regions))[idx, None])
    scaled = shapely.intersection(scaled, window).reshape(len(regions), ub.size)
    geom = shapely.intersection_all([shapely.intersection_all(row) for row in scaled])
    geom = shapely.make_valid(geom) if not geom.is_valid else geom
    polys = [g for g in shapely.get_parts(geom) if isinstance(g, Polygon) and g.area > 0]
    geom = shapely.MultiPolygon(polys) if len(polys) > 1 else (polys[0] if polys else Polygon())
    members = np.array([[t, *th, bb] for t, bb in zip(times, b, strict=True) for th in params])
    b_of_t = dict(zip(np.round(b, 12), times, strict=True))
    stretches = _label_boundary(geom, regions, params, ub, b_of_t, scenario, res)
    box = {"t": scenario.t, "tau1": scenario.tau1, "tau2": scenario.tau2, "zeta": scenario.zeta}
    details = {"n_actuator_samples": int(len(params)), "instants": times.tolist(),
               "b_values": ub.tolist(), "box": box,
               "window_edges_reached": window_edges_reached(geom, scenario.kp_range,
                                                            scenario.kd_range)}
    return SampledRegion(geom, members, stretches, details=details)


def _label_boundary(geom, regions, params, bvals, b_of_t, scenario, res):
    """Label boundary samples by the member whose D-partition wall passes there."""
    parts = [orient(g, 1.0) for g in shapely.get_parts(geom)
             if isinstance(g, Polygon) and not g.is_empty]  # an empty region has one empty part
    if not parts:
        return ()
    (p_lo, p_hi), (d_lo, d_hi) = scenario.kp_range, scenario.kd_range
    scale = np.array([p_hi - p_lo, d_hi - d_lo])
    total = sum(p.exterior.length for p in parts)
    out = []
    for poly in parts:
        ring = poly.exterior
        n = max(8, int(res.n_boundary_samples * ring.length / total))
        pts = shapely.get_coordinates(
            shapely.line_interpolate_point(ring, np.linspace(0, ring.length, n, endpoint=False)))
        u = pts / scale
        tang = np.roll(u, -1, axis=0) - np.roll(u, 1, axis=0)
        nrm = np.stack([tang[:, 1], -tang[:, 0]], 1)
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
        eps = 2e-3
        p_out = (u + eps * nrm) * scale
        p_in = (u - eps * nrm) * scale
        outside = np.zeros((len(regions), bvals.size, n), dtype=bool)
        inside_in = np.zeros_like(outside)
        for i, r in enumerate(regions):
            xo, yo = bvals[:, None] * p_out[:, 0], bvals[:, None] * p_out[:, 1]
            xi, yi = bvals[:, None] * p_in[:, 0], bvals[:, None] * p_in[:, 1]
            outside[i] = ~shapely.contains_xy(r.geometry, xo, yo)
            inside_in[i] = shapely.contains_xy(r.geometry, xi, yi)
        n_members = len(regions) * bvals.size
        n_out = outside.reshape(n_members, n).sum(axis=0)
        cand = (outside & inside_in).reshape(n_members, n)
        labels = np.full(n, -1)
        for k in range(n):
            if n_out[k] == 0:
                labels[k] = -1  # window frame
            elif n_out[k] > 0.9 * n_members:
                labels[k] = -2  # shared wall
            else:
                idx = np.flatnonzero(cand[:, k])
                if idx.size == 0:
                    idx = np.flatnonzero(outside.reshape(n_members, n)[:, k])
                if idx.size == 1:
                    labels[k] = idx[0]
                    continue
                ii, jj = np.divmod(idx, bvals.size)
                bnd = np.array([regions[i].geometry.boundary for i in ii])
                d = shapely.distance(bnd, shapely.points(bvals[jj] * pts[k, 0],
                                                         bvals[jj] * pts[k, 1])) / bvals[jj]
                labels[k] = idx[int(np.argmin(d))]
        # run-length encode (the ring is closed: rotate to start at a label change)
        change = np.flatnonzero(labels != np.roll(labels, 1))
        start = int(change[0]) if change.size else 0
        labels = np.roll(labels, -start)
        pts_r = np.roll(pts, -start, axis=0)
        bounds = np.r_[np.flatnonzero(np.diff(labels)) + 1, n]
        s0 = 0
        for s1 in bounds:
            lab = int(labels[s0])
            seg = pts_r[s0:min(s1 + 1, n)]
            length = float(np.sum(np.linalg.norm(np.diff(seg, axis=0), axis=1)))
            if lab >= 0:
                i, j = divmod(lab, bvals.size)
                t = float(b_of_t.get(round(float(bvals[j]), 12), np.nan))
                member = {"t": t, "tau1": float(params[i, 0]), "tau2": float(params[i, 1]),
                          "zeta": float(params[i, 2]), "b": float(bvals[j])}
                out.append(BoundaryStretch("member", member, seg, length))
            else:
                out.append(BoundaryStretch("window" if lab == -1 else "shared", None, seg,
                                           length))
            s0 = s1
    return tuple(out)

"""The robust gain region of the yaw PD loop: sampled candidate and certified part.

Two answers, with their provenance kept apart:

- ``sampled``: the intersection of the D-partition stability regions of a dense
  sample of the family (a grid of ``n_actuator`` values per steering-machine
  parameter, which contains the box vertices and points on every edge, times
  ``n_times`` instants of the burn window plus the two instants where
  ``a_psidelta`` is extreme). An *outer* estimate: sampled evidence, not proof.
  Since ``a`` enters only through ``b (Kp + Kd s)`` with ``b = -a > 0``, the region
  of member ``(theta, b)`` is the region of ``(theta, b = 1)`` scaled by ``1/b`` in
  both gains: one D-partition per actuator sample, scaled exactly.
- ``certified``: a union of gain cells, each proven robustly stable for the whole
  actuator box and every ``a`` of the continuous burn window by the value-set test
  (:mod:`robustyaw.region.certified`): a proof, re-checkable with
  ``certified.verify_all()``.

With a loop delay in the scenario (``loop_delay = [T_lo, T_hi]``) the certified part is
proven for the delayed family ``s^2 D(s) + b exp(-sT)(Kp + Kd s)`` and every delay in
``[0, T_hi]`` (which covers the scenario's interval; :mod:`robustyaw.region.
yaw_delay_oracle`), and ``delayed_sampled`` is the sampled region of that delayed family
(:mod:`robustyaw.region.yaw_delay_region`), the outer estimate it is compared with.

References
----------
Source paper, section 5 (D-partition, eq. 19; Figs. 12-14), see ``docs/model.md``;
Barmish 1994 (zero exclusion, mapping theorem); ``docs/engine.md`` (the certified
engine).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry import box as shapely_box
from shapely.geometry.polygon import orient

from robustyaw.analyses.dpartition import Region, stability_region
from robustyaw.analyses.verification import VerificationReport
from robustyaw.errors import RegionError
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients
from robustyaw.family.yaw import YawFamily, yaw_family_for
from robustyaw.model.published import PAPER_GAINS
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import (
    MAX_BOXES,
    CertifiedRegion,
    RefinementBudget,
    certified_region,
)
from robustyaw.region.engine import EngineSettings
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.region.window import window_edges_reached
from robustyaw.region.yaw_oracle import YawOracle
from robustyaw.validation import scalar_or_array

__all__ = [
    "RegionResolution",
    "BoundaryStretch",
    "SampledRegion",
    "GainRegion",
    "sampled_region",
    "robust_gain_region",
    "PAPER_GAINS",
]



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


@dataclass(frozen=True, eq=False)
class GainRegion:
    """The robust gain region: sampled outer estimate and certified inner part.

    Attributes
    ----------
    scenario : Scenario
    sampled : SampledRegion
        Sampled evidence, not proof (outer estimate).
    certified : CertifiedRegion
        Proven for the whole box and burn window (inner part).
    resolution : RegionResolution
    timings : dict
        Wall-clock seconds per stage (``sampled``, ``certified``, ``total``) and
        process CPU seconds (``sampled_cpu``, ``certified_cpu``).
    delayed_sampled : shapely geometry or None
        With a loop delay: the sampled region of the delayed family over ``[0, T_hi]``
        (evidence, outer estimate of the delayed region); None otherwise.
    """

    scenario: Scenario
    sampled: SampledRegion
    certified: CertifiedRegion
    resolution: RegionResolution
    timings: dict[str, float]
    delayed_sampled: Any = None

    @property
    def sampled_area(self) -> float:
        """Area of the sampled region the certified part is compared with (the delayed
        one when the scenario has a loop delay)."""
        return self.sampled.area if self.delayed_sampled is None else \
            float(self.delayed_sampled.area)

    @property
    def conservatism(self) -> float:
        """``certified.area / sampled_area`` (1 means nothing lost to the proof)."""
        a = self.sampled_area
        return self.certified.area / a if a > 0 else float("nan")

    def claim_family(self):
        """The family the certified part is claimed for: the scenario's yaw family, with
        its loop delay when it has one (:func:`robustyaw.family.yaw.yaw_family_for`)."""
        return yaw_family_for(self.scenario)

    def verify(self, *, rigorous: bool = False, jobs: int = 1) -> VerificationReport:
        """Re-check the certified part against the scenario's own family (its actuator box,
        b range and loop delay): :meth:`CertifiedRegion.verify` with it as the claim."""
        return self.certified.verify(rigorous=rigorous, jobs=jobs,
                                     family=self.claim_family())

    @property
    def worst_members(self) -> list[dict[str, Any]]:
        """Members of the box and instants of the burn that shape the sampled boundary."""
        return self.sampled.worst_members()

    def summary(self) -> str:
        """A short human-readable account."""
        kp, kd = PAPER_GAINS
        lines = [
            f"Robust gain region for {self.scenario.name!r} "
            f"(digest {self.scenario.digest()[:12]})",
            f"  sampled ({self.sampled.provenance}): area {self.sampled.area:.4g}, "
            f"Kp up to {self.sampled.max_kp:.4g}, Kd up to {self.sampled.max_kd:.4g}, "
            f"{self.sampled.members.shape[0]} members, {self.timings['sampled']:.2f} s",
            f"  certified (proof): area {self.certified.area:.4g} in "
            f"{self.certified.cells.shape[0]} cells, {self.timings['certified']:.2f} s",
            *([] if self.delayed_sampled is None else [
                f"  loop delay {list(self.scenario.loop_delay)} s: certified for every "
                f"delay in [0, {self.scenario.loop_delay[1]:g}] s; sampled delayed region "
                f"area {self.sampled_area:.4g}"]),
            f"  certified / sampled: {100 * self.conservatism:.2f} %",
            f"  paper gains ({kp}, {kd}): certified {bool(self.certified.contains(kp, kd))}",
        ]
        for w in self.worst_members[:3]:
            m = w["member"]
            lines.append(f"  shaping member: t={m['t']:.3g} s tau1={m['tau1']:.3g} "
                         f"tau2={m['tau2']:.3g} zeta={m['zeta']:.3g} "
                         f"({100 * w['boundary_share']:.0f} % of the boundary)")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (polygons as lists)."""
        cert = self.certified.to_dict()
        cert.pop("cells", None)
        return {
            "scenario": self.scenario.to_dict(),
            "scenario_digest": self.scenario.digest(),
            "resolution": self.resolution.to_dict(),
            "sampled": self.sampled.to_dict(),
            "certified": cert,
            "areas": {"sampled": self.sampled.area, "certified": self.certified.area,
                      **({} if self.delayed_sampled is None else
                         {"sampled_delayed": self.sampled_area})},
            "loop_delay_s": None if self.delayed_sampled is None else
            [0.0, float(self.scenario.loop_delay[1])],
            "conservatism": self.conservatism,
            "paper_gains": list(PAPER_GAINS),
            "paper_gains_certified": bool(self.certified.contains(*PAPER_GAINS)),
            "timings": dict(self.timings),
        }

    def plot(self, ax: Any = None, *, labels: bool = True) -> Any:
        """Sampled vs certified region, active-member labels, the paper's gains; the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 5))
        self.sampled.plot(ax)
        self.certified.plot(ax)
        if labels:
            total = sum(s.length for s in self.sampled.stretches) or 1.0
            for s in self.sampled.stretches:
                if s.kind == "member" and s.length > 0.05 * total:
                    ax.plot(s.points[:, 0], s.points[:, 1], lw=1.5)
                    mid = s.points[len(s.points) // 2]
                    ax.annotate(s.label(), mid, fontsize=6)
        ax.plot(*PAPER_GAINS, "r*", ms=10, label="paper gains (1.33, 0.2)")
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        ax.set_title(f"certified / sampled = {100 * self.conservatism:.1f} %")
        ax.legend(loc="lower right", fontsize=7)
        return ax


def robust_gain_region(
    scenario: Scenario,
    *,
    resolution: RegionResolution | None = None,
    settings: EngineSettings | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> GainRegion:
    """Compute the sampled and the certified robust gain regions of a scenario.

    Parameters
    ----------
    scenario : Scenario
    resolution : RegionResolution, optional
    progress : callable(stage, done, total), optional
        Called after each D-partition ("sampled") and quadtree level ("certified").

    Examples
    --------
    >>> sc = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4),
    ...               t=(0.55, 0.6), kp_range=(0.0, 10.0), kd_range=(0.0, 1.0))
    >>> g = robust_gain_region(sc, resolution=RegionResolution(
    ...     n_actuator=2, n_times=3, grid=(8, 8), max_depth=3))
    >>> bool(g.certified.contains(1.33, 0.2)), g.conservatism > 0.8
    (True, True)
    """
    res = resolution or RegionResolution()
    if not isinstance(scenario, Scenario):
        raise RegionError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
    t0, c0 = time.perf_counter(), time.process_time()
    sampled = sampled_region(scenario, res, progress)
    geom = sampled.geometry
    delayed = None
    if scenario.loop_delay is None:
        family = YawFamily.from_scenario(scenario)
        oracle = YawOracle(family) if res.oracle == "exact" else BernsteinOracle(family)
    else:     # proven for every delay in [0, T_hi] (the zero-delay member is the stable one)
        from robustyaw.region.yaw_delay_region import delayed_problem

        _, oracle, delayed = delayed_problem(scenario, exact=res.oracle == "exact")
        geom = delayed = shapely.intersection(geom, delayed)
    t1, c1 = time.perf_counter(), time.process_time()

    def level_progress(info):
        if progress is not None:
            progress("certified", info["depth"] + 1, info["max_depth"] + 1)

    certified = certified_region(oracle, (scenario.kp_range, scenario.kd_range),
                                 sampled=geom, budget=res.budget(),
                                 settings=settings, progress=level_progress,
                                 recheck=res.recheck)
    t2, c2 = time.perf_counter(), time.process_time()
    timings = {"sampled": t1 - t0, "certified": t2 - t1, "total": t2 - t0,
               "sampled_cpu": c1 - c0, "certified_cpu": c2 - c1}
    return GainRegion(scenario, sampled, certified, res, timings, delayed)


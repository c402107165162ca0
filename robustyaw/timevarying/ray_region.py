"""Gain region that keeps the time-varying guarantee, *estimated* by ray bisection.

Labelled evidence, not a proof of the region: the proven time-varying region is
:func:`robustyaw.timevarying.cell_region.time_varying_gain_region` (a union of cells,
one LMI certificate each).

From a certified interior gain point, rays in the gain window; on each, bisection for
the farthest gain pair that :func:`robustyaw.timevarying.certify.time_varying_certificate`
certifies. Only the tested points are certified; the polygon through the ray
endpoints is an estimated boundary (it assumes the certified set is an interval along
each ray, which is not proven). Compared with a frozen-time region when one is given.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.errors import RegionError
from robustyaw.model.vehicle import Vehicle
from robustyaw.timevarying.certify import DEFAULT_BOX, DEFAULT_T, Progress, time_varying_certificate
from robustyaw.validation import finite_float, interval

__all__ = ["RayRegionEstimate", "time_varying_region"]


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class RayRegionEstimate:
    """Gain region keeping the time-varying guarantee, estimated along rays.

    Only the points in ``certified_points`` are proven (each by a
    :class:`TimeVaryingResult`). The polygon through the ray endpoints is an
    *estimated* boundary: it assumes that along each ray from ``centre`` the
    certified set is an interval (monotone), which is not proven.

    Attributes
    ----------
    centre : (float, float)
        Certified interior point (Kp, Kd) the rays start from.
    angles : numpy.ndarray, shape (n_rays,)
        Ray directions (rad) in the gain window normalised to a unit square.
    endpoints : numpy.ndarray, shape (n_rays, 2)
        Farthest certified (Kp, Kd) found on each ray.
    certified_points, rejected_points : tuple of (float, float)
        Every gain pair tested, by outcome.
    gain_window : ((float, float), (float, float))
    frozen_area, estimated_area : float or None
        Areas of the frozen-time region (when given as a polygon) and of the
        estimated polygon.
    endpoints_in_frozen : numpy.ndarray of bool or None
        Whether each endpoint lies in the frozen-time region (it must: frozen
        members are admissible constant variations).
    elapsed : float
    """

    centre: tuple[float, float]
    angles: np.ndarray
    endpoints: np.ndarray
    certified_points: tuple[tuple[float, float], ...]
    rejected_points: tuple[tuple[float, float], ...]
    gain_window: tuple[tuple[float, float], tuple[float, float]]
    frozen_area: float | None = None
    estimated_area: float = 0.0
    endpoints_in_frozen: np.ndarray | None = None
    elapsed: float = 0.0

    @property
    def polygon(self):
        """Shapely polygon of the ray endpoints (estimated boundary, not proven)."""
        from shapely.geometry import Polygon

        return Polygon(self.endpoints)

    @property
    def area_ratio(self) -> float | None:
        """Estimated time-varying area over frozen-time area (None without a frozen polygon)."""
        if self.frozen_area is None or self.frozen_area <= 0:
            return None
        return self.estimated_area / self.frozen_area

    def summary(self) -> str:
        """Readable account."""
        lines = [
            f"Ray estimate (evidence, not proof) of the time-varying gain region from "
            f"centre Kp={self.centre[0]:g}, Kd={self.centre[1]:g}: "
            f"{len(self.angles)} rays, {len(self.certified_points)} certified and "
            f"{len(self.rejected_points)} rejected gain pairs in {self.elapsed:.3g} s",
            f"  estimated area (monotone along rays, not proven) {self.estimated_area:.4g}",
            f"  Kp up to {self.endpoints[:, 0].max():.4g}, "
            f"Kd up to {self.endpoints[:, 1].max():.4g} (certified points)",
        ]
        if self.area_ratio is not None:
            lines.append(f"  frozen-time area {self.frozen_area:.4g}: ratio {self.area_ratio:.3f}")
        if self.endpoints_in_frozen is not None:
            lines.append(f"  endpoints inside the frozen-time region: "
                         f"{int(self.endpoints_in_frozen.sum())}/{len(self.endpoints)}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "centre": list(self.centre),
            "angles": self.angles.tolist(),
            "endpoints": self.endpoints.tolist(),
            "boundary_status": "estimated (monotone along rays assumed)",
            "certified_points": [list(p) for p in self.certified_points],
            "rejected_points": [list(p) for p in self.rejected_points],
            "gain_window": [list(w) for w in self.gain_window],
            "frozen_area": self.frozen_area,
            "estimated_area": self.estimated_area,
            "area_ratio": self.area_ratio,
            "endpoints_in_frozen": None if self.endpoints_in_frozen is None
            else self.endpoints_in_frozen.tolist(),
            "elapsed": self.elapsed,
        }

    def plot(self, ax=None, frozen_region=None):
        """Estimated polygon, certified (green) and rejected (red) points."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        if frozen_region is not None and hasattr(frozen_region, "exterior"):
            x, y = frozen_region.exterior.xy
            ax.plot(x, y, "k--", lw=1, label="frozen-time region")
        ring = np.vstack([self.endpoints, self.endpoints[:1]])
        ax.plot(ring[:, 0], ring[:, 1], "-", color="tab:green", label="estimated boundary")
        if self.certified_points:
            c = np.array(self.certified_points)
            ax.plot(c[:, 0], c[:, 1], ".", color="tab:green", ms=3, label="certified")
        if self.rejected_points:
            r = np.array(self.rejected_points)
            ax.plot(r[:, 0], r[:, 1], "x", color="tab:red", ms=3, label="not certified")
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd")
        ax.legend(loc="best", fontsize="small")
        return ax


def _in_region(region, kp: float, kd: float) -> bool:
    """Closed membership: a shapely geometry (or an object's ``.geometry``) covers the
    point, so gains on the window edge count; otherwise ``region.contains(kp, kd)``."""
    from shapely.geometry import Point
    from shapely.geometry.base import BaseGeometry

    geom = region if isinstance(region, BaseGeometry) else getattr(region, "geometry", None)
    if isinstance(geom, BaseGeometry):
        return bool(geom.covers(Point(kp, kd)))
    return bool(np.all(region.contains(kp, kd)))


def time_varying_region(
    tau1: tuple[float, float] = DEFAULT_BOX[0],
    tau2: tuple[float, float] = DEFAULT_BOX[1],
    zeta: tuple[float, float] = DEFAULT_BOX[2],
    t: tuple[float, float] = DEFAULT_T,
    *,
    scenario: Any = None,
    vehicle: Vehicle | None = None,
    centre: tuple[float, float] = (2.0, 1.0),
    n_rays: int = 24,
    n_bisect: int = 5,
    gain_window: tuple[tuple[float, float], tuple[float, float]] = ((0.0, 70.0), (0.0, 3.0)),
    frozen_region: Any = None,
    max_depth: int = 2,
    max_boxes: int = 8,
    eps: float = 1e-6,
    progress: Progress = None,
) -> RayRegionEstimate:
    """Estimate the gain region certified for the time-varying burn, by ray bisection.

    From ``centre`` (which must itself be certified), ``n_rays`` rays in the gain
    window normalised to the unit square; on each, the farthest certified point is
    found by bisection (``n_bisect`` halvings after testing the window edge). Each
    test is :func:`time_varying_certificate` with the given subdivision budget.

    Assumption (stated, not proven): along each ray the certified set is an
    interval starting at ``centre``. Only tested points are certified; the polygon
    of the endpoints is labelled an estimated boundary.

    Parameters
    ----------
    tau1, tau2, zeta, t, scenario, vehicle
        As in :func:`time_varying_certificate`.
    centre : (float, float)
        Interior (Kp, Kd) point.
    n_rays, n_bisect : int
    gain_window : ((kp_lo, kp_hi), (kd_lo, kd_hi))
    frozen_region : shapely geometry or object with ``contains(kp, kd)``, optional
        Frozen-time region to compare with (e.g. a
        :class:`robustyaw.region.gain_region.SampledRegion`; its ``geometry`` is used, closed, so
        endpoints on the gain-window edge count as inside).
    max_depth, max_boxes : int
        Subdivision budget of each test.
    progress : callable(done, total, message) or None
        Called after each ray.

    Returns
    -------
    RayRegionEstimate

    Examples
    --------
    >>> reg = time_varying_region((0.001, 0.001), (0.02, 0.02), (0.4, 0.4), centre=(5.0, 1.0),
    ...                           n_rays=3, n_bisect=1)
    >>> reg.endpoints.shape, len(reg.certified_points) >= 1
    ((3, 2), True)
    """
    if n_rays < 3 or n_bisect < 0:
        raise RegionError(f"`n_rays` must be >= 3 and `n_bisect` >= 0, got {n_rays}, {n_bisect}")
    (klo, khi) = interval(gain_window[0], "gain_window[0]", RegionError, allow_degenerate=False)
    (dlo, dhi) = interval(gain_window[1], "gain_window[1]", RegionError, allow_degenerate=False)
    ckp = finite_float(centre[0], "centre[0]", RegionError)
    ckd = finite_float(centre[1], "centre[1]", RegionError)
    if not (klo <= ckp <= khi and dlo <= ckd <= dhi):
        raise RegionError(f"`centre` {centre} lies outside `gain_window` {gain_window}")
    t0 = time.perf_counter()
    opts = dict(scenario=scenario, vehicle=vehicle, max_depth=max_depth, max_boxes=max_boxes,
                eps=eps)
    good: list[tuple[float, float]] = []
    bad: list[tuple[float, float]] = []

    def test(kp: float, kd: float) -> bool:
        ok = time_varying_certificate(kp, kd, tau1, tau2, zeta, t, **opts).certified
        (good if ok else bad).append((kp, kd))
        return ok

    if not test(ckp, ckd):
        raise RegionError(f"`centre` {centre} is not certified for the time-varying burn; "
                          "choose a certified interior point")
    wk, wd = khi - klo, dhi - dlo
    angles = np.linspace(0.0, 2 * np.pi, n_rays, endpoint=False)
    ends = np.zeros((n_rays, 2))
    for j, phi in enumerate(angles):
        ux, uy = math.cos(phi), math.sin(phi)
        smax = math.inf
        for u, c, lo, hi, w in ((ux, ckp, klo, khi, wk), (uy, ckd, dlo, dhi, wd)):
            if u > 1e-12:
                smax = min(smax, (hi - c) / (w * u))
            elif u < -1e-12:
                smax = min(smax, (lo - c) / (w * u))

        def point(s, ux=ux, uy=uy):
            return ckp + s * ux * wk, ckd + s * uy * wd

        lo_s, hi_s = 0.0, smax
        if test(*point(smax)):
            lo_s = smax
        else:
            for _ in range(n_bisect):
                mid = 0.5 * (lo_s + hi_s)
                if test(*point(mid)):
                    lo_s = mid
                else:
                    hi_s = mid
        ends[j] = point(lo_s)
        if progress is not None:
            progress(j + 1, n_rays, f"ray {j}: Kp={ends[j, 0]:.4g}, Kd={ends[j, 1]:.4g}")
    from shapely.geometry import Polygon

    est_area = float(Polygon(ends).area)
    frozen_area, inside = None, None
    if frozen_region is not None:
        inside = np.array([_in_region(frozen_region, *e) for e in ends])
        if hasattr(frozen_region, "area"):
            frozen_area = float(frozen_region.area)
    for arr in (angles, ends):
        arr.setflags(write=False)
    return RayRegionEstimate(
        (ckp, ckd), angles, ends, tuple(good), tuple(bad), ((klo, khi), (dlo, dhi)),
        frozen_area, est_area, inside, time.perf_counter() - t0,
    )

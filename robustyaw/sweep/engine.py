"""The one place where sweeps call the certified engine (and the region pipeline).

Every sweep task reaches the certified value-set test and the gain-region pipeline
through the two functions below, so that a new engine is plugged in here and nowhere
else:

- :func:`cell_certified` -- are these gain cells certified for the scenario's
  actuator box scaled by ``s`` about its centre (per cell)?
- :func:`region_summary` -- sampled and certified region of a scenario, as plain data.

Both are pure functions of their arguments (deterministic, no global state), as a
Dask task must be.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from robustyaw.errors import RegionError
from robustyaw.family.yaw import YawFamily
from robustyaw.model.published import PAPER_GAINS
from robustyaw.model.scenario import Scenario
from robustyaw.region.engine import certify_cells
from robustyaw.region.gain_region import RegionResolution, robust_gain_region
from robustyaw.region.yaw_oracle import YawOracle

__all__ = ["cell_certified", "region_summary", "scaled_box", "scale_limit"]

_ACTUATOR = ("tau1", "tau2", "zeta")


def scale_limit(scenario: Scenario, margin: float = 1e-6) -> float:
    """Largest box scaling keeping every lower bound > 0: ``(1 - margin) min c / h``.

    ``c``, ``h`` are the centre and half-width of tau1, tau2, zeta (a degenerate interval
    sets no limit; ``inf`` when all are degenerate).
    """
    limits = []
    for k in _ACTUATOR:
        lo, hi = getattr(scenario, k)
        if hi > lo:
            limits.append((lo + hi) / (hi - lo))
    return (1.0 - margin) * min(limits) if limits else float("inf")


def scaled_box(scenario: Scenario, scale: np.ndarray) -> np.ndarray:
    """Actuator intervals ``(N, 3, 2)`` scaled about their centres by ``scale`` (N,).

    Raises
    ------
    RegionError
        If a scale is negative or would make a lower bound non-positive.
    """
    s = np.asarray(scale, dtype=float).reshape(-1)
    if np.any(~np.isfinite(s)) or np.any(s < 0):
        raise RegionError(f"`scale` must be finite and >= 0, got {s[(s < 0) | ~np.isfinite(s)]}")
    out = np.empty((s.size, 3, 2))
    for j, k in enumerate(_ACTUATOR):
        lo, hi = getattr(scenario, k)
        c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
        out[:, j, 0] = c - s * h
        out[:, j, 1] = c + s * h
    if np.any(out[:, :, 0] <= 0):
        raise RegionError(f"`scale` above {scale_limit(scenario, 0.0):.6g} makes a time "
                          "constant or the damping ratio non-positive")
    return out


def cell_certified(scenario: Scenario, cells, scale) -> np.ndarray:
    """Certify gain cells for the scenario's actuator box scaled about its centre.

    Parameters
    ----------
    scenario : Scenario
        Actuator box, burn window (the exact ``b = -a_psidelta`` range is kept).
    cells : array_like, shape (N, 4)
        ``(kp_lo, kp_hi, kd_lo, kd_hi)``.
    scale : float or array_like, shape (N,)
        Box scaling per cell: ``centre +- scale * halfwidth`` for tau1, tau2, zeta.

    Returns
    -------
    numpy.ndarray of bool, shape (N,)
        True where the cell is proven robustly stable (value-set zero exclusion).

    Examples
    --------
    >>> sc = Scenario.paper()
    >>> cell_certified(sc, [[1.3, 1.36, 0.19, 0.21]], 1.0).tolist()
    [True]
    """
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    s = np.broadcast_to(np.asarray(scale, dtype=float), (cells.shape[0],))
    if cells.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    boxes = scaled_box(scenario, s)
    family = YawFamily.from_scenario(scenario)
    b = np.broadcast_to(np.asarray(scenario.b_range, dtype=float), (cells.shape[0], 1, 2))
    per_cell = np.concatenate([boxes, b], axis=1)        # (N, 4, 2): tau1, tau2, zeta, b
    passed, _ = certify_cells(YawOracle(family), cells, boxes=per_cell)
    return np.asarray(passed, dtype=bool)


def region_summary(scenario: Scenario, resolution: dict[str, Any] | None = None
                   ) -> dict[str, Any]:
    """Sampled and certified gain region of ``scenario`` as plain data.

    Keys: ``sampled_area``, ``certified_area``, ``conservatism``, extents
    ``sampled_max_kp``, ``sampled_max_kd``, ``certified_kp`` / ``certified_kd``
    (``[min, max]`` over certified cells, NaN if none), ``paper_gains_certified``,
    ``n_certified_cells``, ``sampled_polygons`` and ``certified_polygons`` (lists of
    ``[[kp, kd], ...]`` rings), ``seconds``.

    Parameters
    ----------
    resolution : dict, optional
        Keys of :class:`~robustyaw.region.gain_region.RegionResolution`.
    """
    res = dict(resolution or {})
    if "grid" in res:
        res["grid"] = tuple(res["grid"])
    region = robust_gain_region(scenario, resolution=RegionResolution(**res))
    cells = region.certified.cells
    nan2 = [float("nan"), float("nan")]
    return {
        "sampled_area": region.sampled.area,
        "certified_area": region.certified.area,
        "conservatism": region.conservatism,
        "sampled_max_kp": region.sampled.max_kp if region.sampled.area > 0 else float("nan"),
        "sampled_max_kd": region.sampled.max_kd if region.sampled.area > 0 else float("nan"),
        "certified_kp": [float(cells[:, 0].min()), float(cells[:, 1].max())] if cells.size
        else nan2,
        "certified_kd": [float(cells[:, 2].min()), float(cells[:, 3].max())] if cells.size
        else nan2,
        "paper_gains_certified": bool(region.certified.contains(*PAPER_GAINS)),
        "n_certified_cells": int(cells.shape[0]),
        "sampled_polygons": [p.tolist() for p in region.sampled.polygons],
        "certified_polygons": [p.tolist() for p in region.certified.polygons],
        "seconds": float(region.timings["total"]),
    }

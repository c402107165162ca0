"""The certified gain region: adaptive quadtree of certified cells, to a stated tightness.

Gain cells are refined where the region's boundary runs, not over the whole
window: the quadtree starts on the bounding box of the sampled region (the true
robust region lies inside it), tests every cell that meets the sampled region
with :func:`robustyaw.region.engine.certify_cells`, and splits the undecided ones
until the *undecided share* (undecided cells' area inside the sampled region over
the sampled area) meets the target, or the work budget (boxes evaluated by the
oracle) or the depth limit stops it: identical runs give identical regions. A
wall-clock limit is an explicit opt-in (``time_limit``), and a stop by it is stated
as machine-dependent. The result states which (:class:`Tightness`) and the share
achieved; a budget stop is never presented as a tight answer.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from robustyaw.analyses.claims import covers_box
from robustyaw.analyses.results import TIME_STOP
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import RegionError
from robustyaw.region.cells import area_in_cells, cell_boxes, cell_grid, cells_union, split4
from robustyaw.region.engine import CellCertificates, EngineSettings, certify_cells, verify_cells
from robustyaw.region.window import cells_disjoint, cells_well_formed
from robustyaw.validation import scalar_or_array

__all__ = ["Tightness", "RefinementBudget", "CertifiedRegion", "certified_region", "family_covers",
           "MAX_GAIN", "MAX_BOXES"]


class Tightness(enum.Enum):
    """Why the refinement stopped."""

    TARGET_MET = "target met"
    WORK_BUDGET = "work budget exhausted"
    TIME_LIMIT = TIME_STOP
    DEPTH_LIMIT = "depth limit reached"
    NO_CANDIDATE = "no sampled region to certify"


#: Largest gain magnitude a gain window may reach (the sampled region's polynomials and
#: the engine's bounds are floats: far beyond, coefficients overflow).
MAX_GAIN = 1e9

#: Default work budget of a refinement: boxes evaluated by the engine's oracle, about
#: the work the former 60 s default allowed the exact yaw oracle (about 3 us a box).
#: Runs that meet their target use far fewer (the yaw loop's wide actuator box 0.70
#: million, the paper's box 0.36 million, the suite's crane_4d 0.08 million); through
#: the slower generic Bernstein or sector bounds (up to about 0.2 ms a box) the same
#: budget is more time, but the same work on every machine.
MAX_BOXES = 20_000_000


@dataclass(frozen=True)
class RefinementBudget:
    """Target and limits of the adaptive refinement.

    Parameters
    ----------
    target : float
        Stop when the undecided share of the sampled area is at most this (0.01 = 1 %).
    max_boxes : int
        The work budget: boxes evaluated by the engine's oracle over the whole
        refinement (default :data:`MAX_BOXES`). Work, not seconds: identical runs
        certify identical cells whatever the machine's load.
    max_depth : int
        Quadtree refinements below the initial grid.
    grid : (int, int)
        Initial cells over the sampled region's bounding box.
    time_limit : float or None
        Optional wall-clock limit (s), an explicit opt-in: a stop by it is reported as
        :attr:`Tightness.TIME_LIMIT` ("stopped by time: machine-dependent"). ``None``
        (default): no time limit.
    """

    target: float = 0.01
    max_boxes: int = MAX_BOXES
    max_depth: int = 9
    grid: tuple[int, int] = (16, 16)
    time_limit: float | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.target, float | int) and 0.0 <= float(self.target) < 1.0):
            raise RegionError(f"`target` must be in [0, 1), got {self.target!r}")
        if isinstance(self.max_boxes, bool) or not isinstance(self.max_boxes, int) \
                or self.max_boxes < 1:
            raise RegionError(f"`max_boxes` must be an integer >= 1 (boxes evaluated), got "
                              f"{self.max_boxes!r}")
        if self.time_limit is not None and not (
                isinstance(self.time_limit, float | int) and not isinstance(self.time_limit, bool)
                and self.time_limit > 0 and np.isfinite(self.time_limit)):
            raise RegionError(f"`time_limit` must be None or a positive number of seconds, "
                              f"got {self.time_limit!r}")
        if isinstance(self.max_depth, bool) or not isinstance(self.max_depth, int) \
                or not 0 <= self.max_depth <= 14:
            raise RegionError(f"`max_depth` must be an integer in [0, 14], got "
                              f"{self.max_depth!r}")
        g = tuple(self.grid)
        if len(g) != 2 or any(isinstance(x, bool) or not isinstance(x, int) or not 1 <= x <= 512
                              for x in g):
            raise RegionError(f"`grid` must be two integers in [1, 512], got {self.grid!r}")


@dataclass(frozen=True, eq=False)
class CertifiedRegion:
    """A union of gain cells, each proven robustly stable over the whole parameter box.

    Attributes
    ----------
    oracle : bound oracle
        The family and the bounds the certificates were made with.
    certificates : CellCertificates
        Cells ``(k1_lo, k1_hi, k2_lo, k2_hi)`` and their stored proofs.
    geometry : shapely geometry
        Union of the cells.
    tightness : Tightness
        Why the refinement stopped.
    undecided_share : float
        Undecided area inside the sampled region over the sampled area (nan
        without a sampled region).
    details : dict
        Levels, counts, timings.
    """

    oracle: Any
    certificates: CellCertificates
    geometry: Any
    tightness: Tightness
    undecided_share: float
    details: dict

    def __post_init__(self) -> None:
        c = np.asarray(self.certificates.cells, dtype=float).reshape(-1, 4)
        if np.any(c[:, 0] > c[:, 1]) or np.any(c[:, 2] > c[:, 3]):
            bad = int(np.flatnonzero((c[:, 0] > c[:, 1]) | (c[:, 2] > c[:, 3]))[0])
            raise RegionError(f"`certificates.cells[{bad}]` = {c[bad].tolist()} is inverted "
                              f"(expected lo <= hi on both gains)")

    @property
    def cells(self) -> np.ndarray:
        """``(N, 4)`` cell bounds."""
        return self.certificates.cells

    @property
    def family(self):
        """The certified family."""
        return self.oracle.family

    @property
    def area(self) -> float:
        """Total area of the (disjoint) certified cells (a non-finite cell adds nothing)."""
        c = self.cells[cells_well_formed(self.cells)]
        return float(np.sum((c[:, 1] - c[:, 0]) * (c[:, 3] - c[:, 2])))

    @property
    def extents(self) -> dict[str, tuple[float, float] | None]:
        """Smallest and largest value of each gain over the certified cells."""
        if not self.cells.shape[0]:
            return {n: None for n in self._gain_names()}
        c = self.cells
        names = self._gain_names()
        return {names[0]: (float(c[:, 0].min()), float(c[:, 1].max())),
                names[1]: (float(c[:, 2].min()), float(c[:, 3].max()))}

    def _gain_names(self):
        g = tuple(self.family.gain_names) + ("k1", "k2")
        return g[:2]

    def interval_at(self, k2: float) -> list[tuple[float, float]]:
        """Certified intervals of ``k1`` on the line ``k2`` = const (merged, sorted)."""
        c = self.cells
        sel = (c[:, 2] <= k2) & (k2 <= c[:, 3])
        segs = sorted(zip(c[sel, 0], c[sel, 1], strict=True))
        out: list[list[float]] = []
        for a, b in segs:
            if out and a <= out[-1][1] + 1e-12 * max(1.0, abs(b)):
                out[-1][1] = max(out[-1][1], b)
            else:
                out.append([float(a), float(b)])
        return [(a, b) for a, b in out]

    @property
    def polygons(self) -> list[np.ndarray]:
        """Exterior rings of the union, as (N, 2) arrays."""
        return [np.asarray(g.exterior.coords) for g in shapely.get_parts(self.geometry)
                if not g.is_empty and hasattr(g, "exterior")]

    def contains(self, kp, kd) -> np.ndarray | bool:
        """True where ``(kp, kd)`` lies in a certified cell (closed cells; broadcast).

        A ``bool`` for scalar ``kp`` and ``kd``, a boolean array otherwise.
        """
        kp, kd = np.broadcast_arrays(np.asarray(kp, float), np.asarray(kd, float))
        fp, fd = kp.ravel(), kd.ravel()
        out = np.zeros(fp.size, dtype=bool)
        c = self.cells
        for i in range(0, fp.size, 2048):
            p, d = fp[i:i + 2048, None], fd[i:i + 2048, None]
            inside = (p >= c[:, 0]) & (p <= c[:, 1]) & (d >= c[:, 2]) & (d <= c[:, 3])
            out[i:i + 2048] = inside.any(axis=1)
        return scalar_or_array(out.reshape(kp.shape))

    def _check(self, i: int) -> None:
        if isinstance(i, bool) or not isinstance(i, int | np.integer) or \
                not 0 <= i < self.cells.shape[0]:
            raise IndexError(f"`cell_index` must be in [0, {self.cells.shape[0]}), got {i!r}")

    def claim_checks(self, family=None) -> list[Check]:
        """Does the region's proof cover its claim (and ``family``'s, when given)?

        The claim is the region's family over its whole parameter box (or ``family``:
        the same polynomials over a box the region's family box must contain). Every
        per-cell parameter box stored with the certificates must contain that box: a
        cell proven on a sub-box proves nothing for the claim. The cells must be
        finite, ordered and disjoint (:attr:`area` adds them up).
        """
        fam = self.family
        checks = []
        if family is not None:
            checks += family_covers(fam, family)
            want_lo, want_hi = np.asarray(family.lower), np.asarray(family.upper)
        else:
            want_lo, want_hi = fam.lower, fam.upper
        ok = self._boxes_cover(want_lo, want_hi)
        checks.append(Check(f"every per-cell parameter box contains the claimed box "
                            f"({int((~ok).sum())} cells do not)", 0.0 if ok.all() else math.inf,
                            0.0, bool(ok.all())))
        good = cells_well_formed(self.cells)
        n_over = cells_disjoint(self.cells) if good.all() else 0
        checks.append(Check(f"cells finite, ordered and disjoint ({int((~good).sum())} "
                            f"malformed, {n_over} overlapping pairs)",
                            0.0 if good.all() and not n_over else math.inf, 0.0,
                            bool(good.all() and not n_over)))
        return checks

    def _boxes_cover(self, lo, hi) -> np.ndarray:
        """Per cell: its member box (per-cell box, or the family's) contains ``[lo, hi]``."""
        n = self.cells.shape[0]
        b = self.certificates.boxes
        if len(lo) != self.family.n_params:       # another family's parameters
            return np.zeros(n, dtype=bool)
        if b is None:
            cover = bool(np.all(self.family.lower <= lo) and np.all(hi <= self.family.upper))
            return np.full(n, cover)
        b = np.asarray(b, dtype=float)
        if b.shape != (n, len(lo), 2):
            return np.zeros(n, dtype=bool)
        return np.all((b[:, :, 0] <= lo) & (hi <= b[:, :, 1]), axis=1)

    def verify(self, cell_index: int | None = None, *, rigorous: bool = False,
               jobs: int = 1, family=None) -> VerificationReport:
        """Re-check one cell (or, without ``cell_index``, every cell) from the stored
        certificates, no search; the report is falsy when any cell fails.

        The region's claim is checked first (:meth:`claim_checks`; ``family``: the
        family the region is used for, e.g. the scenario's), then every cell's zero
        exclusion (:func:`~robustyaw.region.engine.verify_cells`; ``rigorous``: ball
        arithmetic) with its member box held to the claim.
        """
        claim = VerificationReport.from_checks(self.claim_checks(family), rigorous=rigorous)
        if cell_index is None:
            ok = self.verify_all(rigorous=rigorous, jobs=jobs, family=family)
            which = np.arange(ok.size)
        else:
            self._check(cell_index)
            which = np.array([int(cell_index)])
            ok = self.verify_all(rigorous=rigorous, family=family, only=which)
        kind = "ball arithmetic" if rigorous else "floating point"
        checks = tuple(Check(f"cell {int(i)}: zero exclusion re-checked in {kind}",
                             0.0 if good else 1.0, 0.0, bool(good))
                       for i, good in zip(which[:200], ok[:200], strict=True))
        if not ok.size:
            return VerificationReport.failure("no certified cell to check", rigorous=rigorous)
        if not claim:
            return VerificationReport.failure(f"the region does not cover its claim: "
                                              f"{claim.reason}", rigorous=rigorous,
                                              checks=claim.checks + checks)
        if ok.all():
            return VerificationReport(True, checks or (), "", rigorous)
        bad = which[~ok]
        return VerificationReport.failure(
            f"{bad.size} of {ok.size} cell(s) failed the re-check (first: cell {int(bad[0])})",
            rigorous=rigorous, checks=checks)

    def verify_all(self, *, rigorous: bool = False, jobs: int = 1, family=None,
                   only: np.ndarray | None = None) -> np.ndarray:
        """Re-check every cell (or the cells ``only``); a bool per cell (``rigorous``: ball
        arithmetic; ``jobs``: processes). A cell passes when it is finite and ordered,
        its member box contains the claimed box (``family``'s, default the region's
        family's) and its zero exclusion re-checks."""
        fam = self.family if family is None else family
        idx = np.arange(self.cells.shape[0]) if only is None else np.asarray(only, dtype=int)
        ok = (cells_well_formed(self.cells) & self._boxes_cover(np.asarray(fam.lower),
                                                                np.asarray(fam.upper)))[idx]
        run = idx[ok]
        if run.size:
            ok[ok] = verify_cells(self.oracle, self.certificates.select(run),
                                  rigorous=rigorous, jobs=jobs)
        return ok

    def certificate(self, cell_index: int) -> dict[str, Any]:
        """The stored certificate of one cell, as plain data."""
        self._check(cell_index)
        c = self.certificates
        sel = c.cell == cell_index
        return {
            "cell": self.cells[cell_index].tolist(),
            "family": self.family.to_dict(),
            "oracle": self.oracle.name,
            "frequency_cutoff": float(c.cutoff[cell_index]),
            "codes": [bytes(c.code[j, :c.length[j]]).hex() for j in np.flatnonzero(sel)],
            "directions": [[float(x.real), float(x.imag)] for x in c.direction[sel]],
            "margins": c.margin[sel].tolist(),
        }

    def summary(self) -> str:
        """A short human-readable account."""
        c = self.certificates
        share = ("" if not np.isfinite(self.undecided_share)
                 else f", undecided {100 * self.undecided_share:.2f} % of the sampled area")
        return (f"certified region (proof, zero exclusion, {self.oracle.name} bounds): area "
                f"{self.area:.4g} in {self.cells.shape[0]} cells, {c.n_boxes} boxes; "
                f"{self.tightness.value}{share}")

    def plot(self, ax=None, **fill_kwargs):
        """Fill the certified cells' union; return the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        kw = {"color": "tab:green", "alpha": 0.55, "lw": 0, **fill_kwargs}
        for i, p in enumerate(self.polygons):
            ax.fill(p[:, 0], p[:, 1], label="certified (proof)" if i == 0 else None, **kw)
        names = self._gain_names()
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        return ax

    def to_dict(self, *, cells: bool = False) -> dict[str, Any]:
        """JSON-ready summary (``cells=True`` adds every cell's bounds)."""
        ext = self.extents
        out = {
            "area": self.area,
            "n_cells": int(self.cells.shape[0]),
            "n_boxes": self.certificates.n_boxes,
            "min_normalised_margin": self.certificates.min_margin,
            "oracle": self.oracle.name,
            "tightness": self.tightness.value,
            "undecided_share": self.undecided_share,
            "extents": {k: (list(v) if v else None) for k, v in ext.items()},
            "details": dict(self.details),
        }
        if cells:
            out["cells"] = self.cells.tolist()
        return out


def family_covers(have, want, skip: tuple[str, ...] = ()) -> list[Check]:
    """Checks that the family ``have`` (a certificate's) covers ``want`` (the claim's):
    the same polynomials in the same parameters and gains, and a box containing the
    claimed one (parameters in ``skip`` are not compared)."""
    try:
        same = (tuple(want.names) == tuple(have.names)
                and tuple(want.gain_names) == tuple(have.gain_names)
                and all(want.to_dict().get(k) == have.to_dict().get(k)
                        for k in ("p0", "p1", "p2", "delayed")))
    except (AttributeError, KeyError, TypeError):
        same = False
    checks = [Check("the certified family has the claimed polynomials, parameters and gains",
                    0.0 if same else math.inf, 0.0, bool(same))]
    if same:
        keep = [i for i, n in enumerate(have.names) if n not in skip]
        checks += covers_box("family box", [have.box[i] for i in keep],
                             [want.box[i] for i in keep], [have.names[i] for i in keep])
    return checks


def certified_region(
    oracle,
    window: tuple[tuple[float, float], tuple[float, float]],
    *,
    sampled: Any = None,
    budget: RefinementBudget | None = None,
    settings: EngineSettings | None = None,
    progress: Callable[[dict], None] | None = None,
    recheck: str = "float",
) -> CertifiedRegion:
    """Certify gain cells by adaptive quadtree refinement.

    Parameters
    ----------
    oracle : bound oracle
    window : ((k1_lo, k1_hi), (k2_lo, k2_hi))
        The gain window; the result never leaves it.
    sampled : shapely geometry, optional
        The sampled (outer) region. The quadtree starts on its bounding box and
        drops cells that miss it; without it the whole window is refined and the
        undecided share is not defined.
    budget : RefinementBudget
    settings : EngineSettings
    progress : callable(dict), optional
        Called after each level with its counts and the undecided share so far.
    recheck : {"float", "rigorous", "none"}
        Re-verify every certificate from its stored data before the region is
        returned (floats, or ball arithmetic); a cell that fails is dropped and
        counted in ``details["dropped_by_recheck"]`` (never expected).
    """
    if recheck not in ("float", "rigorous", "none"):
        raise RegionError(f"`recheck` must be 'float', 'rigorous' or 'none', got {recheck!r}")
    budget = budget or RefinementBudget()
    t_start = time.perf_counter()
    deadline = None if budget.time_limit is None else t_start + budget.time_limit
    used = 0      # boxes evaluated so far (the work budget)
    (w0, w1), (v0, v1) = window
    if not all(np.isfinite(x) and abs(x) <= MAX_GAIN for x in (w0, w1, v0, v1)) \
            or not (w0 < w1 and v0 < v1):
        raise RegionError(f"`window` must be two increasing intervals within |k| <= "
                          f"{MAX_GAIN:g}, got {window!r}")
    if sampled is not None:
        shapely.prepare(sampled)
        s_area = float(sampled.area)
    else:
        s_area = float("nan")
    if sampled is not None and (sampled.is_empty or s_area <= 0):
        return CertifiedRegion(oracle, CellCertificates.concatenate([]), shapely.Polygon(),
                               Tightness.NO_CANDIDATE, float("nan"),
                               {"levels": [], "time": 0.0})
    if sampled is not None:
        bx0, by0, bx1, by1 = sampled.bounds
        px, py = 0.02 * (bx1 - bx0), 0.02 * (by1 - by0)
        bounds = ((max(w0, bx0 - px), min(w1, bx1 + px)), (max(v0, by0 - py), min(v1, by1 + py)))
    else:
        bounds = ((w0, w1), (v0, v1))
    cells = cell_grid(bounds, budget.grid)
    in_sampled = 0.0
    s_in_bounds = float(shapely.area(shapely.intersection(
        sampled, shapely.box(bounds[0][0], bounds[1][0], bounds[0][1], bounds[1][1])))) \
        if sampled is not None else float("nan")
    parts: list[CellCertificates] = []
    levels = []
    tightness = Tightness.DEPTH_LIMIT
    share = float("nan")
    for depth in range(budget.max_depth + 1):
        if sampled is not None and cells.size:
            # a (closed) cell with a corner outside the sampled region holds a member
            # found unstable by sampling: it cannot be certified whole, only split; a
            # cell that misses the sampled region is dropped (one with its corners in
            # it meets it: only the others need the box test)
            ctr = np.ones(cells.shape[0], dtype=bool)
            for i, j in ((0, 2), (0, 3), (1, 2), (1, 3)):
                ctr &= shapely.contains_xy(sampled, cells[:, i], cells[:, j])
            hit = ctr.copy()
            if not ctr.all():
                hit[~ctr] = shapely.intersects(sampled, cell_boxes(cells[~ctr]))
            cells, ctr = cells[hit], ctr[hit]
        else:
            ctr = np.ones(cells.shape[0], dtype=bool)
        tested = cells[ctr]
        out_of_time = deadline is not None and time.perf_counter() > deadline
        if out_of_time or used >= budget.max_boxes:
            tightness = Tightness.TIME_LIMIT if out_of_time else Tightness.WORK_BUDGET
            failed = cells
            levels.append({"depth": depth, "cells": int(cells.shape[0]), "tested": 0,
                           "certified": 0})
        else:
            ok, cert = certify_cells(oracle, tested, settings=settings, deadline=deadline,
                                     max_boxes=budget.max_boxes - used)
            used += int(cert.stats.get("boxes_evaluated", 0))
            parts.append(cert)
            failed = np.concatenate([cells[~ctr], tested[~ok]])
            levels.append({"depth": depth, "cells": int(cells.shape[0]),
                           "tested": int(tested.shape[0]), "certified": int(ok.sum()),
                           "boxes_evaluated": int(cert.stats.get("boxes_evaluated", 0)),
                           "out_of_budget": int(cert.stats.get("out_of_budget", 0)),
                           "timed_out": int(cert.stats.get("timed_out", 0))})
            if cert.stats.get("out_of_budget", 0):
                tightness = Tightness.WORK_BUDGET
            if cert.stats.get("timed_out", 0):
                tightness = Tightness.TIME_LIMIT
        if sampled is not None:
            # the cells still open, those certified and those dropped (disjoint from the
            # sampled region) tile the start bounds, which hold the sampled region: the
            # undecided area is the sampled area less its certified part
            ok_cells = tested[ok] if levels[-1]["tested"] else tested[:0]
            in_sampled += area_in_cells(ok_cells, sampled)
            share = max(0.0, s_in_bounds - in_sampled) / s_area if failed.size else 0.0
            levels[-1]["undecided_share"] = share
        levels[-1]["elapsed_s"] = time.perf_counter() - t_start
        if progress is not None:
            progress(dict(levels[-1], max_depth=budget.max_depth))
        if tightness in (Tightness.WORK_BUDGET, Tightness.TIME_LIMIT):
            break
        if sampled is not None and share <= budget.target:
            tightness = Tightness.TARGET_MET
            break
        if not failed.size:
            tightness = Tightness.TARGET_MET
            break
        if depth == budget.max_depth:
            tightness = Tightness.DEPTH_LIMIT
            break
        cells = split4(failed)
    cert = CellCertificates.concatenate(parts)
    dropped = 0
    if recheck != "none" and cert.cells.shape[0]:
        t_chk = time.perf_counter()
        ok = verify_cells(oracle, cert, rigorous=recheck == "rigorous")
        dropped = int((~ok).sum())
        if dropped:
            cert = cert.select(np.flatnonzero(ok))
        recheck_s = time.perf_counter() - t_chk
    else:
        recheck_s = 0.0
    geometry = cells_union(cert.cells)
    details = {"levels": levels, "grid": list(budget.grid), "bounds": [list(b) for b in bounds],
               "target": budget.target, "max_boxes": budget.max_boxes,
               "boxes_evaluated": used, "time_limit_s": budget.time_limit,
               "max_depth": budget.max_depth, "time_s": time.perf_counter() - t_start,
               "recheck": recheck, "recheck_s": recheck_s, "dropped_by_recheck": dropped}
    return CertifiedRegion(oracle, cert, geometry, tightness, share, details)

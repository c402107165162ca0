"""The proven time-varying gain region: a union of gain cells, one LMI certificate each.

Every cell ``[Kp_lo, Kp_hi] x [Kd_lo, Kd_hi]`` of :attr:`TimeVaryingRegion.cells` carries a
:class:`~robustyaw.timevarying.gain_cell.CellCertificate`: one Lyapunov function,
affine in the gains and the actuator parameters and piecewise affine in ``a``, that
decreases along every trajectory of the burn for every gain pair of the cell, every
actuator of the scenario box (constant during the burn) and every ``a(t)`` in the
burn's range with ``|a'|`` at most the scenario's rate bound. Every certificate is
re-checked from its numbers by :meth:`TimeVaryingRegion.verify_all`.

Refinement, best first: the gain window is tiled by base cells. Single-point LMIs at
a few seed gains find where to start. Cells wait in a queue ordered by area (a solve
costs about the same at every cell size, so large cells buy the most area per solve);
a popped cell is tested whole by :func:`~robustyaw.timevarying.gain_cell.certify_cell`
and, when it fails, halved across its longer side (or cut into quadrants), down to
``max_depth`` splits: the interior gets large cells, the boundary small ones. Every
base cell with a certified part puts its lattice neighbours in the queue. Cells with
an unstable frozen member at a corner or the centre (eigenvalues over the actuator
corners and the a range) are not solved. Before a solve, the certificates of nearby
cells are carried over to the new cell
(:func:`~robustyaw.timevarying.gain_cell.transfer_certificate`) and kept only when they
pass that cell's own ``verify()``. The refinement stops at its budget of LMI solves
(work, not time: identical runs give identical regions); failed and untested cells
prove nothing either way.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.results import TIME_STOP
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import RegionError
from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import GainRegion
from robustyaw.region.window import cells_contain, cells_disjoint, cells_well_formed
from robustyaw.timevarying.claim import BurnClaim, claim_and_cover
from robustyaw.timevarying.gain_cell import CellCertificate, certify_cell, transfer_certificate
from robustyaw.validation import scalar_or_array

__all__ = ["TimeVaryingRegion", "RegionSettings", "time_varying_gain_region"]


@dataclass(frozen=True)
class RegionSettings:
    """Refinement budget of :func:`time_varying_gain_region`.

    Attributes
    ----------
    cell : (float, float)
        Size (Kp, Kd) of the base cells, a lattice anchored so that the first seed in
        the window is a cell's centre. Measured (benchmarks/bench_tvregion.py): a cell
        LMI fails much more often across 0.5 in Kd than across 2 in Kp.
    max_depth : int
        Splits of a failing cell (halvings or quadrant cuts, see ``split``).
    max_solves : int
        LMI solves (cells and seed points) after which no further cell is solved: the
        budget that decides what is certified is work, not time, so identical runs
        certify identical cells whatever the machine's load. The report's default of 6
        solves (``StudySettings.tv_region_solves``) takes about 6 s CPU (about 1 s a
        solve); more solves certify more cells.
    time_limit : float or None
        Optional wall-clock limit (s): it only stops the refinement early, and the
        region says so (:attr:`TimeVaryingRegion.stopped_by`); ``None``: no limit.
    n_pieces : int
        Pieces of the Lyapunov function in a (0: quadratic, one P).
    window : ((float, float), (float, float)) or None
        Gain window; default the scenario's, clipped to the frozen-time region when
        its bounding box is given.
    seeds : tuple of (float, float)
        Gain pairs tried in order as starting points (single-point LMIs), the next one
        only when the fill from the previous ones has stopped. The first one anchors
        the lattice; (4, 1.5) starts inside the well-damped band (measured on the
        paper box at 8 s CPU: 5.0 against 3.75 area from (2, 1); same on another box).
    split : {"half", "quad"}
        A failing cell is halved across its longer side (in units of ``cell``) or cut
        into quadrants; ``max_depth`` counts these splits.
    order : {"area", "fifo"}
        Cells tested largest first (then next to the best-certified neighbour) or in
        the order they were found (breadth first).
    reuse : int
        Before a solve, the certificates of this many nearest certified cells are
        carried over to the new cell (:func:`transfer_certificate`) and kept when they
        pass its :meth:`CellCertificate.verify` (a few ms against about 0.5-1 s for a
        solve; measured: no hit on the paper box, 13 of 94 cells on another box); 0 =
        always solve.
    """

    cell: tuple[float, float] = (2.0, 0.25)
    max_depth: int = 6
    max_solves: int = 60
    time_limit: float | None = None
    n_pieces: int = 1
    window: tuple[tuple[float, float], tuple[float, float]] | None = None
    seeds: tuple[tuple[float, float], ...] = (
        (4.0, 1.5), (2.0, 1.0), (1.0, 1.0), (1.0, 0.5), (0.5, 0.5), (8.0, 2.0), (0.5, 1.5),
        (16.0, 2.0), (0.25, 0.25), (32.0, 2.5))
    split: str = "half"
    order: str = "area"
    reuse: int = 2

    def __post_init__(self) -> None:
        if len(self.cell) != 2 or not min(self.cell) > 0:
            raise RegionError(f"`cell` must be two sizes > 0, got {self.cell!r}")
        if self.max_depth < 0 or self.n_pieces < 0:
            raise RegionError(f"`max_depth`, `n_pieces` must be >= 0, got {self.max_depth}, "
                              f"{self.n_pieces}")
        if isinstance(self.max_solves, bool) or not isinstance(self.max_solves, int) \
                or self.max_solves < 1:
            raise RegionError(f"`max_solves` must be an integer >= 1 (LMI solves), got "
                              f"{self.max_solves!r}")
        if self.time_limit is not None and not (isinstance(self.time_limit, int | float)
                                                and math.isfinite(self.time_limit)
                                                and self.time_limit > 0):
            raise RegionError(f"`time_limit` must be None or a positive number of seconds, "
                              f"got {self.time_limit!r}")
        if self.split not in ("half", "quad") or self.order not in ("area", "fifo"):
            raise RegionError(f"`split` must be 'half' or 'quad' and `order` 'area' or "
                              f"'fifo', got {self.split!r}, {self.order!r}")
        if isinstance(self.reuse, bool) or int(self.reuse) != self.reuse or self.reuse < 0:
            raise RegionError(f"`reuse` must be an integer >= 0, got {self.reuse!r}")


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class TimeVaryingRegion:
    """Union of gain cells certified for the time-varying burn.

    Attributes
    ----------
    certificates : tuple of CellCertificate
        One per certified cell (proof).
    failed : numpy.ndarray, shape (n, 4)
        Cells (kp_lo, kp_hi, kd_lo, kd_hi) tested at the maximum depth without success.
    untested : numpy.ndarray, shape (n, 4)
        Cells left when the solve budget (or the time limit) stopped the refinement.
    frozen_area : float or None
        Area of the frozen-time certified region of the same scenario.
    settings : RegionSettings
    scenario_name : str
    a_range : (float, float)
    a_rate : float
    box : ((float, float), (float, float), (float, float))
        The actuator box every cell is certified for. With ``a_range`` and ``a_rate``
        it is the region's claim (:attr:`claim`), which :meth:`verify_all` checks every
        cell certificate against.
    n_solves : int
        LMIs solved (cells and seed points).
    elapsed : float
        Wall time (s).
    cpu_time : float
        CPU time (s) of this process.
    evidence : dict or None
        Optional labelled evidence (e.g. the ray estimate's to_dict()); not a proof.
    n_reused : int
        Cells certified by a carried-over certificate (no solve), each verified on its
        own cell.
    stopped_by : str
        ``"solve budget"``, ``"time limit"`` (the wall-clock limit stopped it: not
        reproducible, said in the summary) or ``""`` (the refinement ran out of cells).
    """

    certificates: tuple[CellCertificate, ...]
    failed: np.ndarray
    untested: np.ndarray
    frozen_area: float | None
    settings: RegionSettings
    scenario_name: str
    a_range: tuple[float, float]
    a_rate: float
    box: tuple[tuple[float, float], ...]
    n_solves: int = 0
    elapsed: float = 0.0
    cpu_time: float = 0.0
    evidence: dict[str, Any] | None = field(default=None)
    n_reused: int = 0
    stopped_by: str = ""

    @property
    def cells(self) -> np.ndarray:
        """Certified cells, shape (n, 4): kp_lo, kp_hi, kd_lo, kd_hi."""
        if not self.certificates:
            return np.zeros((0, 4))
        return np.array([[*c.kp, *c.kd] for c in self.certificates])

    @property
    def area(self) -> float:
        """Total area of the (disjoint) certified cells."""
        c = self.cells
        return float(np.sum((c[:, 1] - c[:, 0]) * (c[:, 3] - c[:, 2])))

    @property
    def area_ratio(self) -> float:
        """Certified time-varying area over the frozen-time certified area (nan if none)."""
        if not self.frozen_area:
            return math.nan
        return self.area / self.frozen_area

    def contains(self, kp, kd) -> np.ndarray | bool:
        """True where ``(kp, kd)`` lies in a certified cell (closed cells; broadcast); a
        ``bool`` for scalar gains."""
        return scalar_or_array(cells_contain(self.cells, kp, kd))

    @property
    def claim(self) -> BurnClaim:
        """What the region claims for every cell: its box, a range and rate bound."""
        return BurnClaim(self.box, self.a_range, self.a_rate)

    def verify_all(self, rigorous: bool = False, *,
                   scenario: Scenario | None = None) -> VerificationReport:
        """Re-check every cell certificate against the region's claim; truthy when all pass.

        Each certificate must prove its cell for the region's whole box, a range and
        rate bound (:meth:`CellCertificate.verify` with :attr:`claim` for that cell),
        not a smaller claim; the cells must be disjoint (the area adds them up). With
        ``scenario``, the region's claim must also cover the scenario's (its actuator
        box, a range and rate bound). numpy eigenvalues (margin eps/2) by default; with
        ``rigorous`` every inequality is then proven in ball arithmetic over the exact
        parameter box (about 0.1 s a cell).
        """
        if scenario is not None and not isinstance(scenario, Scenario):
            raise RegionError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
        start = claim_and_cover(
            self, None if scenario is None else BurnClaim.from_scenario(scenario),
            what="region", label="scenario", rigorous=rigorous)
        if isinstance(start, VerificationReport):
            return start
        claim, parts = start
        if not self.certificates:
            return VerificationReport.failure("no certified cell to check", rigorous=rigorous)
        parts.append(("cells disjoint", VerificationReport.from_checks(
            [_disjoint(self.cells)], rigorous=rigorous)))
        for i, c in enumerate(self.certificates):
            report = c.verify(claim.for_cell(c.kp, c.kd), rigorous=rigorous)
            if report.passed:
                parts.append((f"cell {i}", report))
            else:     # keep the report short: the failing check only
                worst = report.failed[0] if report.failed else None
                parts.append((f"cell {i} Kp {c.kp} Kd {c.kd}", VerificationReport.failure(
                    report.reason, rigorous=rigorous,
                    checks=() if worst is None else (worst,))))
        return VerificationReport.combine(parts)

    def summary(self) -> str:
        """Readable account: area, frozen-time ratio, cells, budget."""
        s = self.settings
        ratio = self.area_ratio
        lines = [
            f"Time-varying gain region ({self.scenario_name}): certified area {self.area:.4g} "
            f"in {len(self.certificates)} cells (proof)",
            f"  a in [{self.a_range[0]:.4g}, {self.a_range[1]:.4g}] 1/s^2, "
            f"|a'| <= {self.a_rate:.4g} 1/s^3; Lyapunov function "
            f"{'quadratic' if s.n_pieces == 0 else f'piecewise affine in a ({s.n_pieces})'}",
        ]
        if self.frozen_area:
            lines.append(f"  frozen-time certified area {self.frozen_area:.4g}; ratio "
                         f"{100 * ratio:.1f} %")
        reused = f", {self.n_reused} cells by a carried-over certificate" if s.reuse else ""
        stop = {"solve budget": f"stopped at the solve budget of {s.max_solves}",
                "time limit": f"{TIME_STOP} (the opt-in wall-clock limit of "
                              f"{s.time_limit:g} s)" if s.time_limit else TIME_STOP,
                "": "refinement complete"}.get(self.stopped_by, self.stopped_by)
        lines.append(f"  {self.n_solves} LMI solves{reused} in {self.cpu_time:.1f} s CPU "
                     f"({self.elapsed:.1f} s wall); "
                     f"{len(self.failed)} cells failed at depth {s.max_depth}, "
                     f"{len(self.untested)} left untested ({stop})")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (every cell certificate in full)."""
        s = self.settings
        return {
            "kind": "time-varying gain region (union of LMI-certified cells)",
            "scenario": self.scenario_name,
            "area": self.area,
            "frozen_area": self.frozen_area,
            "area_ratio": None if math.isnan(self.area_ratio) else self.area_ratio,
            "a_range": list(self.a_range),
            "a_rate": self.a_rate,
            "box": [list(b) for b in self.box],
            "settings": {"cell": list(s.cell), "max_depth": s.max_depth,
                         "max_solves": s.max_solves, "time_limit": s.time_limit,
                         "n_pieces": s.n_pieces,
                         "window": None if s.window is None else [list(w) for w in s.window],
                         "split": s.split, "order": s.order, "reuse": s.reuse},
            "n_solves": self.n_solves,
            "n_reused": self.n_reused,
            "stopped_by": self.stopped_by,
            "elapsed": self.elapsed,
            "cpu_time": self.cpu_time,
            "cells": self.cells.tolist(),
            "failed": self.failed.tolist(),
            "untested": self.untested.tolist(),
            "certificates": [c.to_dict() for c in self.certificates],
            "evidence": self.evidence,
        }

    def plot(self, ax=None):
        """Certified cells (green), failed (red outline), untested (grey); the Axes."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4))
        for rows, style in ((self.cells, {"color": "tab:green", "alpha": 0.5}),
                            (self.failed, {"fill": False, "ec": "tab:red", "lw": 0.5}),
                            (self.untested, {"fill": False, "ec": "0.6", "lw": 0.5})):
            for k0, k1, d0, d1 in rows:
                ax.add_patch(Rectangle((k0, d0), k1 - k0, d1 - d0, **style))
        allc = [r for r in (self.cells, self.failed, self.untested) if len(r)]
        if allc:
            c = np.vstack(allc)
            ax.set_xlim(c[:, 0].min(), c[:, 1].max())
            ax.set_ylim(c[:, 2].min(), c[:, 3].max())
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        ax.set_title(f"time-varying certified area {self.area:.3g}"
                     + ("" if math.isnan(self.area_ratio)
                        else f" ({100 * self.area_ratio:.1f} % of frozen-time)"))
        return ax


def _disjoint(cells: np.ndarray) -> Check:
    """No two cells overlap in an open set (shared edges are fine)."""
    ok_cells = bool(cells_well_formed(cells).all())
    n_over = cells_disjoint(cells) if ok_cells else 0
    ok = ok_cells and n_over == 0
    return Check(f"cells are finite, ordered and disjoint ({n_over} overlapping pairs)",
                 0.0 if ok else math.inf, 0.0, ok)


def _frozen_unstable(kp, kd, box, a_range) -> np.ndarray:
    """For gain points (n,), whether some frozen member (actuator corner, a end) is unstable."""
    corners = np.array(np.meshgrid(*box, a_range, indexing="ij")).reshape(4, -1).T
    A = closed_loop_matrix(*corners.T[:, None, :], np.asarray(kp)[:, None],
                           np.asarray(kd)[:, None])
    return np.linalg.eigvals(A).real.max(axis=(-1, -2)) >= 0


def time_varying_gain_region(
    scenario: Scenario,
    settings: RegionSettings | None = None,
    *,
    frozen: GainRegion | None = None,
    progress: Callable[[int, float], None] | None = None,
) -> TimeVaryingRegion:
    """Certify gain cells for the time-varying burn of ``scenario``.

    Parameters
    ----------
    scenario : Scenario
        Actuator box, burn window (range and rate bound of a_psidelta), gain window.
    settings : RegionSettings, optional
    frozen : GainRegion, optional
        The frozen-time region of the same scenario
        (:func:`robustyaw.region.gain_region.robust_gain_region`): its certified area
        gives :attr:`TimeVaryingRegion.area_ratio`, and the default window is clipped to
        its bounding box (a gain with an unstable frozen member cannot be certified).
    progress : callable(n_solves, elapsed), optional

    Returns
    -------
    TimeVaryingRegion

    Examples
    --------
    >>> sc = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4),
    ...               t=(0.55, 0.6), kp_range=(1.0, 3.0), kd_range=(0.5, 1.5))
    >>> reg = time_varying_gain_region(sc, RegionSettings(cell=(1.0, 0.5), max_depth=0,
    ...                                                   seeds=((2.0, 1.0),)))
    >>> reg.area > 0, bool(reg.verify_all())
    (True, True)
    """
    if not isinstance(scenario, Scenario):
        raise RegionError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
    s = settings or RegionSettings()
    t0 = time.perf_counter()
    box = scenario.actuator_box
    a_range, a_rate = scenario.a_range, scenario.a_rate_bound
    (k0, k1), (d0, d1) = s.window or (scenario.kp_range, scenario.kd_range)
    frozen_area = None
    if frozen is not None:
        if not isinstance(frozen, GainRegion):
            raise RegionError(f"`frozen` must be a GainRegion, got {type(frozen).__name__}")
        fc = frozen.certified.cells
        frozen_area = float(frozen.certified.area)
        if s.window is None and fc.shape[0]:
            k0, k1 = max(k0, float(fc[:, 0].min())), min(k1, float(fc[:, 1].max()))
            d0, d1 = max(d0, float(fc[:, 2].min())), min(d1, float(fc[:, 3].max()))
    if not (k1 > k0 and d1 > d0):
        raise RegionError(f"empty gain window Kp [{k0}, {k1}], Kd [{d0}, {d1}]")
    dk, dd = s.cell
    # the lattice is anchored so that the first seed in the window is a base cell's centre
    inside = [(kp, kd) for kp, kd in s.seeds if k0 <= kp <= k1 and d0 <= kd <= d1]
    o_kp, o_kd = k0, d0
    if inside:
        o_kp = inside[0][0] - dk * (0.5 + math.ceil((inside[0][0] - 0.5 * dk - k0) / dk - 1e-9))
        o_kd = inside[0][1] - dd * (0.5 + math.ceil((inside[0][1] - 0.5 * dd - d0) / dd - 1e-9))
    n_kp = max(1, math.ceil((k1 - o_kp) / dk - 1e-9))
    n_kd = max(1, math.ceil((d1 - o_kd) / dd - 1e-9))
    certs: list[CellCertificate] = []
    failed: list = []
    n_solves = n_reused = 0
    c0 = time.process_time()
    stopped = [""]

    def out_of_budget() -> bool:
        """The solve budget is spent (or the optional wall-clock limit passed)."""
        if n_solves >= s.max_solves:
            stopped[0] = "solve budget"
        elif s.time_limit is not None and time.perf_counter() - t0 > s.time_limit:
            stopped[0] = "time limit"
        return bool(stopped[0])

    def reuse(cell) -> CellCertificate | None:
        """A stored certificate carried over to ``cell`` that passes verify() there."""
        nonlocal n_reused
        if not s.reuse or not certs:
            return None
        mid = np.array([0.5 * (cell[0] + cell[1]) / dk, 0.5 * (cell[2] + cell[3]) / dd])
        centres = np.array([[0.5 * sum(c.kp) / dk, 0.5 * sum(c.kd) / dd] for c in certs])
        for i in np.argsort(np.abs(centres - mid).sum(axis=1))[:s.reuse]:
            cert = transfer_certificate(certs[i], cell[:2], cell[2:])
            if cert.certified:
                n_reused += 1
                return cert
        return None

    def solve(cell) -> CellCertificate | None:
        nonlocal n_solves
        kp0, kp1, kd0, kd1 = cell
        pts_kp = np.array([kp0, kp1, kp0, kp1, 0.5 * (kp0 + kp1)])
        pts_kd = np.array([kd0, kd0, kd1, kd1, 0.5 * (kd0 + kd1)])
        if _frozen_unstable(pts_kp, pts_kd, box, a_range).any():
            return None
        cert = reuse(cell)
        if cert is not None:
            return cert
        cert = certify_cell((kp0, kp1), (kd0, kd1), box, a_range, a_rate,
                            n_pieces=s.n_pieces)
        n_solves += 1
        if progress is not None:
            progress(n_solves, time.perf_counter() - t0)
        return cert if cert.certified else None

    def children(cell) -> list:
        kp0, kp1, kd0, kd1 = cell
        km, dm = 0.5 * (kp0 + kp1), 0.5 * (kd0 + kd1)
        if s.split == "quad":
            return [(a, b, c, d) for a, b in ((kp0, km), (km, kp1))
                    for c, d in ((kd0, dm), (dm, kd1))]
        if (kp1 - kp0) / dk >= (kd1 - kd0) / dd:     # halve the longer side (in cell units)
            return [(kp0, km, kd0, kd1), (km, kp1, kd0, kd1)]
        return [(kp0, kp1, kd0, dm), (kp0, kp1, dm, kd1)]

    def base(i, j):
        return (max(k0, o_kp + i * dk), min(k1, o_kp + (i + 1) * dk),
                max(d0, o_kd + j * dd), min(d1, o_kd + (j + 1) * dd))

    seen: set[tuple[int, int]] = set()
    heap: list = []
    count = itertools.count()

    def push(cell, depth, ij, hint=0.0) -> None:
        # "area": largest cells first (a solve costs about the same at every size), then
        # the closest to a certified neighbour; "fifo": in the order found
        area = (cell[1] - cell[0]) * (cell[3] - cell[2])
        key = (-area, -hint) if s.order == "area" else (0.0, 0.0)
        heapq.heappush(heap, (*key, next(count), cell, depth, ij))

    def push_neighbours(ij, hint) -> None:
        i, j = ij
        for ni, nj in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)):
            if 0 <= ni < n_kp and 0 <= nj < n_kd and (ni, nj) not in seen:
                seen.add((ni, nj))
                cell = base(ni, nj)
                if cell[1] - cell[0] > 1e-9 * dk and cell[3] - cell[2] > 1e-9 * dd:
                    push(cell, 0, (ni, nj), hint)

    def seed_cell(kp: float, kd: float) -> tuple[int, int] | None:
        """Base cell of a seed gain that a single-point LMI certifies (else None)."""
        nonlocal n_solves
        if not (k0 <= kp <= k1 and d0 <= kd <= d1):
            return None
        ij = (min(int((kp - o_kp) // dk), n_kp - 1), min(int((kd - o_kd) // dd), n_kd - 1))
        if ij in seen or _frozen_unstable(np.array([kp]), np.array([kd]), box, a_range)[0]:
            return None
        point = certify_cell((kp, kp), (kd, kd), box, a_range, a_rate, n_pieces=s.n_pieces)
        n_solves += 1
        return ij if point.certified else None

    # best-first refinement: a popped cell is certified (carried-over certificate or one
    # solve) or split (down to max_depth); every base cell with a certified part opens
    # its lattice neighbours; seeds are tried lazily, in order, when the heap runs dry
    seeds = list(s.seeds)
    while (heap or seeds) and not out_of_budget():
        if not heap:
            ij = seed_cell(*seeds.pop(0))
            if ij is not None:
                seen.add(ij)
                push(base(*ij), 0, ij)
            continue
        *_, cell, depth, ij = heapq.heappop(heap)
        cert = solve(cell)
        if cert is not None:
            certs.append(cert)
            push_neighbours(ij, cert.margin if math.isfinite(cert.margin) else 0.0)
        elif depth < s.max_depth:
            for child in children(cell):
                push(child, depth + 1, ij)
        else:
            failed.append(cell)
    untested = [entry[-3] for entry in heap]
    return TimeVaryingRegion(tuple(certs), np.array(failed).reshape(-1, 4),
                             np.array(untested).reshape(-1, 4), frozen_area, s, scenario.name,
                             a_range, a_rate, box, n_solves, time.perf_counter() - t0,
                             time.process_time() - c0, n_reused=n_reused,
                             stopped_by=stopped[0] if (heap or seeds) else "")

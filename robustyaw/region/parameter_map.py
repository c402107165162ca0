"""Certified map of a plane of two parameters at fixed gains.

The gain regions map the plane of the gains, which enter the characteristic
polynomial affinely. :func:`parameter_map` maps the plane of two *parameters* ``x``,
``y`` of a family instead, which may enter polynomially (e.g. ``tau1 * tau2**2``), at
fixed gains: "which steering machines does this gain pair tolerate?". The plane
(the parameters' intervals, or ``bounds``) is tiled by cells; a cell is **certified**
when every member with ``(x, y)`` in the cell and every other parameter in its
interval is Hurwitz. The proof is the certified engine's (:mod:`robustyaw.region.engine`,
value-set zero exclusion by branch and bound) with the cell as the member box
(per-cell boxes), so it is re-checked like any gain region, in floats or in ball
arithmetic.

Refinement follows the boundary: a cell that fails is split in four (down to
``max_depth``) unless every member sampled in it (its corners and centre, the other
parameters at their interval's ends and centre) is unstable. A failed leaf with an
unstable sampled member is stored with that member (``unstable``: a counter-example);
the other failed leaves are ``undecided``.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import TIME_STOP
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import RegionError
from robustyaw.family.delay import DelayFamily
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.certified import MAX_BOXES, family_covers
from robustyaw.region.engine import CellCertificates, EngineSettings, certify_cells, verify_cells
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.region.robust import gains_vector
from robustyaw.region.window import cells_contain, cells_disjoint, cells_well_formed
from robustyaw.validation import interval, scalar_or_array

__all__ = ["ParameterMap", "parameter_map"]



@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class ParameterMap:
    """Cells of the ``(x, y)`` plane proven robustly stable at fixed gains.

    Attributes
    ----------
    family : ParametricFamily
    x, y : str
        The mapped parameters (names of ``family``).
    gains : numpy.ndarray, shape (2,)
        The fixed gains (zeros for a family without gain terms).
    bounds : ((float, float), (float, float))
        The mapped rectangle.
    cells : numpy.ndarray, shape (N, 4)
        Certified cells ``(x_lo, x_hi, y_lo, y_hi)``.
    certificates : CellCertificates
        One per certified cell, same order; ``certificates.boxes`` hold each cell's
        member box.
    unstable : numpy.ndarray, shape (M, 4)
        Failed leaves holding an unstable sampled member (``witnesses``, shape
        (M, n_params), in the family's parameter order).
    undecided : numpy.ndarray, shape (K, 4)
        Failed leaves with no unstable member found (nothing is claimed about them).
    """

    family: ParametricFamily
    x: str
    y: str
    gains: np.ndarray
    bounds: tuple
    cells: np.ndarray
    certificates: CellCertificates
    unstable: np.ndarray
    witnesses: np.ndarray
    undecided: np.ndarray
    oracle: Any
    details: dict = field(default_factory=dict)
    #: For a delay family: ``(anchor certificates, anchor_of)`` (see
    #: :mod:`robustyaw.region.delay`); None otherwise.
    anchors: Any = None

    @property
    def area(self) -> float:
        """Area of the certified cells (units of x times units of y)."""
        c = self.cells
        return float(np.sum((c[:, 1] - c[:, 0]) * (c[:, 3] - c[:, 2])))

    @property
    def fraction(self) -> float:
        """Certified share of the mapped rectangle."""
        (x0, x1), (y0, y1) = self.bounds
        return self.area / ((x1 - x0) * (y1 - y0))

    @property
    def undecided_share(self) -> float:
        """Share of the rectangle in undecided leaves."""
        (x0, x1), (y0, y1) = self.bounds
        c = self.undecided
        return float(np.sum((c[:, 1] - c[:, 0]) * (c[:, 3] - c[:, 2]))) / ((x1 - x0) * (y1 - y0))

    def contains(self, x, y) -> np.ndarray | bool:
        """True where ``(x, y)`` lies in a certified cell (closed cells; broadcast); a
        ``bool`` for scalar ``x`` and ``y``."""
        return scalar_or_array(cells_contain(self.cells, x, y))

    def verify(self, *, rigorous: bool = False, family: ParametricFamily | None = None
               ) -> VerificationReport:
        """Re-check every certified cell without search; truthy when all pass.

        Checks that the oracle's family is the map's (same polynomials and box), that
        each certificate is for this family's gains and for the member box its cell
        claims (the cell's ``x``, ``y`` intervals, every other parameter over its whole
        interval), that the cells are finite, ordered and disjoint, then the engine's
        re-check of every certificate (:func:`~robustyaw.region.engine.verify_cells`;
        ``rigorous``: ball arithmetic). With ``family`` (the claim the map is used
        for), the map's family must have the same polynomials and a box containing
        ``family``'s in every parameter other than ``x`` and ``y``.
        """
        n = self.cells.shape[0]
        cert = self.certificates
        if n == 0:
            return VerificationReport.failure("no certified cell to check", rigorous=rigorous)
        fam = self.family
        pre = family_covers(getattr(self.oracle, "family", None), fam)
        if family is not None:
            pre += family_covers(fam, family, skip=(self.x, self.y))
        good = cells_well_formed(self.cells)
        pre.append(_flag("cells finite, ordered and disjoint",
                         bool(good.all()) and cells_disjoint(self.cells) == 0))
        if not all(c.passed for c in pre):
            return VerificationReport.from_checks(tuple(pre), rigorous=rigorous)
        ix, iy = fam.names.index(self.x), fam.names.index(self.y)
        expect = np.broadcast_to(np.stack([fam.lower, fam.upper], axis=1), (n, fam.n_params, 2))
        expect = expect.copy()
        expect[:, ix] = self.cells[:, 0:2]
        expect[:, iy] = self.cells[:, 2:4]
        g = self.gains
        gains_cell = np.array([g[0], g[0], g[1], g[1]])
        shape_ok = cert.cells.shape == (n, 4) and cert.boxes is not None \
            and cert.boxes.shape == expect.shape
        checks = pre + [_flag("one certificate per certified cell", bool(shape_ok))]
        if shape_ok:
            checks.append(_flag("certificates are for the fixed gains",
                                          bool(np.array_equal(cert.cells,
                                                              np.broadcast_to(gains_cell,
                                                                              (n, 4))))))
            checks.append(_flag("each certificate's box is the box its cell claims",
                                          bool(np.array_equal(cert.boxes, expect))))
            ok = verify_cells(self.oracle, cert, rigorous=rigorous)
            kind = "ball arithmetic" if rigorous else "floating point"
            checks.append(_flag(f"zero exclusion re-checked ({kind}): "
                                          f"{int(ok.sum())} of {n} cells", bool(ok.all())))
            if isinstance(fam, DelayFamily):
                from robustyaw.region.delay import verify_anchors

                a = self.anchors
                aok = a is not None and bool(verify_anchors(
                    self.oracle, np.broadcast_to(gains_cell, (n, 4)), expect, a[0], a[1],
                    rigorous=rigorous).all())
                checks.append(_flag("every cell's zero-delay anchor re-checked", aok))
        return VerificationReport.from_checks(tuple(checks), rigorous=rigorous)

    def summary(self) -> str:
        """A short account."""
        (x0, x1), (y0, y1) = self.bounds
        g = ", ".join(f"{n} = {v:.4g}" for n, v in zip(self.family.gain_names, self.gains,
                                                       strict=False))
        return (f"parameter map of {self.family.name!r} over {self.x} in [{x0:.4g}, {x1:.4g}], "
                f"{self.y} in [{y0:.4g}, {y1:.4g}]" + (f" at {g}" if g else "") +
                f": {100 * self.fraction:.1f} % certified in {self.cells.shape[0]} cells, "
                f"{self.unstable.shape[0]} cells with an unstable member, "
                f"{100 * self.undecided_share:.1f} % undecided")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary with the cells."""
        return {"family": self.family.name, "x": self.x, "y": self.y,
                "gains": self.gains.tolist(), "bounds": [list(b) for b in self.bounds],
                "certified_fraction": self.fraction, "undecided_share": self.undecided_share,
                "cells": self.cells.tolist(), "unstable_cells": self.unstable.tolist(),
                "witnesses": [dict(zip(self.family.names, w.tolist(), strict=True))
                              for w in self.witnesses],
                "undecided_cells": self.undecided.tolist(), "details": dict(self.details)}

    def plot(self, ax=None):
        """Certified cells (green), cells with an unstable member (red), undecided (grey)."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch

        if ax is None:
            _, ax = plt.subplots(figsize=(8.0, 4.8))
        for cells, colour in ((self.cells, "#8fbc8f"), (self.unstable, "#d9534f"),
                              (self.undecided, "#cccccc")):
            geom = shapely.union_all(shapely.box(cells[:, 0], cells[:, 2], cells[:, 1],
                                                 cells[:, 3])) if cells.shape[0] else None
            for part in ([] if geom is None else shapely.get_parts(geom)):
                if hasattr(part, "exterior"):
                    xs, ys = part.exterior.xy
                    ax.fill(xs, ys, color=colour, lw=0)
        (x0, x1), (y0, y1) = self.bounds
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_xlabel(self.x)
        ax.set_ylabel(self.y)
        ax.legend(handles=[Patch(color="#8fbc8f", label="certified (proof)"),
                           Patch(color="#d9534f", label="cell with an unstable member"),
                           Patch(color="#cccccc", label="undecided")],
                  loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        ax.figure.tight_layout()
        return ax


def _flag(name: str, ok: bool) -> Check:
    """A yes/no check as a Check (value 0 within bound 0 when it holds, 1 when not)."""
    return Check(name, 0.0 if ok else 1.0, 0.0, bool(ok))


def _member_samples(family, ix, iy, cells):
    """Per cell: its 4 corners and centre, other parameters at their ends and centre;
    returns ``(cell index, parameter points)`` (cell-major order)."""
    others = [i for i in range(family.n_params) if i not in (ix, iy)]
    levels = [np.unique([family.lower[i], 0.5 * (family.lower[i] + family.upper[i]),
                         family.upper[i]]) for i in others]
    rest = np.array(list(itertools.product(*levels))) if others else np.zeros((1, 0))
    a, b, c, d = cells.T
    xs = np.stack([a, a, b, b, 0.5 * (a + b)], axis=1)             # (N, 5)
    ys = np.stack([c, d, c, d, 0.5 * (c + d)], axis=1)
    n, r = cells.shape[0], rest.shape[0]
    q = np.empty((n, 5, r, family.n_params))
    q[..., others] = rest
    q[..., ix] = xs[:, :, None]
    q[..., iy] = ys[:, :, None]
    return np.repeat(np.arange(n), 5 * r), q.reshape(-1, family.n_params)


def parameter_map(family: ParametricFamily, x: str, y: str, gains=None, *,
                  bounds=None, grid: tuple[int, int] = (8, 8), max_depth: int = 3,
                  oracle=None, settings: EngineSettings | None = None,
                  max_boxes: int = MAX_BOXES,
                  time_limit: float | None = None) -> ParameterMap:
    """Certify the cells of the ``(x, y)`` parameter plane where the family is stable.

    Parameters
    ----------
    family : ParametricFamily
        E.g. :class:`~robustyaw.family.yaw.YawFamily` (parameters ``tau1``, ``tau2``,
        ``zeta``, ``b``) or any family built from coefficient strings.
    x, y : str
        Two distinct parameter names of ``family``.
    gains : sequence of float, optional
        The fixed gains (required when the family has gain terms).
    bounds : ((float, float), (float, float)), optional
        The rectangle mapped; default the two parameters' intervals. It may reach beyond
        them (the family is a polynomial in every parameter).
    grid : (int, int)
        Initial cells along x and y.
    max_depth : int
        Four-way splits of a failing cell.
    oracle : optional
        Bound oracle of ``family`` (default the generic Bernstein oracle; the yaw
        family's exact one is :class:`~robustyaw.region.yaw_oracle.YawOracle`).
    max_boxes : int
        The work budget: boxes evaluated by the engine over the whole map (default
        :data:`~robustyaw.region.certified.MAX_BOXES`). Cells still undecided when it is
        spent stay undecided and ``details["stopped"]`` says ``"work budget"``; with
        ``grid``, ``max_depth`` and the engine's box budget per cell it bounds the work,
        so identical runs give identical maps.
    time_limit : float or None
        Optional wall-clock limit (s), an explicit opt-in: cells not refined by then stay
        undecided and ``details["stopped"]`` says ``"stopped by time: machine-dependent"``.
        ``None`` (default): no time limit.

    Examples
    --------
    >>> fam = ParametricFamily(["1", "a", "b", "1"], params={"a": (0.5, 3), "b": (0.5, 3)})
    >>> m = parameter_map(fam, "a", "b", grid=(4, 4), max_depth=2)
    >>> bool(m.contains(2.5, 2.5)), bool(m.contains(0.6, 0.6)), bool(m.verify())
    (True, False, True)
    """
    if not isinstance(family, ParametricFamily):
        raise RegionError(f"`family` must be a ParametricFamily, got {type(family).__name__}")
    names = list(family.names)
    for key, v in (("x", x), ("y", y)):
        if v not in names:
            raise RegionError(f"`{key}` must be a parameter of the family ({', '.join(names)}), "
                              f"got {v!r}")
    if x == y:
        raise RegionError(f"`x` and `y` must be different parameters, got {x!r} twice")
    ix, iy = names.index(x), names.index(y)
    if bounds is None:
        bounds = (tuple(family.box[ix]), tuple(family.box[iy]))
    try:
        bx = interval(bounds[0], "bounds[0]")
        by = interval(bounds[1], "bounds[1]")
    except (TypeError, IndexError) as exc:
        raise RegionError(f"`bounds` must be ((x_lo, x_hi), (y_lo, y_hi)), got {bounds!r}"
                          ) from exc
    if not (bx[1] > bx[0] and by[1] > by[0]):
        raise RegionError(f"`bounds` must have positive widths, got {bounds!r}")
    for key, v, lo, hi in (("grid", grid, 1, 256), ("max_depth", max_depth, 0, 12)):
        vals = v if key == "grid" else (v,)
        if len(vals) != (2 if key == "grid" else 1) or any(
                isinstance(k, bool) or not isinstance(k, int) or not lo <= k <= hi
                for k in vals):
            raise RegionError(f"`{key}` must be integer(s) in [{lo}, {hi}], got {v!r}")
    g = gains_vector(family, gains)
    delay = isinstance(family, DelayFamily)
    if delay:
        from robustyaw.family.delay import MAX_DELAY

        for v, b in ((x, bx), (y, by)):
            if v in family.delay_names and not (b[0] >= 0 and b[1] <= MAX_DELAY):
                raise RegionError(f"`bounds` of the delay `{v}` must lie in [0, "
                                  f"{MAX_DELAY:g}], got {list(b)}")
    if oracle is None and delay:
        from robustyaw.region.delay_oracle import DelayOracle

        oracle = DelayOracle(family)
    orc = BernsteinOracle(family) if oracle is None else oracle
    if orc.family is not family:
        raise RegionError("`oracle` was built for another family")
    t0 = time.perf_counter()
    xs = np.linspace(bx[0], bx[1], grid[0] + 1)
    ys = np.linspace(by[0], by[1], grid[1] + 1)
    cells = np.array([[xs[i], xs[i + 1], ys[j], ys[j + 1]]
                      for i in range(grid[0]) for j in range(grid[1])])
    base = np.stack([family.lower, family.upper], axis=1)
    gains_cell = np.array([[g[0], g[0], g[1], g[1]]])
    if isinstance(max_boxes, bool) or not isinstance(max_boxes, int) or max_boxes < 1:
        raise RegionError(f"`max_boxes` must be an integer >= 1 (boxes evaluated), got "
                          f"{max_boxes!r}")
    if time_limit is not None and not (isinstance(time_limit, int | float)
                                       and not isinstance(time_limit, bool)
                                       and np.isfinite(time_limit) and time_limit > 0):
        raise RegionError(f"`time_limit` must be None or a positive number of seconds, got "
                          f"{time_limit!r}")
    good, parts, bad, wit, undecided = [], [], [], [], []
    anchor_parts, anchor_of = [], []
    stopped = ""
    used = 0            # boxes evaluated (the work budget)
    deadline = None if time_limit is None else t0 + time_limit
    for depth in range(max_depth + 1):
        if not cells.shape[0]:
            break
        if deadline is not None and time.perf_counter() > deadline:
            stopped = TIME_STOP
        elif used >= max_boxes:
            stopped = "work budget"
        if stopped:
            undecided.append(cells)
            break
        boxes = np.broadcast_to(base, (cells.shape[0],) + base.shape).copy()
        boxes[:, ix] = cells[:, 0:2]
        boxes[:, iy] = cells[:, 2:4]
        # members sampled in every cell first: a cell holding an unstable one cannot be
        # certified, so only the others go to the engine
        owner, q = _member_samples(family, ix, iy, cells)
        gg = np.broadcast_to(g[:family.n_gains], (q.shape[0], family.n_gains)) \
            if family.n_gains else None
        if delay:
            from robustyaw.region.delay import sampled_stable

            stable_all = sampled_stable(family, q, g)
        else:
            stable_all = hurwitz_stable(family.coefficients(q, gg))
        n_all = np.bincount(owner, minlength=cells.shape[0])
        n_stable_all = np.bincount(owner, weights=stable_all, minlength=cells.shape[0])
        none = q.shape[0]
        first_all = np.full(cells.shape[0], none)
        bad_idx = np.flatnonzero(~stable_all)
        np.minimum.at(first_all, owner[bad_idx], bad_idx)    # each cell's first unstable one
        first_all[first_all == none] = -1
        ok = np.zeros(cells.shape[0], dtype=bool)
        trial = np.flatnonzero(n_stable_all == n_all)
        if trial.size:
            ok_t, cert = certify_cells(orc, np.repeat(gains_cell, trial.size, axis=0),
                                       settings=settings, boxes=boxes[trial],
                                       deadline=deadline, max_boxes=max_boxes - used)
            used += int(cert.stats.get("boxes_evaluated", 0))
            if cert.stats.get("out_of_budget", 0):
                stopped = "work budget"
            if cert.stats.get("timed_out", 0):
                stopped = TIME_STOP
            if delay and ok_t.any():
                ok_t, cert = _with_anchors(orc, ok_t, cert, boxes[trial], settings,
                                           deadline, anchor_parts, anchor_of)
            ok[trial] = ok_t
            if ok_t.any():
                good.append(cells[ok])
                parts.append(cert)
        failed = cells[~ok]
        if not failed.shape[0]:
            break
        n_stable = n_stable_all[~ok]
        first_bad = first_all[~ok]
        all_unstable = n_stable == 0
        leaf = all_unstable | (depth == max_depth)
        has_bad = first_bad >= 0
        bad.append(failed[leaf & has_bad])
        wit.append(q[first_bad[leaf & has_bad]])
        undecided.append(failed[leaf & ~has_bad])
        split = failed[~leaf]
        if split.shape[0]:
            mx = 0.5 * (split[:, 0] + split[:, 1])
            my = 0.5 * (split[:, 2] + split[:, 3])
            cells = np.concatenate([
                np.stack([split[:, 0], mx, split[:, 2], my], 1),
                np.stack([mx, split[:, 1], split[:, 2], my], 1),
                np.stack([split[:, 0], mx, my, split[:, 3]], 1),
                np.stack([mx, split[:, 1], my, split[:, 3]], 1)])
        else:
            cells = np.zeros((0, 4))
    def stack(arrays, width):
        return np.concatenate(arrays) if arrays else np.zeros((0, width))

    certificates = CellCertificates.concatenate(parts)
    anchors = None
    if delay:
        offs = np.cumsum([0] + [a.cells.shape[0] for a in anchor_parts[:-1]])
        anchors = (CellCertificates.concatenate(anchor_parts) if anchor_parts else
                   _empty_boxed(family.n_params),
                   np.concatenate([np.where(a >= 0, a + o, -1) for a, o in
                                   zip(anchor_of, offs, strict=True)])
                   if anchor_of else np.zeros(0, int))
    pm = ParameterMap(family, x, y, g, (bx, by), stack(good, 4), certificates,
                      stack(bad, 4), stack(wit, family.n_params), stack(undecided, 4), orc,
                      {"grid": list(grid), "max_depth": max_depth, "stopped": stopped,
                       "max_boxes": max_boxes, "boxes_evaluated": used,
                       "time_limit_s": time_limit, "time_s": time.perf_counter() - t0,
                       "oracle": orc.name}, anchors)
    return pm


def _empty_boxed(m):
    e = CellCertificates.concatenate([])
    return CellCertificates(e.cells, e.cutoff, e.cell, e.code, e.length, e.direction,
                            e.margin, {}, np.zeros((0, m, 2)))


def _with_anchors(orc, ok, cert, boxes, settings, deadline, anchor_parts, anchor_of):
    """Certify the zero-delay anchors of the passed cells (delay families); cells whose
    anchor fails are dropped. Appends the anchors (with per-map numbering) in place."""
    from robustyaw.region.delay import certify_anchors

    passed = np.flatnonzero(ok)
    a_ok, a_cert, a_of = certify_anchors(orc, cert.cells, cert.boxes, settings=settings,
                                         deadline=deadline)
    keep = np.flatnonzero(a_ok)
    ok = ok.copy()
    ok[passed[~a_ok]] = False
    cert = cert.select(keep)
    if a_cert.boxes is None:
        a_cert = _empty_boxed(cert.boxes.shape[1])
    anchor_parts.append(a_cert)
    anchor_of.append(a_of[keep])
    return ok, cert

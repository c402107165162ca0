"""Certified gain cells: value-set zero exclusion over the whole box and burn window.

Reparametrised yaw family (b = -a_psidelta > 0)::

    p(s) = s^2 D(s) + b (Kp + Kd s)
         = q5 s^5 + q4 s^4 + q3 s^3 + s^2 + q1 s + q0,
    q5 = tau1 s2,  q4 = 2 tau1 r + s2,  q3 = tau1 + 2 r,  q1 = b Kd,  q0 = b Kp,

with ``s2 = tau2^2`` and ``r = zeta tau2``. The coefficients are multilinear in
``(tau1, s2, r, b, Kp, Kd)``; a gain cell ``[Kp_lo, Kp_hi] x [Kd_lo, Kd_hi]`` makes
Kp and Kd two more interval parameters and ``b`` ranges over the *exact* range of
``-a_psidelta`` on the continuous burn window (:attr:`Scenario.b_range`).

For a unit direction ``d`` the functional ``f_d = Re(conj(d) p(jw))`` splits as
``A(tau1, tau2, zeta) + b G(Kp, Kd)`` with ``G = d_r Kp + d_i w Kd``, so its minimum
over the box is the sum of two independent minima:

- ``b G``: ``G`` is linear in (Kp, Kd) (minimum at a corner) and ``b > 0`` is then
  taken at the end matching the sign of ``G_min``;
- ``A`` is affine in tau1 (minimum at an end) and, for fixed tau1,
  ``A = alpha tau2^2 + beta zeta tau2 + gamma``: linear in zeta (an end, since
  tau2 > 0) and then a quadratic in tau2 minimised exactly on its interval.

``actuator_bound="exact"`` (default) uses this exact minimum over the true box
(tighter than the mapping theorem's hull of vertex images). ``"multilinear"``
treats ``s2`` and ``r`` as independent over ``[tau2_lo^2, tau2_hi^2] x
[zeta_lo tau2_lo, zeta_hi tau2_hi]`` of each (sub-)box (the mapping theorem on the
over-bounding multilinear family: sound, only more conservative). Either way the
minimum of a linear functional over the (over-bounded) value set is exact, so
``f_d > 0`` proves ``0`` outside the value set at ``w``.

The test of one cell, all vectorised over (cell, frequency interval, sub-box) rows
(:mod:`robustyaw.region.yaw_kernel`):

1. degree invariance (``q5 = tau1 tau2^2 > 0``), ``Kp_lo > 0`` and ``Kd_lo > 0``
   (``q0``, ``q1`` cannot vanish) and a Hurwitz centre member (one stable member);
2. ``[0, cutoff]`` (Fujiwara-type bound on the zeros of the even and odd parts) is
   split into intervals; on each, either the *modulus test*
   ``min |s^2 D(jw)| > max |b (Kp + j w Kd)|`` holds on the whole interval, or a
   direction ``d`` (Gilbert's nearest-point iteration with the exact support
   oracle) gives ``f_d(w_c) > L h`` with the interval-arithmetic Lipschitz bound
   ``L`` of the directional derivative;
3. failing intervals are bisected; where the hull of the whole box's value set
   contains 0 (near the steering machine's resonance it wraps around the origin)
   the interval is re-tested on a partition of the actuator box into sub-boxes
   (``DEFAULT_LEVELS``), every sub-box needing its own proof;
4. the zero-exclusion principle then gives robust stability of the cell.

Each certified cell keeps its data (intervals, partition, directions, margins,
Lipschitz bounds): :meth:`CertifiedRegion.verify` re-checks it without search.

References
----------
B. R. Barmish, *New Tools for Robustness of Linear Systems*, 1994, ch. 7, 14.
E. G. Gilbert, SIAM J. Control 4 (1966) (nearest point of a convex set).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

import robustyaw.region.yaw_kernel as K

__all__ = [
    "UncertaintyBox",
    "IntervalCertificates",
    "CellCertificates",
    "CertifiedRegion",
    "certify_cells",
    "certified_quadtree",
    "verify_certificates",
    "DEFAULT_LEVELS",
]

ActuatorBound = Literal["exact", "multilinear"]

#: Actuator partitions (tau1, tau2, zeta splits) tried in turn on a frequency
#: interval whose value-set hull appears to contain 0: near the steering machine's
#: resonance the whole box's value set wraps around the origin, its sub-boxes' do not.
DEFAULT_LEVELS: tuple[tuple[int, int, int], ...] = ((1, 1, 1), (1, 3, 3), (2, 6, 6))


@dataclass(frozen=True)
class UncertaintyBox:
    """Intervals of the yaw family's non-gain parameters (tau1, tau2 in s; b in 1/s^2).

    ``actuator_bound``: ``"exact"`` minimises over the true (tau1, tau2, zeta) box,
    ``"multilinear"`` over the (tau1, s2, r) over-bound (see the module docstring).
    """

    tau1: tuple[float, float]
    tau2: tuple[float, float]
    zeta: tuple[float, float]
    b: tuple[float, float]
    actuator_bound: ActuatorBound = "exact"

    def __post_init__(self) -> None:
        if self.actuator_bound not in ("exact", "multilinear"):
            raise ValueError("`actuator_bound` must be 'exact' or 'multilinear', "
                             f"got {self.actuator_bound!r}")

    @classmethod
    def from_scenario(cls, scenario, actuator_bound: ActuatorBound = "exact") -> UncertaintyBox:
        """The scenario's actuator box and exact ``b = -a_psidelta`` range."""
        return cls(scenario.tau1, scenario.tau2, scenario.zeta, scenario.b_range,
                   actuator_bound)

    @property
    def exact(self) -> bool:
        """True for the exact actuator minimisation."""
        return self.actuator_bound == "exact"

    def rows(self, cells: np.ndarray) -> np.ndarray:
        """Kernel rows ``(N, 12)`` for gain cells ``(N, 4)``."""
        return K.make_boxes(cells, self.tau1, self.tau2, self.zeta, self.b)


@dataclass(frozen=True, eq=False)
class IntervalCertificates:
    """Certified frequency intervals at one actuator partition ``splits``.

    Row ``j``: cell index ``cell[j]``, interval ``[wl[j], wh[j]]`` (rad/s) and, per
    sub-box ``s`` of the partition, the unit direction ``direction[j, s]`` (0 marks
    the modulus test), the normalised margin and the Lipschitz bound used.
    """

    splits: tuple[int, int, int]
    cell: np.ndarray
    wl: np.ndarray
    wh: np.ndarray
    direction: np.ndarray
    margin: np.ndarray
    lipschitz: np.ndarray

    def select(self, keep: np.ndarray, remap: np.ndarray) -> IntervalCertificates:
        """Rows ``keep`` with cell indices mapped through ``remap``."""
        return IntervalCertificates(self.splits, remap[self.cell[keep]], self.wl[keep],
                                    self.wh[keep], self.direction[keep], self.margin[keep],
                                    self.lipschitz[keep])


@dataclass(frozen=True, eq=False)
class CellCertificates:
    """Outcome of :func:`certify_cells`: which cells passed and their certificates."""

    passed: np.ndarray
    cutoff: np.ndarray
    parts: tuple[IntervalCertificates, ...]
    n_evaluated: int

    @property
    def n_intervals(self) -> int:
        """Number of certified frequency intervals."""
        return int(sum(p.wl.size for p in self.parts))

    @property
    def min_margin(self) -> float:
        """Smallest normalised margin of any stored interval (nan if none)."""
        vals = [p.margin.min() for p in self.parts if p.margin.size]
        return float(min(vals)) if vals else float("nan")


def _run(wl, wh, q, iterations, rtol, exact, chunk):
    m = np.empty(wl.size)
    d = np.empty(wl.size, dtype=complex)
    raw = np.empty(wl.size)
    for i in range(0, wl.size, chunk):
        sl = slice(i, i + chunk)
        m[sl], d[sl], raw[sl] = K.evaluate_intervals(wl[sl], wh[sl], q[sl], iterations, rtol,
                                                 exact)
    return m, d, raw


def certify_cells(
    cells: np.ndarray,
    box: UncertaintyBox,
    *,
    levels: tuple[tuple[int, int, int], ...] = DEFAULT_LEVELS,
    n_initial: int = 32,
    max_freq_depth: int = 16,
    max_intervals_per_cell: int = 3000,
    iterations: int = 8,
    rtol: float = 1e-9,
    chunk: int = 200_000,
) -> CellCertificates:
    """Run the value-set test on gain cells ``(N, 4) = (kp_lo, kp_hi, kd_lo, kd_hi)``.

    All (cell, frequency interval, sub-box) rows are processed as flat arrays. An
    interval passes when every sub-box of its partition passes (modulus test or a
    separating direction with margin above the Lipschitz term). A failing interval is
    bisected; one whose hull appears to contain 0 (raw margin <= 0) moves to the next
    partition of ``levels`` instead, and kills its cell at the last one. A cell also
    dies beyond ``max_intervals_per_cell`` pending intervals or ``max_freq_depth``
    rounds. Cells need ``kp_lo > 0``, ``kd_lo > 0`` (``q0 = b Kp``, ``q1 = b Kd`` must
    not vanish) and a Hurwitz centre member (zero exclusion alone would also pass a
    family that is unstable throughout).

    Examples
    --------
    >>> from robustyaw.model.scenario import Scenario
    >>> box = UncertaintyBox.from_scenario(Scenario.paper())
    >>> cert = certify_cells(np.array([[1.3, 1.36, 0.19, 0.21]]), box)
    >>> bool(cert.passed[0])
    True
    """
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    n = cells.shape[0]
    q = box.rows(cells)
    alive = (cells[:, 0] > 0) & (cells[:, 2] > 0) & K.centre_stable(q)
    cut = K.cutoff(q)
    ids = np.repeat(np.flatnonzero(alive), n_initial)
    frac = np.tile(np.arange(n_initial), int(alive.sum()))
    wl = cut[ids] * frac / n_initial
    wh = cut[ids] * (frac + 1) / n_initial
    lev = np.zeros(ids.size, dtype=int)
    rec: list[list] = [[] for _ in levels]
    n_eval = 0
    for _round in range(max_freq_depth + 1):
        if not ids.size:
            break
        nxt = []
        for L, splits in enumerate(levels):
            sel = lev == L
            if not sel.any():
                continue
            I, A, B = ids[sel], wl[sel], wh[sel]
            S = int(np.prod(splits))
            qq = K.partition(q[I], splits) if S > 1 else q[I]
            m, d, raw = _run(np.repeat(A, S), np.repeat(B, S), qq, iterations, rtol,
                             box.exact, chunk)
            n_eval += m.size
            m, d, raw = m.reshape(-1, S), d.reshape(-1, S), raw.reshape(-1, S)
            good = (m > rtol).all(axis=1)
            zero = ~good & (raw <= 0).any(axis=1)
            if good.any():
                g = np.flatnonzero(good)
                _, _, _, lip = K.margin(np.where(d[g] == 0, 1.0, d[g]).ravel(),
                                        np.repeat(A[g], S), np.repeat(B[g], S),
                                        qq.reshape(-1, S, 12)[g].reshape(-1, 12), box.exact)
                lip = np.where(d[g] == 0, 0.0, lip.reshape(-1, S))
                rec[L].append((I[g], A[g], B[g], d[g], m[g], lip))
            if L + 1 < len(levels):
                nxt.append((I[zero], A[zero], B[zero], np.full(int(zero.sum()), L + 1)))
            else:
                alive[I[zero]] = False
            bis = ~good & ~zero
            mid = 0.5 * (A[bis] + B[bis])
            nxt.append((np.r_[I[bis], I[bis]], np.r_[A[bis], mid], np.r_[mid, B[bis]],
                        np.full(2 * int(bis.sum()), L)))
        ids, wl, wh, lev = (np.concatenate([x[k] for x in nxt]) for k in range(4))
        keep = alive[ids]
        ids, wl, wh, lev = ids[keep], wl[keep], wh[keep], lev[keep]
        over = np.bincount(ids, minlength=n) > max_intervals_per_cell
        alive[over] = False
        keep = alive[ids]
        ids, wl, wh, lev = ids[keep], wl[keep], wh[keep], lev[keep]
    if ids.size:
        alive[np.unique(ids)] = False
    parts = []
    for L, splits in enumerate(levels):
        S = int(np.prod(splits))
        if rec[L]:
            cols = [np.concatenate([r[k] for r in rec[L]]) for k in range(6)]
        else:
            cols = [np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros((0, S), complex),
                    np.zeros((0, S)), np.zeros((0, S))]
        ok = alive[cols[0]]
        order = np.lexsort((cols[1][ok], cols[0][ok]))
        parts.append(IntervalCertificates(tuple(splits), *(c[ok][order] for c in cols)))
    return CellCertificates(alive, cut, tuple(parts), n_eval)


def verify_certificates(cells, box: UncertaintyBox, parts, rtol: float = 1e-9) -> np.ndarray:
    """Re-check stored certificates without search; a bool per cell.

    For every cell: ``kp_lo > 0``, ``kd_lo > 0``; its intervals (over all parts) are
    contiguous from 0 to at least the recomputed cut-off; for every interval and
    sub-box of the stored partition the margin recomputed at the stored breakpoints
    with the stored direction and the stored Lipschitz bound exceeds ``rtol`` (a zero
    direction: the modulus test, recomputed), and the stored Lipschitz bound is not
    below the one recomputed by interval arithmetic; the centre member is Hurwitz.
    """
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    n = cells.shape[0]
    q = box.rows(cells)
    ok = (cells[:, 0] > 0) & (cells[:, 2] > 0) & K.centre_stable(q)
    all_c, all_l, all_h = [], [], []
    for p in parts:
        S = int(np.prod(p.splits))
        if not p.cell.size:
            continue
        qq = K.partition(q[p.cell], p.splits) if S > 1 else q[p.cell]
        d = p.direction.ravel()
        mod = np.abs(d)
        by_mod = mod == 0
        d = np.where(by_mod, 1.0, d / np.where(by_mod, 1.0, mod))
        A, B = np.repeat(p.wl, S), np.repeat(p.wh, S)
        w, h = 0.5 * (A + B), 0.5 * (B - A)
        # margin with the *stored* Lipschitz bound, which must be a valid bound
        fmin, sup = K.support(d, w, qq, box.exact)
        lip_stored = p.lipschitz.ravel()
        scale = np.abs(K.centre_image(w, qq)) + np.abs(sup) + lip_stored * h
        m = (fmin - lip_stored * h) / scale
        l_re, l_im = K.lipschitz(A, B, qq)
        lip = np.abs(d.real) * l_re + np.abs(d.imag) * l_im
        mm = K.modulus_margin(A, B, qq)
        good = np.where(by_mod, mm > rtol, (m > rtol) & (lip_stored >= lip * (1 - 1e-12)))
        ok[np.unique(p.cell[~good.reshape(-1, S).all(axis=1)])] = False
        all_c.append(p.cell)
        all_l.append(p.wl)
        all_h.append(p.wh)
    if not all_c:
        return np.zeros(n, dtype=bool)
    ic, lo, hi = np.concatenate(all_c), np.concatenate(all_l), np.concatenate(all_h)
    order = np.lexsort((lo, ic))
    ic, lo, hi = ic[order], lo[order], hi[order]
    ok &= np.bincount(ic, minlength=n) > 0
    first = np.r_[True, ic[1:] != ic[:-1]]
    last = np.r_[ic[1:] != ic[:-1], True]
    ok[ic[first & (lo != 0.0)]] = False
    gap = ~first[1:] & (lo[1:] != hi[:-1])
    ok[ic[1:][gap]] = False
    cut = K.cutoff(q)
    ok[ic[last & (hi < cut[ic] * (1 - 1e-12))]] = False
    return ok


@dataclass(frozen=True, eq=False)
class CertifiedRegion:
    """A union of gain cells, each certified robustly stable by the value-set test.

    Every cell ``[kp_lo, kp_hi] x [kd_lo, kd_hi]`` (rows of :attr:`cells`) is proven
    stable for the whole actuator box and every ``b = -a_psidelta`` of the burn
    window: a proof, not sampled evidence. :meth:`verify` re-checks a cell from its
    stored frequency breakpoints, directions and Lipschitz bounds, with no search.

    Attributes
    ----------
    cells : numpy.ndarray, shape (N, 4)
        ``(kp_lo, kp_hi, kd_lo, kd_hi)`` per certified cell.
    box : UncertaintyBox
    certificates : CellCertificates
        Flat interval data; ``interval_cell`` indexes :attr:`cells`.
    geometry : shapely geometry
        Union of the cells.
    details : dict
        Counts per quadtree level, number of evaluations, timing.
    """

    cells: np.ndarray
    box: UncertaintyBox
    certificates: CellCertificates
    geometry: object
    details: dict

    @property
    def area(self) -> float:
        """Total area of the (disjoint) certified cells."""
        c = self.cells
        return float(np.sum((c[:, 1] - c[:, 0]) * (c[:, 3] - c[:, 2])))

    @property
    def polygons(self) -> list[np.ndarray]:
        """Exterior rings of the union, as (N, 2) arrays."""
        import shapely

        return [np.asarray(g.exterior.coords) for g in shapely.get_parts(self.geometry)
                if not g.is_empty]

    def contains(self, kp, kd) -> np.ndarray:
        """True where ``(kp, kd)`` lies in a certified cell (closed cells; broadcast)."""
        kp, kd = np.broadcast_arrays(np.asarray(kp, float), np.asarray(kd, float))
        flat_p, flat_d = kp.ravel(), kd.ravel()
        out = np.zeros(flat_p.size, dtype=bool)
        c = self.cells
        for i in range(0, flat_p.size, 2048):
            p, d = flat_p[i:i + 2048, None], flat_d[i:i + 2048, None]
            inside = (p >= c[:, 0]) & (p <= c[:, 1]) & (d >= c[:, 2]) & (d <= c[:, 3])
            out[i:i + 2048] = inside.any(axis=1)
        return out.reshape(kp.shape)

    def _verify(self, which: np.ndarray) -> np.ndarray:
        remap = -np.ones(self.cells.shape[0], dtype=int)
        remap[which] = np.arange(which.size)
        parts = [p.select(remap[p.cell] >= 0, remap) for p in self.certificates.parts]
        return verify_certificates(self.cells[which], self.box, parts)

    def certificate(self, cell_index: int) -> dict:
        """The stored certificate of one cell, as plain data.

        Cell bounds, the parameter box, and per actuator partition used: the
        sub-boxes (tau1, tau2, zeta bounds), the frequency intervals (breakpoints),
        directions (``[re, im]``; ``[0, 0]`` marks the modulus test), margins and
        Lipschitz bounds; plus the cut-off and the minimum margin.
        """
        self._check(cell_index)
        c = self.cells[cell_index]
        q = self.box.rows(c[None])
        parts = []
        margins = []
        for p in self.certificates.parts:
            sel = p.cell == cell_index
            if not sel.any():
                continue
            sub = K.partition(q, p.splits)[:, K.T1_LO:K.Z_HI + 1]
            parts.append({
                "splits": list(p.splits),
                "sub_boxes": sub.reshape(-1, 3, 2).tolist(),
                "intervals": np.stack([p.wl[sel], p.wh[sel]], 1).tolist(),
                "directions": np.stack([p.direction[sel].real, p.direction[sel].imag],
                                       -1).tolist(),
                "margins": p.margin[sel].tolist(),
                "lipschitz": p.lipschitz[sel].tolist(),
            })
            margins.append(p.margin[sel].min())
        return {
            "cell": {"kp": [float(c[0]), float(c[1])], "kd": [float(c[2]), float(c[3])]},
            "box": {"tau1": list(self.box.tau1), "tau2": list(self.box.tau2),
                    "zeta": list(self.box.zeta), "b": list(self.box.b),
                    "actuator_bound": self.box.actuator_bound},
            "frequency_cutoff": float(K.cutoff(q)[0]),
            "min_margin": float(min(margins)) if margins else None,
            "partitions": parts,
        }

    def _check(self, cell_index: int) -> None:
        if not 0 <= cell_index < self.cells.shape[0]:
            raise IndexError(f"`cell_index` must be in [0, {self.cells.shape[0]}), "
                             f"got {cell_index}")

    def verify(self, cell_index: int) -> bool:
        """Re-check one cell from its stored certificate (no search)."""
        self._check(cell_index)
        return bool(self._verify(np.array([cell_index]))[0])

    def verify_all(self) -> np.ndarray:
        """Re-check every cell (vectorised); a bool per cell."""
        return self._verify(np.arange(self.cells.shape[0]))

    def summary(self) -> str:
        """A short human-readable account."""
        c = self.certificates
        return (f"certified region (proof, value-set zero exclusion): area {self.area:.4g} in "
                f"{self.cells.shape[0]} cells, {c.n_intervals} frequency intervals, "
                f"min normalised margin {c.min_margin:.3g}; actuator bound "
                f"{self.box.actuator_bound}")

    def plot(self, ax=None, **fill_kwargs):
        """Fill the certified cells' union; return the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        kw = {"color": "tab:green", "alpha": 0.5, **fill_kwargs}
        for i, p in enumerate(self.polygons):
            ax.fill(p[:, 0], p[:, 1], label="certified (proof)" if i == 0 else None, **kw)
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        return ax

    def to_dict(self) -> dict:
        """JSON-ready summary (cells as lists, counts)."""
        return {
            "area": self.area,
            "n_cells": int(self.cells.shape[0]),
            "n_intervals": self.certificates.n_intervals,
            "min_normalised_margin": self.certificates.min_margin,
            "intervals_per_partition": {
                "x".join(map(str, p.splits)): int(p.wl.size) for p in self.certificates.parts
            },
            "cells": self.cells.tolist(),
            "polygons": [p.tolist() for p in self.polygons],
            "box": {"tau1": list(self.box.tau1), "tau2": list(self.box.tau2),
                    "zeta": list(self.box.zeta), "b": list(self.box.b),
                    "actuator_bound": self.box.actuator_bound},
            "details": {k: v for k, v in self.details.items()},
        }


def _split(cells: np.ndarray) -> np.ndarray:
    kpm = 0.5 * (cells[:, 0] + cells[:, 1])
    kdm = 0.5 * (cells[:, 2] + cells[:, 3])
    parts = [
        np.stack([cells[:, 0], kpm, cells[:, 2], kdm], 1),
        np.stack([kpm, cells[:, 1], cells[:, 2], kdm], 1),
        np.stack([cells[:, 0], kpm, kdm, cells[:, 3]], 1),
        np.stack([kpm, cells[:, 1], kdm, cells[:, 3]], 1),
    ]
    return np.concatenate(parts)


def certified_quadtree(
    box: UncertaintyBox,
    window: tuple[tuple[float, float], tuple[float, float]],
    *,
    grid: tuple[int, int] = (32, 32),
    max_depth: int = 4,
    centre_ok=None,
    may_meet=None,
    progress=None,
    **kwargs,
) -> CertifiedRegion:
    """Certify gain cells by quadtree refinement from a coarse grid over ``window``.

    ``centre_ok(kp, kd) -> bool array``: False when a sampled member is unstable at the
    point; such a cell cannot pass and is not tested. ``may_meet(cells) -> bool
    array``: False when a cell lies wholly outside the sampled region; it is dropped
    (nothing in it can be certified). Cells failing the test are split into four
    down to ``max_depth``. ``kwargs`` go to :func:`certify_cells`.

    Examples
    --------
    >>> box = UncertaintyBox((0.001, 0.002), (0.02, 0.021), (0.35, 0.4), (1.6, 1.8))
    >>> reg = certified_quadtree(box, ((0.0, 10.0), (0.0, 1.0)), grid=(4, 4), max_depth=2)
    >>> bool(reg.contains(1.33, 0.2)), bool(reg.verify_all().all())
    (True, True)
    """
    import shapely

    (p0, p1), (d0, d1) = window
    kp = np.linspace(p0, p1, grid[0] + 1)
    kd = np.linspace(d0, d1, grid[1] + 1)
    P0, D0 = np.meshgrid(kp[:-1], kd[:-1], indexing="ij")
    P1, D1 = np.meshgrid(kp[1:], kd[1:], indexing="ij")
    cells = np.stack([P0.ravel(), P1.ravel(), D0.ravel(), D1.ravel()], 1)
    acc_cells, parts = [], []
    levels = []
    n_eval = 0
    offset = 0
    for depth in range(max_depth + 1):
        if may_meet is not None and cells.size:
            cells = cells[may_meet(cells)]
        testable = (cells[:, 0] > 0) & (cells[:, 2] > 0)
        if centre_ok is not None and cells.size:
            testable &= centre_ok(cells[:, :2].mean(1), cells[:, 2:].mean(1))
        tested = cells[testable]
        cert = certify_cells(tested, box, **kwargs)
        n_eval += cert.n_evaluated
        ok_idx = np.flatnonzero(cert.passed)
        remap = -np.ones(tested.shape[0], dtype=int)
        remap[ok_idx] = offset + np.arange(ok_idx.size)
        acc_cells.append(tested[ok_idx])
        parts.append([p.select(np.ones(p.cell.size, bool), remap) for p in cert.parts])
        offset += ok_idx.size
        levels.append({"depth": depth, "cells": int(cells.shape[0]),
                       "tested": int(tested.shape[0]), "certified": int(ok_idx.size)})
        if progress is not None:
            progress(depth, max_depth, levels[-1])
        failed = np.concatenate([cells[~testable], tested[~cert.passed]])
        if depth == max_depth or not failed.size:
            break
        cells = _split(failed)
    all_cells = np.concatenate(acc_cells) if acc_cells else np.zeros((0, 4))
    merged_parts = []
    for L in range(len(parts[0]) if parts else 0):
        ps = [lvl[L] for lvl in parts]
        merged_parts.append(IntervalCertificates(
            ps[0].splits, *(np.concatenate([getattr(p, f) for p in ps])
                            for f in ("cell", "wl", "wh", "direction", "margin", "lipschitz"))))
    merged = CellCertificates(np.ones(all_cells.shape[0], dtype=bool),
                              K.cutoff(box.rows(all_cells)), tuple(merged_parts), n_eval)
    boxes = shapely.box(all_cells[:, 0], all_cells[:, 2], all_cells[:, 1], all_cells[:, 3])
    geometry = shapely.union_all(boxes) if len(boxes) else shapely.Polygon()
    details = {"levels": levels, "grid": list(grid), "max_depth": max_depth,
               "n_interval_evaluations": n_eval}
    return CertifiedRegion(all_cells, box, merged, geometry, details)

"""One certified engine for any parametric family: value-set zero exclusion on cells.

A *cell* is a box of gains (``k1``, ``k2``; for a family without gains, fixed
values). The engine proves that every member ``p(s; k, q)`` with ``k`` in the cell
and ``q`` in the parameter box is Hurwitz, by the zero-exclusion principle
(Barmish 1994, ch. 7):

1. *degree invariance*: the leading coefficient keeps its sign on the box
   (Bernstein bounds);
2. *one stable member*: the centre member is Hurwitz (Routh);
3. *zero exclusion*: ``p(jw) != 0`` for every ``w >= 0`` and every member. Beyond a
   cut-off ``W`` no zero is possible (Fujiwara-type bound, from the oracle);
   ``[0, W] x cell x box`` is covered by boxes on each of which either a Rouche
   test or a direction ``d`` with ``min Re(conj(d) p) > 0`` (the oracle's sound
   lower bound, :mod:`robustyaw.region.oracles`) proves exclusion.

The cover is built by **branch and bound**: a box that fails is split, along the
frequency when the bound is lost to the interval's width, along the parameter
that spreads the value set most when the value set's hull at the centre
frequency appears to contain 0 (near a lightly damped resonance the whole box's
value set wraps around the origin; its sub-boxes' do not). Directions come from
Gilbert's nearest-point iteration on the oracle's support points.

Each cell's certificate is the list of its boxes, stored as **split codes** (the
sequence of (dimension, half) choices from the cell's root box), the direction
used on each (0 for the Rouche test) and the cut-off. :func:`verify_cells`
re-derives every box from its code, checks that the codes are the leaves of one
complete binary tree (so the boxes cover the root exactly: prefix-free, siblings
split the same dimension, Kraft sum 1 in integers) and re-evaluates every bound;
with ``rigorous=True`` every bound is re-evaluated in outward-rounded ball
arithmetic (python-flint) and the centre member's Routh test in exact rationals.

References
----------
B. R. Barmish, *New Tools for Robustness of Linear Systems*, 1994, ch. 7 and 14.
E. G. Gilbert, SIAM J. Control 4 (1966) 61-80 (nearest point of a convex set).
J. Garloff, Interval Computations 2 (1993) (Bernstein range enclosure).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.errors import RegionError
from robustyaw.region.exact import exact_centre_and_degree
from robustyaw.region.oracles import GUARD

__all__ = ["EngineSettings", "CellCertificates", "certify_cells", "verify_cells",
           "cover_is_complete", "full_boxes", "replay_boxes", "MAX_CODE"]

#: Relative move of the nearest-point estimate below which a box's iteration stops.
STALL = 1e-3

#: Longest split code (splits from a cell's root box to one of its boxes).
MAX_CODE = 56


@dataclass(frozen=True)
class EngineSettings:
    """Branch-and-bound limits of :func:`certify_cells`.

    Parameters
    ----------
    initial_splits : int or None
        The frequency range ``[0, W]`` starts as ``2**initial_splits`` intervals
        (None: the oracle's ``initial_splits``, else 3).
    iterations : int
        Gilbert iterations (directions tried) per box and round.
    max_boxes_per_cell : int
        A cell needing more boxes is given up (the gain quadtree splits it).
    max_param_splits : int
        Most parameter splits along one branch.
    cell_batch : int
        Cells processed together (bounds memory: at most ``cell_batch *
        max_boxes_per_cell`` boxes are pending).
    chunk : int
        Boxes per vectorised oracle call.
    """

    initial_splits: int | None = None
    iterations: int = 8
    max_boxes_per_cell: int = 3000
    max_param_splits: int = 14
    cell_batch: int = 1024
    chunk: int = 60_000

    def __post_init__(self) -> None:
        for name, lo, hi in (("initial_splits", 0, 12), ("iterations", 1, 64),
                             ("max_boxes_per_cell", 4, 10**6), ("max_param_splits", 0, 40),
                             ("cell_batch", 1, 10**6), ("chunk", 100, 10**7)):
            v = getattr(self, name)
            if name == "initial_splits" and v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise RegionError(f"`{name}` must be an integer in [{lo}, {hi}], got {v!r}")


@dataclass(frozen=True, eq=False)
class CellCertificates:
    """Certificates of the cells that passed, as flat arrays.

    ``cells`` (N, 4): ``(k1_lo, k1_hi, k2_lo, k2_hi)``; ``cutoff`` (N,): the ``W``
    covered. Box ``j`` belongs to cell ``cell[j]``; ``code[j, :length[j]]`` is its
    split code (byte ``2 * dim + half``, dim 0 = frequency, 1-2 = gains,
    3+ = parameters); ``direction[j]`` is the unit direction (0: Rouche test) and
    ``margin[j]`` the normalised float margin ``lb / mag`` found. ``boxes`` (N, m, 2),
    when given, are per-cell parameter boxes that replace the family's box (e.g. a
    scaled actuator box per cell in a tolerance map).
    """

    cells: np.ndarray
    cutoff: np.ndarray
    cell: np.ndarray
    code: np.ndarray
    length: np.ndarray
    direction: np.ndarray
    margin: np.ndarray
    stats: dict = field(default_factory=dict)
    boxes: np.ndarray | None = None

    @property
    def n_boxes(self) -> int:
        """Number of stored boxes."""
        return int(self.cell.size)

    @property
    def min_margin(self) -> float:
        """Smallest normalised margin (nan if none)."""
        return float(self.margin.min()) if self.margin.size else float("nan")

    def select(self, keep: np.ndarray) -> CellCertificates:
        """The certificates of cells ``keep`` (indices), renumbered."""
        keep = np.asarray(keep, dtype=int)
        remap = -np.ones(self.cells.shape[0], dtype=int)
        remap[keep] = np.arange(keep.size)
        rows = remap[self.cell] >= 0
        return CellCertificates(self.cells[keep], self.cutoff[keep], remap[self.cell[rows]],
                                self.code[rows], self.length[rows], self.direction[rows],
                                self.margin[rows], dict(self.stats),
                                None if self.boxes is None else self.boxes[keep])

    @staticmethod
    def concatenate(parts: list[CellCertificates]) -> CellCertificates:
        """Join certificates of disjoint cell sets."""
        if not parts:
            return CellCertificates(np.zeros((0, 4)), np.zeros(0), np.zeros(0, int),
                                    np.zeros((0, MAX_CODE), np.uint8), np.zeros(0, np.uint8),
                                    np.zeros(0, complex), np.zeros(0))
        offs = np.cumsum([0] + [p.cells.shape[0] for p in parts[:-1]])
        has = [p.boxes is not None for p in parts]
        if any(has) and not all(has):
            raise RegionError("cannot join certificates with and without per-cell boxes")
        return CellCertificates(
            np.concatenate([p.cells for p in parts]), np.concatenate([p.cutoff for p in parts]),
            np.concatenate([p.cell + o for p, o in zip(parts, offs, strict=True)]),
            np.concatenate([p.code for p in parts]), np.concatenate([p.length for p in parts]),
            np.concatenate([p.direction for p in parts]),
            np.concatenate([p.margin for p in parts]), {},
            np.concatenate([p.boxes for p in parts]) if all(has) else None)


def full_boxes(family, cells: np.ndarray, boxes: np.ndarray | None = None):
    """Root boxes ``(zlo, zhi)`` over ``(k1, k2, q...)`` (no frequency) per cell.

    ``boxes`` (N, m, 2): per-cell parameter boxes (default: the family's box).
    """
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    n = cells.shape[0]
    m = family.n_params
    if boxes is None:
        plo = np.broadcast_to(family.lower, (n, m))
        phi = np.broadcast_to(family.upper, (n, m))
    else:
        boxes = np.asarray(boxes, dtype=float)
        if boxes.shape != (n, m, 2) or not np.all(np.isfinite(boxes)) \
                or np.any(boxes[:, :, 0] > boxes[:, :, 1]):
            raise RegionError(f"`boxes` must be finite intervals of shape ({n}, {m}, 2), "
                              f"got shape {boxes.shape}")
        plo, phi = boxes[:, :, 0], boxes[:, :, 1]
    return (np.concatenate([cells[:, [0, 2]], plo], axis=1),
            np.concatenate([cells[:, [1, 3]], phi], axis=1))


def _degree_ok(family, vlo, vhi) -> np.ndarray:
    lo, hi = family.coefficient_bounds(vlo[:, 2:], vhi[:, 2:], vlo[:, :2], vhi[:, :2],
                                       powers=[family.degree])
    return (lo[:, 0] > 0) | (hi[:, 0] < 0)


def _centre_ok(family, vlo, vhi) -> np.ndarray:
    zc = 0.5 * (vlo + vhi)
    c = family.evaluate_tensor(zc)[:, ::-1]
    return hurwitz_stable(c)


def _wants_hurwitz(oracle) -> bool:
    """False only for an oracle whose own member test replaces the Hurwitz centre (a
    boundary that is not the imaginary axis of a Hurwitz family, e.g. the line
    ``Re s = -sigma`` of a shifted family); such an oracle must have ``member_ok``."""
    if getattr(oracle, "hurwitz_centre", True):
        return True
    if not hasattr(oracle, "member_ok"):
        raise RegionError(f"oracle {type(oracle).__name__} drops the Hurwitz centre test "
                          f"without a member test of its own")
    return False


def _hurwitz_centre(oracle, vlo, vhi) -> np.ndarray:
    if _wants_hurwitz(oracle):
        return _centre_ok(oracle.family, vlo, vhi)
    return np.ones(vlo.shape[0], dtype=bool)


def _nearest_on_segment(a, b):
    step = b - a
    den = np.abs(step) ** 2
    t = np.where(den > 0, -(np.conj(a) * step).real / np.where(den > 0, den, 1.0), 0.0)
    return a + np.clip(t, 0.0, 1.0) * step


def _evaluate(oracle, zlo, zhi, iterations):
    """Best direction per box: ``(passed, direction, margin, hull_zero)``."""
    K = zlo.shape[0]
    ctx = oracle.prepare(zlo, zhi)
    best = np.full(K, -np.inf)
    best_d = np.zeros(K, complex)
    raw_best = np.full(K, -np.inf)
    mod = oracle.modulus(ctx)
    if mod is not None:
        best = np.where(mod > GUARD, mod, best)
        raw_best = np.where(mod > GUARD, np.inf, raw_best)
    idx = np.flatnonzero(~(best > GUARD))
    if hasattr(oracle, "centre_image"):   # p(jw_c) at the box centres from prepared data
        x = prev = oracle.centre_image(ctx, idx)
    else:
        wc = 0.5 * (zlo[idx, 0] + zhi[idx, 0])
        zc = 0.5 * (zlo[idx, 1:] + zhi[idx, 1:])
        x = prev = oracle.image(wc, zc)
    parts = hasattr(oracle, "bound_parts")
    for _ in range(iterations):
        if not idx.size:
            break
        m = np.abs(x)
        d = np.where(m > 0, x / np.where(m > 0, m, 1.0), 1.0)
        if parts:    # the support point only of the boxes that go on
            lb, mag, raw, aux = oracle.bound_parts(d, ctx, idx)
        else:
            lb, mag, s, raw = oracle.bound(d, ctx, idx)
        with np.errstate(divide="ignore", invalid="ignore"):
            norm = np.where(mag > 0, lb / mag, -np.inf)
            rnorm = np.where(mag > 0, raw / mag, -np.inf)
        better = norm > best[idx]
        best[idx] = np.where(better, norm, best[idx])
        best_d[idx] = np.where(better, d, best_d[idx])
        raw_best[idx] = np.maximum(raw_best[idx], rnorm)
        going = np.flatnonzero(~(best[idx] > GUARD))
        s = oracle.support(ctx, aux, going) if parts else s[going]
        x, prev = x[going], prev[going]
        x1, x2 = _nearest_on_segment(x, s), _nearest_on_segment(prev, s)
        xn = np.where(np.abs(x2) < np.abs(x1), x2, x1)
        # a box whose nearest-point estimate no longer moves gets the same direction
        # again: it stops here (and is split) instead of repeating the same bound
        moving = np.abs(xn - x) > STALL * np.abs(x)
        idx, x, prev = idx[going][moving], xn[moving], s[moving]
    passed = best > GUARD
    hull_zero = ~passed & ~(raw_best > GUARD)
    return passed, best_d, best, hull_zero


def _split_dim(oracle, zlo, zhi, nq_start: int) -> np.ndarray:
    """Parameter dimension whose interval moves ``p(jw_c)`` most (per box)."""
    K, nz = zlo.shape
    wc = 0.5 * (zlo[:, 0] + zhi[:, 0])
    zc = 0.5 * (zlo + zhi)
    spread = np.zeros((K, nz))
    for j in range(nq_start, nz):
        if not np.any(zhi[:, j] > zlo[:, j]):
            continue
        a, b = zc.copy(), zc.copy()
        a[:, j], b[:, j] = zlo[:, j], zhi[:, j]
        spread[:, j] = np.abs(oracle.image(wc, a[:, 1:]) - oracle.image(wc, b[:, 1:]))
    spread[:, :nq_start] = -1.0
    return np.argmax(spread, axis=1)


def _child(zlo, zhi, dims, half):
    lo, hi = zlo.copy(), zhi.copy()
    r = np.arange(lo.shape[0])
    mid = 0.5 * (zlo[r, dims] + zhi[r, dims])
    if half == 0:
        hi[r, dims] = mid
    else:
        lo[r, dims] = mid
    return lo, hi


def certify_cells(oracle, cells, *, settings: EngineSettings | None = None,
                  deadline: float | None = None, boxes: np.ndarray | None = None,
                  max_boxes: int | None = None) -> tuple[np.ndarray, CellCertificates]:
    """Certify gain cells ``(N, 4)``; returns ``(passed, certificates of passed cells)``.

    ``max_boxes``: the work budget, boxes evaluated by the oracle over the whole call; a
    round of boxes that would exceed it is not evaluated and the cells still undecided
    fail (``stats["out_of_budget"]`` counts them): identical calls give identical
    results. ``deadline`` (a ``time.perf_counter()`` value, opt-in): cells still
    undecided then fail too (``stats["timed_out"]``; machine-dependent).
    ``boxes`` (N, m, 2) gives each cell its own parameter box (default: the family's).

    Examples
    --------
    >>> from robustyaw.family.yaw import YawFamily
    >>> from robustyaw.region.yaw_oracle import YawOracle
    >>> fam = YawFamily((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), (1.003, 2.791))
    >>> ok, cert = certify_cells(YawOracle(fam), [[1.3, 1.36, 0.19, 0.21]])
    >>> bool(ok[0]), bool(verify_cells(YawOracle(fam), cert).all())
    (True, True)
    """
    st = settings or EngineSettings()
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    N = cells.shape[0]
    passed = np.zeros(N, dtype=bool)
    parts = []
    if max_boxes is not None and (isinstance(max_boxes, bool) or not isinstance(
            max_boxes, int | np.integer) or max_boxes < 0):
        raise RegionError(f"`max_boxes` must be None or an integer >= 0, got {max_boxes!r}")
    stats = {"boxes_evaluated": 0, "timed_out": 0, "out_of_budget": 0}
    for b0 in range(0, N, st.cell_batch):
        sel = np.arange(b0, min(N, b0 + st.cell_batch))
        if deadline is not None and time.perf_counter() > deadline:
            stats["timed_out"] += sel.size
            continue
        left = None if max_boxes is None else int(max_boxes) - stats["boxes_evaluated"]
        if left is not None and left <= 0:
            stats["out_of_budget"] += sel.size
            continue
        ok, cert, ev, to, over = _certify_batch(
            oracle, cells[sel], st, deadline,
            None if boxes is None else np.asarray(boxes)[sel], left)
        passed[sel] = ok
        stats["boxes_evaluated"] += ev
        stats["timed_out"] += to
        stats["out_of_budget"] += over
        parts.append(cert)
    cert = CellCertificates.concatenate(parts)
    return passed, CellCertificates(cert.cells, cert.cutoff, cert.cell, cert.code, cert.length,
                                    cert.direction, cert.margin, stats, cert.boxes)


def _certify_batch(oracle, cells, st: EngineSettings, deadline, boxes=None, left=None):
    fam = oracle.family
    n = cells.shape[0]
    vlo, vhi = full_boxes(fam, cells, boxes)
    alive = _degree_ok(fam, vlo, vhi) & _hurwitz_centre(oracle, vlo, vhi)
    if hasattr(oracle, "member_ok"):      # a region other than the left half-plane
        alive &= oracle.member_ok(vlo, vhi, rigorous=False)
    W = np.full(n, np.inf)
    if alive.any():
        z0lo = np.concatenate([np.zeros((n, 1)), vlo], axis=1)
        z0hi = np.concatenate([np.zeros((n, 1)), vhi], axis=1)
        W[alive] = oracle.cutoff(z0lo[alive], z0hi[alive]) * (1.0 + 1e-6) + 1e-300
    alive &= np.isfinite(W)
    L0 = st.initial_splits if st.initial_splits is not None else \
        int(getattr(oracle, "initial_splits", 3))
    m0 = 2 ** L0
    ids = np.repeat(np.flatnonzero(alive), m0)
    k = np.tile(np.arange(m0), int(alive.sum()))
    code = np.zeros((ids.size, MAX_CODE), dtype=np.uint8)
    # the first L0 splits halve the frequency range: bits of k, most significant first
    for s in range(L0):
        code[:, s] = (k >> (L0 - 1 - s)) & 1
    length = np.full(ids.size, L0, dtype=np.uint8)
    zlo, zhi = replay_boxes(vlo, vhi, W, ids, code, length)
    nsplit = np.zeros(ids.size, dtype=np.uint8)
    rec = []
    done = np.zeros(n, dtype=np.int64)   # proven boxes per cell so far
    evaluated = 0
    timed_out = spent = 0
    while ids.size:
        if left is not None and evaluated + ids.size > left:     # the work budget
            spent = int(np.unique(ids[alive[ids]]).size)
            alive[ids] = False
            break
        if deadline is not None and time.perf_counter() > deadline:
            timed_out = int(np.unique(ids[alive[ids]]).size)
            alive[ids] = False
            break
        P = np.zeros(ids.size, bool)
        D = np.zeros(ids.size, complex)
        M = np.zeros(ids.size)
        H = np.zeros(ids.size, bool)
        step = min(st.chunk, int(getattr(oracle, "chunk", st.chunk)))
        for c0 in range(0, ids.size, step):
            s = slice(c0, c0 + step)
            P[s], D[s], M[s], H[s] = _evaluate(oracle, zlo[s], zhi[s], st.iterations)
        evaluated += ids.size
        if P.any():
            rec.append((ids[P], code[P], length[P], D[P], M[P]))
            done += np.bincount(ids[P], minlength=n)
        fail = ~P
        f_ids, f_code, f_len = ids[fail], code[fail], length[fail]
        f_lo, f_hi, f_ns, f_h = zlo[fail], zhi[fail], nsplit[fail], H[fail]
        # split: parameters where the hull contains 0, frequency otherwise
        nq0 = 3
        dims = np.zeros(f_ids.size, dtype=int)
        if f_h.any() and fam.n_params:
            pd = _split_dim(oracle, f_lo[f_h], f_hi[f_h], nq0)
            has_width = f_hi[f_h][np.arange(pd.size), pd] > f_lo[f_h][np.arange(pd.size), pd]
            dims[np.flatnonzero(f_h)] = np.where(has_width, pd, 0)
        dead = (f_len >= MAX_CODE) | ((dims > 0) & (f_ns >= st.max_param_splits))
        alive[np.unique(f_ids[dead])] = False
        keep = ~dead & alive[f_ids]
        f_ids, f_code, f_len, f_lo, f_hi = (x[keep] for x in (f_ids, f_code, f_len, f_lo, f_hi))
        f_ns, dims = f_ns[keep], dims[keep]
        kids = []
        for half in (0, 1):
            lo, hi = _child(f_lo, f_hi, dims, half)
            c = f_code.copy()
            c[np.arange(c.shape[0]), f_len] = (2 * dims + half).astype(np.uint8)
            kids.append((f_ids, c, f_len + 1, lo, hi, f_ns + (dims > 0)))
        ids, code, length, zlo, zhi, nsplit = (np.concatenate([kk[i] for kk in kids])
                                               for i in range(6))
        # box budget per cell (pending boxes plus those already proven)
        over = np.bincount(ids, minlength=n) + done > st.max_boxes_per_cell
        alive[over] = False
        keep = alive[ids]
        ids, code, length, zlo, zhi, nsplit = (x[keep] for x in
                                               (ids, code, length, zlo, zhi, nsplit))
    ok_cells = np.flatnonzero(alive)
    if rec:
        cols = [np.concatenate([r[i] for r in rec]) for i in range(5)]
    else:
        cols = [np.zeros(0, int), np.zeros((0, MAX_CODE), np.uint8), np.zeros(0, np.uint8),
                np.zeros(0, complex), np.zeros(0)]
    remap = -np.ones(n, dtype=int)
    remap[ok_cells] = np.arange(ok_cells.size)
    keep = remap[cols[0]] >= 0
    cert = CellCertificates(cells[ok_cells], W[ok_cells], remap[cols[0][keep]],
                            *(c[keep] for c in cols[1:]), {},
                            None if boxes is None else np.asarray(boxes, float)[ok_cells])
    return alive, cert, evaluated, timed_out, spent


def replay_boxes(vlo, vhi, W, ids, code, length):
    """Boxes ``(zlo, zhi)`` over ``(w, k, q)`` from cell root boxes and split codes."""
    zlo = np.concatenate([np.zeros((ids.size, 1)), vlo[ids]], axis=1)
    zhi = np.concatenate([W[ids][:, None], vhi[ids]], axis=1)
    for s in range(int(length.max()) if length.size else 0):
        act = np.flatnonzero(length > s)
        dims = (code[act, s] >> 1).astype(int)
        half = code[act, s] & 1
        if np.any(dims >= zlo.shape[1]):
            raise RegionError("a split code names a dimension the family does not have")
        mid = 0.5 * (zlo[act, dims] + zhi[act, dims])
        lo_new = np.where(half == 1, mid, zlo[act, dims])
        hi_new = np.where(half == 0, mid, zhi[act, dims])
        zlo[act, dims] = lo_new
        zhi[act, dims] = hi_new
    return zlo, zhi


def cover_is_complete(cert: CellCertificates) -> np.ndarray:
    """Per cell: its codes are exactly the leaves of one complete binary split tree."""
    n = cert.cells.shape[0]
    ok = np.bincount(cert.cell, minlength=n) > 0
    if not cert.cell.size:
        return ok
    L = cert.length.astype(int)
    if L.max() > 60:
        return np.zeros(n, dtype=bool)
    # codes as bytes (code + 1, 0 after the end): byte order = lexicographic order with a
    # prefix before its extensions; the cell index in front (big-endian) groups cells
    R = cert.cell.size
    # only the columns some code reaches (the rest are zero padding in every key)
    width = max(1, int(L.max()))
    if width > cert.code.shape[1]:      # a length beyond the stored code
        return np.zeros(n, dtype=bool)
    padded = np.where(np.arange(width)[None, :] < L[:, None],
                      cert.code[:, :width].astype(np.uint16) + 1, 0)
    if padded.max() > 255:
        return np.zeros(n, dtype=bool)
    key = np.empty((R, 4 + width), dtype=np.uint8)
    key[:, :4] = cert.cell.astype(">u4").view(np.uint8).reshape(R, 4)
    key[:, 4:] = padded.astype(np.uint8)
    order = np.argsort(np.ascontiguousarray(key).view(f"V{4 + width}").ravel(),
                       kind="stable")
    c, p = cert.cell[order], key[order, 4:].astype(np.int16) - 1
    same = c[1:] == c[:-1]
    a, b = p[:-1][same], p[1:][same]
    diff = a != b
    has = diff.any(axis=1)
    first = np.argmax(diff, axis=1)
    r = np.arange(a.shape[0])
    av, bv = a[r, first], b[r, first]
    # a prefix of b (or equal codes), or first difference not between two halves of one
    # split (same dimension, halves 0 and 1)
    bad = ~has | (av < 0) | (bv < 0) | ((av >> 1) != (bv >> 1)) | (av == bv)
    ok[np.unique(c[1:][same][bad])] = False
    # Kraft sum in integers: sum 2^(60 - L) == 2^60 per cell
    weights = np.left_shift(np.int64(1), (60 - L).astype(np.int64))
    total = np.zeros(n, dtype=np.int64)
    np.add.at(total, cert.cell, weights)
    ok &= total == np.int64(1) << np.int64(60)
    return ok


def verify_cells(oracle, cert: CellCertificates, *, rigorous: bool = False,
                 jobs: int = 1) -> np.ndarray:
    """Re-check stored certificates without search; a bool per certified cell.

    Checks per cell: the boxes re-derived from the codes tile ``[0, W] x cell x box``
    (:func:`cover_is_complete`), ``W`` is at least the recomputed cut-off, the leading
    coefficient keeps its sign, the centre member is Hurwitz (unless the oracle sets
    ``hurwitz_centre = False``: its own ``member_ok`` then decides), and every box's bound
    (Rouche test where the direction is 0) is positive. With ``rigorous=True`` the
    bounds and the cut-off are re-evaluated in arb balls and the centre member's
    Routh test and the degree condition in exact rationals; the float guard is not
    used then.
    """
    fam = oracle.family
    n = cert.cells.shape[0]
    if n == 0:
        return np.zeros(0, dtype=bool)
    if jobs > 1 and n >= 2 * jobs:
        return _verify_parallel(oracle, cert, rigorous, jobs)
    vlo, vhi = full_boxes(fam, cert.cells, cert.boxes)
    ok = cover_is_complete(cert)
    if rigorous:
        ok &= exact_centre_and_degree(fam, vlo, vhi, centre=_wants_hurwitz(oracle))
    else:
        ok &= _degree_ok(fam, vlo, vhi) & _hurwitz_centre(oracle, vlo, vhi)
    if hasattr(oracle, "member_ok"):      # a region other than the left half-plane
        ok &= oracle.member_ok(vlo, vhi, rigorous=rigorous)
    z0lo = np.concatenate([np.zeros((n, 1)), vlo], axis=1)
    z0hi = np.concatenate([cert.cutoff[:, None], vhi], axis=1)
    if rigorous:
        ok &= oracle.rigorous_cutoff_ok(cert.cutoff, z0lo, z0hi)
    else:
        ok &= cert.cutoff >= oracle.cutoff(z0lo, z0hi)
    if not cert.cell.size:
        return ok & False
    step = int(getattr(oracle, "chunk", 60_000))
    for c0 in range(0, cert.cell.size, step):
        s = slice(c0, c0 + step)
        ids = cert.cell[s]
        zlo, zhi = replay_boxes(vlo, vhi, cert.cutoff, ids, cert.code[s], cert.length[s])
        d = cert.direction[s]
        by_mod = d == 0
        good = np.zeros(ids.size, dtype=bool)
        if rigorous:
            if by_mod.any():
                good[by_mod] = oracle.rigorous_modulus(zlo[by_mod], zhi[by_mod])
            if (~by_mod).any():
                dd = d[~by_mod] / np.abs(d[~by_mod])
                good[~by_mod] = oracle.rigorous_bound(dd, zlo[~by_mod], zhi[~by_mod])
        elif not by_mod.any() and hasattr(oracle, "check_bound"):
            lb, mag = oracle.check_bound(d / np.abs(d), zlo, zhi)
            good = lb > GUARD * mag
        else:
            ctx = oracle.prepare(zlo, zhi)
            if by_mod.any():
                mm = oracle.modulus(ctx)
                good[by_mod] = False if mm is None else mm[by_mod] > GUARD
            if (~by_mod).any():
                sel = np.flatnonzero(~by_mod)
                dd = d[sel] / np.abs(d[sel])
                lb, mag, _, _ = oracle.bound(dd, ctx, sel)
                good[sel] = lb > GUARD * mag
        ok[np.unique(ids[~good])] = False
    return ok


def _verify_part(args):
    oracle, cert, rigorous = args
    return verify_cells(oracle, cert, rigorous=rigorous)


def _verify_parallel(oracle, cert: CellCertificates, rigorous: bool, jobs: int) -> np.ndarray:
    """Split the cells over ``jobs`` processes (results identical to one process)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    n = cert.cells.shape[0]
    # balance by boxes, not cells
    counts = np.bincount(cert.cell, minlength=n)
    edges = np.searchsorted(np.cumsum(counts), np.linspace(0, counts.sum(), jobs + 1)[1:-1])
    groups = np.split(np.arange(n), edges)
    parts = [(oracle, cert.select(g), rigorous) for g in groups if g.size]
    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    with ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context(method)) as ex:
        res = list(ex.map(_verify_part, parts))
    out = np.zeros(n, dtype=bool)
    for g, r in zip([g for g in groups if g.size], res, strict=True):
        out[g] = r
    return out

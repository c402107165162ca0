"""Certified robust stability of time-delay (retarded quasi-polynomial) families.

The proof is the engine's zero exclusion (:mod:`robustyaw.region.engine`) with the delay
oracle (:mod:`robustyaw.region.delay_oracle`), on the theorem for retarded families
(Hale and Verduyn Lunel 1993, ch. 12; Michiels and Niculescu 2007, ch. 1): over a
connected set ``D`` of members (gains, parameters and delays ``T >= 0``),

1. the principal term's leading coefficient keeps its sign and ``|P_0(s)| >
   sum_i |P_i(s)|`` for ``Re s >= 0``, ``|s| >= W`` (the oracle's cut-off): no member
   has a root of modulus ``>= W`` in the closed right half-plane;
2. ``p(jw) != 0`` for ``w in [0, W]`` and every member (zero exclusion, boxes);
3. one member of ``D`` is stable.

Then every member of ``D`` is stable: the roots in ``{Re s >= 0, |s| <= W}`` depend
continuously on the member and never meet that region's boundary, so their number is
constant on ``D``, and 0 by (3). This holds at zero delay too (retarded type: the roots
that appear as a delay leaves 0 come from ``Re s = -inf``), so the stable member of (3)
can be the **zero-delay member** at the centre, a polynomial checked by Routh (exactly,
in the rigorous re-check), when every delay interval of ``D`` starts at 0. Otherwise
the stable member is the cell's **centre member** (every delay at its centre), proven
stable by an **anchor**: a zero-exclusion cover of ``[0, W]`` at that one member, whose
directions ``d_k`` confine ``arg p(jw)`` to ``arg d_k +- pi/2`` on consecutive frequency
intervals. Lifting them continuously from ``arg p(0)`` (``p(0)`` real) to the cut-off,
where ``arg p(jw)`` stays within ``pi/2`` of ``arg(c_n j^n)`` for every ``w >= W``,
gives the exact change ``Delta`` of ``arg p(jw)`` over ``[0, inf)`` and the number of
roots in ``Re s > 0``, ``n/2 - Delta/pi`` (the argument principle for ``p / (s+1)^n``,
analytic in the closed right half-plane and tending to ``c_n`` there; Stepan 1989). The
anchor is stable when that number is 0. This certifies pockets of stability that are
not connected to zero delay (delay-induced stability switches).

Sampled evidence (never a proof) comes from the argument principle on a frequency
grid (:func:`robustyaw.analyses.quasipolynomial.unstable_root_count`).

References
----------
J. K. Hale, S. M. Verduyn Lunel, *Introduction to Functional Differential Equations*,
Springer 1993, ch. 12.
W. Michiels, S.-I. Niculescu, *Stability and Stabilization of Time-Delay Systems*,
SIAM 2007, ch. 1.
G. Stepan, *Retarded Dynamical Systems*, Longman 1989, ch. 2.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import shapely

from robustyaw.analyses.polynomials import roots
from robustyaw.analyses.quasipolynomial import unstable_root_count
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.family.delay import DelayFamily
from robustyaw.region.engine import CellCertificates, EngineSettings, certify_cells, verify_cells

__all__ = ["sampled_stable", "anchor_problems", "anchor_root_counts", "certify_anchors",
           "verify_anchors",
           "delay_robust_stability", "delay_sampled_region", "THEOREM_DELAY"]

THEOREM_DELAY = ("zero exclusion for retarded quasi-polynomials (dominance cut-off, "
                 "branch and bound over the parameter and delay box, zero-delay member)")


def sampled_stable(family: DelayFamily, q: np.ndarray, gains) -> np.ndarray:
    """True per member ``q (K, m)`` with no root in ``Re s > 0`` (sampled evidence)."""
    q = np.asarray(q, dtype=float).reshape(-1, family.n_params)
    g = np.asarray(gains, dtype=float).reshape(-1)[:family.n_gains]
    gg = np.broadcast_to(g, (q.shape[0], family.n_gains)) if family.n_gains else None
    coeffs, delays = family.term_coefficients(q, gg)
    return unstable_root_count(coeffs, delays) == 0


def _delay_index(family):
    return np.array([family.names.index(n) for n in family.delay_names], dtype=int)


def anchor_problems(family: DelayFamily, cells: np.ndarray, boxes: np.ndarray | None):
    """Anchors needed by main cells: ``(owner, anchor cells (A, 4), anchor boxes (A, m, 2))``.

    A main cell needs an anchor when one of its delay intervals does not start at 0; the
    anchor is its centre member: the centre gains (a point cell) and every parameter and
    delay at its centre (degenerate intervals).
    """
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    n = cells.shape[0]
    base = np.stack([family.lower, family.upper], axis=1)
    B = np.broadcast_to(base, (n, *base.shape)) if boxes is None else np.asarray(boxes, float)
    di = _delay_index(family)
    need = np.flatnonzero((B[:, di, 0] > 0).any(axis=1)) if di.size else np.zeros(0, int)
    ac = np.empty((need.size, 4))
    kc = 0.5 * (cells[need, 0] + cells[need, 1])
    gc = 0.5 * (cells[need, 2] + cells[need, 3])
    ac[:, 0] = ac[:, 1] = kc
    ac[:, 2] = ac[:, 3] = gc
    mid = 0.5 * (B[need, :, 0] + B[need, :, 1])
    ab = np.stack([mid, mid], axis=2)
    return need, ac, ab


def anchor_root_counts(oracle, anchors: CellCertificates) -> np.ndarray:
    """Roots in ``Re s > 0`` of each anchor member from its cover's directions
    (see the module docstring); -1 where the count cannot be derived."""
    from fractions import Fraction

    from robustyaw.region.engine import full_boxes, replay_boxes
    from robustyaw.region.exact import exact_member

    fam = oracle.family
    n = anchors.cells.shape[0]
    out = -np.ones(n, dtype=int)
    if not n:
        return out
    vlo, vhi = full_boxes(fam, anchors.cells, anchors.boxes)
    zlo, zhi = replay_boxes(vlo, vhi, anchors.cutoff, anchors.cell, anchors.code,
                            anchors.length)
    entries = fam.exact_tensor_entries()
    deg = fam.degree
    for a in range(n):
        rows = np.flatnonzero(anchors.cell == a)
        if not rows.size or not np.all(vlo[a] == vhi[a]):
            continue
        order = rows[np.argsort(zlo[rows, 0])]
        wl, wh = zlo[order, 0], zhi[order, 0]
        d = anchors.direction[order]
        if wl[0] != 0 or wh[-1] != anchors.cutoff[a] or np.any(wl[1:] != wh[:-1]) \
                or np.any(d == 0):
            continue
        c = exact_member(entries, [Fraction(float(x)) for x in vlo[a]], deg)
        if c[0] == 0 or c[deg] == 0:
            continue
        phi = np.angle(d)
        step = np.angle(np.exp(1j * np.diff(phi)))          # wrapped to (-pi, pi]
        if np.any(np.abs(step) > np.pi - 1e-6):
            continue
        lift = phi[0] + np.concatenate([[0.0], np.cumsum(step)])
        a0 = 0.0 if c[0] > 0 else np.pi
        a0 += 2 * np.pi * np.round((phi[0] - a0) / (2 * np.pi))
        if abs(phi[0] - a0) > np.pi / 2 - 1e-6:
            continue
        psi = (0.0 if c[deg] > 0 else np.pi) + deg * np.pi / 2
        k = np.round((lift[-1] - psi) / (2 * np.pi))
        if abs(lift[-1] - psi - 2 * np.pi * k) > np.pi - 1e-6:
            continue
        delta = psi + 2 * np.pi * k - a0
        count = deg / 2 - delta / np.pi
        if abs(count - round(count)) > 1e-6 or round(count) < 0:
            continue
        out[a] = int(round(count))
    return out


def certify_anchors(oracle, cells, boxes, *, settings: EngineSettings | None = None,
                    deadline: float | None = None):
    """Certify the anchors of main cells: ``(ok per main cell, anchor certificates,
    anchor_of (N,): index of each main cell's anchor in them, -1 for none)``."""
    fam = oracle.family
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    owner, ac, ab = anchor_problems(fam, cells, boxes)
    ok = np.ones(cells.shape[0], dtype=bool)
    anchor_of = -np.ones(cells.shape[0], dtype=int)
    if not owner.size:
        return ok, CellCertificates.concatenate([]), anchor_of
    good, cert = certify_cells(oracle, ac, settings=settings, deadline=deadline, boxes=ab)
    stable = anchor_root_counts(oracle, cert) == 0
    if not stable.all():
        passed = np.flatnonzero(good)
        good[passed[~stable]] = False
        cert = cert.select(np.flatnonzero(stable))
    ok[owner[~good]] = False
    anchor_of[owner[good]] = np.arange(int(good.sum()))
    return ok, cert, anchor_of


def verify_anchors(oracle, cells, boxes, anchors: CellCertificates, anchor_of,
                   *, rigorous: bool = False) -> np.ndarray:
    """Re-check anchors against the main cells they serve; a bool per main cell.

    A main cell needing no anchor passes when it has none; one needing an anchor passes
    when its anchor's cell and box are exactly the ones :func:`anchor_problems` derives
    from the main cell, and the anchor's certificate re-checks.
    """
    fam = oracle.family
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    anchor_of = np.asarray(anchor_of, dtype=int)
    n = cells.shape[0]
    if anchor_of.shape != (n,):
        return np.zeros(n, dtype=bool)
    owner, ac, ab = anchor_problems(fam, cells, boxes)
    ok = np.ones(n, dtype=bool)
    needs = np.zeros(n, dtype=bool)
    needs[owner] = True
    ok[~needs & (anchor_of >= 0)] = False
    if not owner.size:
        return ok
    idx = anchor_of[owner]
    A = anchors.cells.shape[0]
    valid = (idx >= 0) & (idx < A)
    ok[owner[~valid]] = False
    if not valid.any() or anchors.boxes is None:
        ok[owner] = False
        return ok
    sel = owner[valid]
    j = idx[valid]
    same = np.all(anchors.cells[j] == ac[valid], axis=1) & \
        np.all(anchors.boxes[j] == ab[valid], axis=(1, 2))
    re = verify_cells(oracle, anchors, rigorous=rigorous) & \
        (anchor_root_counts(oracle, anchors) == 0)
    ok[sel] &= same & re[j]
    return ok


def delay_robust_stability(family: DelayFamily, gains, oracle, *,
                           settings: EngineSettings | None = None, n_random: int = 500,
                           seed: int = 0) -> RobustnessResult:
    """:func:`~robustyaw.region.robust.robust_stability` for a delay family (see there)."""
    from robustyaw.region.robust import sample_members

    g = np.asarray(gains, dtype=float)
    cell = np.array([[g[0], g[0], g[1], g[1]]])
    t0 = time.perf_counter()
    ok, cert = certify_cells(oracle, cell, settings=settings)
    a_ok, a_cert, a_of = certify_anchors(oracle, cell, None, settings=settings)
    verified = bool(ok[0]) and bool(a_ok[0]) \
        and bool(verify_cells(oracle, cert, rigorous=True)[0]) \
        and bool(verify_anchors(oracle, cell, None, a_cert, a_of, rigorous=True)[0])
    names = list(family.names)
    centre = dict(zip(names, family.centre().tolist(), strict=True))
    details: dict[str, Any] = {"oracle": oracle.name, "n_boxes": cert.n_boxes,
                               "anchor_boxes": a_cert.n_boxes,
                               "delays": {n: list(b) for n, b in
                                          zip(family.delay_names, family.delay_box,
                                              strict=True)},
                               "time_s": time.perf_counter() - t0}
    assumptions = {"retarded type": True, "degree invariance": True}
    zd = family.zero_delay()
    if verified:
        details["frequency_cutoff"] = float(cert.cutoff[0])
        details["min_normalised_margin"] = cert.min_margin
        details["verification"] = "re-checked in ball arithmetic (python-flint)"
        details["certificate"] = cert
        details["anchors"] = (a_cert, a_of)
        c = zd.coefficients(zd.centre()[None], g[None, :family.n_gains]
                            if family.n_gains else None)[0]
        return RobustnessResult(THEOREM_DELAY, {**assumptions, "stable member": True,
                                                "zero exclusion": True},
                                Verdict.CERTIFIED_STABLE, worst_member=centre,
                                worst_roots=roots(c), details=details)
    q = sample_members(family, 3, n_random, seed)
    stable = sampled_stable(family, q, g)
    if not stable.all():
        k = int(np.flatnonzero(~stable)[0])
        witness = dict(zip(names, q[k].tolist(), strict=True))
        witness.update(dict(zip(family.gain_names, g.tolist(), strict=False)))
        details["reason"] = ("an unstable member was found by sampling (argument principle "
                             "along the imaginary axis)")
        return RobustnessResult(THEOREM_DELAY, {**assumptions, "zero exclusion": False},
                                Verdict.UNSTABLE_MEMBER,
                                worst_member=dict(zip(names, q[k].tolist(), strict=True)),
                                witness=witness, details=details)
    details["reason"] = ("the engine's box budget ran out before zero exclusion was proven"
                         if not (ok[0] and a_ok[0])
                         else "the rigorous re-check did not confirm the proof")
    return RobustnessResult(THEOREM_DELAY, {**assumptions, "zero exclusion": False},
                            Verdict.NOT_CERTIFIED, worst_member=centre, details=details)


def delay_sampled_region(family: DelayFamily, b1, b2, *, n_samples: int = 2,
                         grid: int = 48):
    """Sampled gain region (evidence): raster points where every sampled member is
    stable (argument principle), each as a square of the raster's spacing; a shapely
    geometry in the window."""
    from robustyaw.region.robust import sample_members

    q = sample_members(family, n_samples)
    k1 = np.linspace(b1[0], b1[1], grid)
    k2 = np.linspace(b2[0], b2[1], grid)
    K1, K2 = np.meshgrid(k1, k2, indexing="ij")
    pts = np.stack([K1.ravel(), K2.ravel()], axis=1)
    good = np.ones(pts.shape[0], dtype=bool)
    for member in q:
        alive = np.flatnonzero(good)
        if not alive.size:
            break
        qq = np.broadcast_to(member, (alive.size, family.n_params))
        coeffs, delays = family.term_coefficients(qq, pts[alive])
        good[alive] = unstable_root_count(coeffs, delays) == 0
    h1 = (b1[1] - b1[0]) / (grid - 1)
    h2 = (b2[1] - b2[0]) / (grid - 1)
    sel = pts[good]
    if not sel.shape[0]:
        return shapely.Polygon()
    sq = shapely.box(sel[:, 0] - h1 / 2, sel[:, 1] - h2 / 2, sel[:, 0] + h1 / 2,
                     sel[:, 1] + h2 / 2)
    win = shapely.box(b1[0], b2[0], b1[1], b2[1])
    return shapely.intersection(shapely.union_all(sq), win)

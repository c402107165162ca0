"""Boundary curves of the D-partition, in normalised gain coordinates.

Private helper of :mod:`robustyaw.analyses.dpartition`. Everything here works on the
*normalised* family ``q(s) = q0(s) + x q1(s) + y q2(s)`` whose window of interest is the
unit square ``0 <= x, y <= 1`` (the public module maps the user's gains onto it).

A *contour* is a half-line ``s(t) = s0 + e t``, ``t >= 0``, in the s-plane: the
(shifted) imaginary axis ``s0 = -sigma, e = j`` or a damping ray ``s0 = 0,
e = exp(j(pi/2 + asin zeta))``. The family has a root on the contour at ``s(t)`` iff
the two real equations ``Re q(s(t)) = 0, Im q(s(t)) = 0`` hold; they are linear in
``(x, y)`` and Cramer's rule gives the boundary point ``(x(t), y(t)) = (N1/d, N2/d)``
with the polynomials (in ``t``)::

    d  = R1 I2 - R2 I1,    N1 = R2 I0 - R0 I2,    N2 = R0 I1 - R1 I0,

``R_i + j I_i = q_i(s0 + e t)``. Real roots of ``d`` are the singular frequencies: a
pole (the curve leaves to infinity, the polyline is broken there) or, when the system
is consistent there, a whole *singular line* of gains with a root at ``s(t*)``.

References
----------
Yu. I. Neimark, "Search for the parameter values that make automatic control
systems stable", Avtomatika i Telemekhanika 9 (1948) (D-partition);
E. N. Gryazina and B. T. Polyak, "Stability regions in the parameter space:
D-decomposition revisited", Automatica 42 (2006) 13-26, section 3 (affine case,
singular frequencies); M. Fujiwara, "Ueber die obere Schranke des absoluten Betrages
der Wurzeln einer algebraischen Gleichung", Tohoku Math. J. 10 (1916) (root bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robustyaw.errors import RegionError

#: Margin (normalised units) around the unit square inside which curves are kept.
MARGIN = 0.05
#: Target chord length of the boundary polylines (normalised units).
CHORD = 2.5e-3
#: Overshoot of open polyline ends, so that they cross the curve they end on.
OVERSHOOT = 1e-6
_MAX_REFINE = 40
_QUANTUM = 1e-9
_N_LINES = 120  # lines sampled for a degenerate (rank <= 1 everywhere) contour


@dataclass(frozen=True)
class Contour:
    """The half-line ``s(t) = origin + direction * t``, ``t >= 0``, and its name."""

    name: str
    origin: complex
    direction: complex


@dataclass(frozen=True)
class RawCurve:
    """A polyline in normalised coordinates with its contour parameter per vertex."""

    kind: str  # "complex", "real" or "infinite"
    contour: str
    points: np.ndarray  # (N, 2)
    omega: np.ndarray | None  # (N,) contour parameter t, or None for a line


def fujiwara_bound(q: np.ndarray) -> float:
    """Upper bound on ``|s|`` over the roots of every member of the unit-square family.

    Returns ``inf`` when the leading coefficient can vanish in the square (roots can
    escape to infinity). ``q`` has shape (3, n + 1).
    """
    verts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    c = q[0] + verts[:, :1] * q[1] + verts[:, 1:] * q[2]  # (4, n+1): a linear map's extremes
    lead = c[:, 0]
    if not (np.all(lead > 0) or np.all(lead < 0)):
        return np.inf
    n = q.shape[1] - 1
    if n == 0:
        return 0.0
    ratio = np.max(np.abs(c[:, 1:]), axis=0) / np.min(np.abs(lead))
    ratio[-1] /= 2.0
    powers = 1.0 / np.arange(1, n + 1)
    return float(2.0 * np.max(ratio**powers))


def _cross_polys(R: np.ndarray, I: np.ndarray):
    """Cramer polynomials d, N1, N2 (highest power first) and their magnitude scales."""

    def cross(a, b, c, e):  # a*b - c*e, with a scale polynomial of |terms|
        val = np.polysub(np.polymul(a, b), np.polymul(c, e))
        mag = np.polyadd(np.polymul(np.abs(a), np.abs(b)), np.polymul(np.abs(c), np.abs(e)))
        return val, mag

    d = cross(R[1], I[2], R[2], I[1])
    n1 = cross(R[2], I[0], R[0], I[2])
    n2 = cross(R[0], I[1], R[1], I[0])
    return d, n1, n2


def _vanishes(poly_mag, t: float, rtol: float = 1e-7) -> bool:
    val, mag = poly_mag
    scale = np.polyval(mag, t)
    return bool(abs(np.polyval(val, t)) <= rtol * max(scale, np.finfo(float).tiny))


def _identically_zero(poly_mag, rtol: float = 1e-12) -> bool:
    val, mag = poly_mag
    return bool(np.max(np.abs(val)) <= rtol * max(np.max(mag), np.finfo(float).tiny))


def _positive_roots(poly: np.ndarray, t_lo: float, t_hi: float) -> np.ndarray:
    p = np.trim_zeros(np.asarray(poly, dtype=float), "f")
    if p.size < 2:
        return np.zeros(0)
    nz = np.flatnonzero(p)
    p = p[: nz[-1] + 1]  # strip the t^m factor: t = 0 is not a singular frequency here
    if p.size < 2:
        return np.zeros(0)
    r = np.roots(p)
    r = r[np.abs(r.imag) <= 1e-7 * np.maximum(np.abs(r), 1e-300)].real
    return np.unique(r[(r > t_lo) & (r < t_hi)])


def line_segment(a: float, b: float, c: float) -> np.ndarray | None:
    """Two points of the line ``a x + b y + c = 0`` spanning the margin square, or None."""
    nrm = np.hypot(a, b)
    if not np.isfinite(nrm) or nrm == 0.0:
        return None
    dist = (0.5 * a + 0.5 * b + c) / nrm
    if abs(dist) > 0.5 * np.sqrt(2.0) + 2 * MARGIN:
        return None
    foot = np.array([0.5, 0.5]) - dist * np.array([a, b]) / nrm
    u = np.array([-b, a]) / nrm
    return np.array([foot - 2.0 * u, foot + 2.0 * u])


def _strip(dpm, n1pm, n2pm) -> list[np.ndarray]:
    """Cramer polynomials with round-off coefficients zeroed and the common t^m removed.

    Evaluating ``N1/d, N2/d`` from these stays accurate near ``t = 0`` even when every
    member has a root at the contour's origin (``d`` and ``N`` vanish there together).
    """
    polys = []
    for val, mag in (dpm, n1pm, n2pm):
        polys.append(np.where(np.abs(val) <= 1e-12 * mag, 0.0, val))
    lows = [p.size - 1 - np.flatnonzero(p)[-1] for p in polys if np.any(p)]
    m = min(lows) if lows else 0
    return [p[: p.size - m] if m else p for p in polys]


def _evaluate(polys: list[np.ndarray], t: np.ndarray):
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        d = np.polyval(polys[0], t)
        x = np.polyval(polys[1], t) / d
        y = np.polyval(polys[2], t) / d
    return np.column_stack([x, y]), d


def _segment_hits_window(X: np.ndarray) -> np.ndarray:
    a, b = X[:-1], X[1:]
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    return np.all((hi >= -MARGIN) & (lo <= 1.0 + MARGIN), axis=1)


def _check_user_t_max(cramer, t_max: float, bound: float, n: int, name: str) -> None:
    """Reject a user frequency range that stops short of boundary points inside the window.

    Between the user's ``t_max`` and the proven root bound the complex-root curve is
    sampled; if any sample lies inside the window the range would silently miss part of
    the boundary, so it is an error, not a clipping.
    """
    t = np.geomspace(t_max, bound, max(int(n), 256))[1:]
    X, _ = _evaluate(cramer, t)
    with np.errstate(invalid="ignore"):
        inside = np.all(np.isfinite(X) & (X >= 0.0) & (X <= 1.0), axis=1)
    if np.any(inside):
        w = float(t[np.argmax(inside)])
        raise RegionError(
            f"`omega_max` = {t_max:g} misses the boundary: on the {name} contour the "
            f"complex-root boundary is inside the gain window at w = {w:.6g} > omega_max "
            f"(crossings are possible up to the root bound {bound:.6g}); raise `omega_max` "
            "or omit it")


def contour_curves(
    q: np.ndarray, contour: Contour, n_freq: int, t_max: float | None
) -> tuple[list[RawCurve], dict]:
    """Complex-root boundary (curves and singular lines) of one contour.

    Parameters
    ----------
    q : numpy.ndarray, shape (3, n + 1)
        Normalised family, highest power first.
    contour : Contour
    n_freq : int
        Number of initial samples of the contour parameter (log-spaced).
    t_max : float or None
        Largest contour parameter swept; ``None`` means the Fujiwara bound (or, when
        roots can escape to infinity, a sweep far beyond the root scale).

    Returns
    -------
    curves : list of RawCurve
    info : dict
        ``t_max`` used, whether it is rigorous, singular frequencies found.
    """
    qc = np.zeros(q.shape, dtype=complex)
    for i in range(3):  # coefficients of q_i(origin + direction t) by Horner on polynomials
        acc = np.zeros(1, dtype=complex)
        for coef in q[i]:
            acc = np.polyadd(np.polymul(acc, [contour.direction, contour.origin]), [coef])
        qc[i, -acc.size :] = acc
    R, I = qc.real, qc.imag
    dpm, n1pm, n2pm = _cross_polys(R, I)
    bound = fujiwara_bound(q) + abs(contour.origin)
    rigorous = t_max is None and np.isfinite(bound)
    to_infinity = False
    if np.isfinite(bound):
        scale = bound
    else:  # leading coefficient can vanish: the finite-root scale, for the sweep only
        qq = q.copy()
        qq[:, 0] = np.max(np.abs(q[:, 0]))
        scale = fujiwara_bound(qq) + abs(contour.origin) if np.any(qq[:, 0]) else 1.0
    if t_max is None:
        if np.isfinite(bound):
            t_max = bound * (1.0 + 1e-9)
        else:  # sweep far beyond the root scale and end at the exact limit t -> inf
            t_max = (scale if scale > 0.0 else 1.0) * 1e8
            to_infinity = True
    if not scale > 0.0:  # every root at the origin: any positive scale will do
        scale = 1.0
    t_max = t_max if t_max > 0.0 else scale  # sweeping beyond a rigorous bound is harmless
    t_lo = min(scale, t_max) * 1e-11
    info: dict = {"contour": contour.name, "t_max": float(t_max), "rigorous_t_max": rigorous,
                  "poles": [], "singular_lines": []}
    curves: list[RawCurve] = []

    def singular_line(tstar: float) -> None:
        rows = np.array([[R[1], R[2], R[0]], [I[1], I[2], I[0]]])
        vals = np.array([[np.polyval(rows[k, j], tstar) for j in range(3)] for k in range(2)])
        k = int(np.argmax(np.hypot(vals[:, 0], vals[:, 1])))
        seg = line_segment(*vals[k])
        info["singular_lines"].append(float(tstar))
        if seg is not None:
            curves.append(RawCurve("complex", contour.name, seg, np.full(2, tstar)))

    if _identically_zero(dpm):
        # Rank <= 1 at every t: only isolated t where the system is consistent count.
        if not np.any(np.concatenate([R[1], R[2], I[1], I[2]])):
            return curves, info  # the gains do not act on this contour: no boundary
        if _identically_zero(n1pm) and _identically_zero(n2pm):
            # Every t gives a whole line of gains (e.g. an all-even family on the axis):
            # the boundary is a family of lines, sampled here; coincident ones merge.
            info["degenerate"] = True
            for tstar in np.geomspace(t_lo, t_max, _N_LINES):
                singular_line(tstar)
            info["singular_lines"] = info["singular_lines"][:0]
            return curves, info
        main, other = (n1pm, n2pm) if np.max(n1pm[1]) >= np.max(n2pm[1]) else (n2pm, n1pm)
        for tstar in _positive_roots(main[0], t_lo, t_max):
            if _identically_zero(other) or _vanishes(other, tstar, 1e-6):
                singular_line(tstar)
        return curves, info

    poles = []
    for tstar in _positive_roots(dpm[0], t_lo, t_max):
        if _vanishes(n1pm, tstar, 1e-6) and _vanishes(n2pm, tstar, 1e-6):
            singular_line(tstar)
        else:
            poles.append(tstar)
    poles_arr = np.array(poles)
    info["poles"] = [float(p) for p in poles]
    t = np.geomspace(t_lo, t_max, n_freq)
    if poles:
        rel = 10.0 ** -np.arange(2, 13)
        near = (poles_arr[:, None] * (1.0 + np.concatenate([rel, -rel]))[None, :]).ravel()
        t = np.unique(np.concatenate([t, near[(near > t_lo) & (near < t_max)]]))
    cramer = _strip(dpm, n1pm, n2pm)
    if not rigorous and np.isfinite(bound) and t_max < bound:
        _check_user_t_max(cramer, t_max, bound, n_freq, contour.name)
    X, dval = _evaluate(cramer, t)
    # Exact end points: the limit at t = 0 and, for an unbounded sweep, at t = inf.
    lim0, lim_inf = _limit(cramer, 0), _limit(cramer, -1)
    if lim0 is not None:
        t, X, dval = np.concatenate([[0.0], t]), np.vstack([lim0, X]), np.r_[dval[0], dval]
    if to_infinity and lim_inf is not None:
        t, X, dval = np.r_[t, np.inf], np.vstack([X, lim_inf]), np.r_[dval, dval[-1]]

    def breaks(t, X, dval):
        brk = ~np.all(np.isfinite(X[:-1]) & np.isfinite(X[1:]), axis=1)
        if poles:
            brk |= np.searchsorted(poles_arr, t[:-1], "right") != np.searchsorted(
                poles_arr, t[1:], "right")
        inside = np.all((X >= -MARGIN) & (X <= 1 + MARGIN), axis=1)
        flip = np.sign(dval[:-1]) != np.sign(dval[1:])
        brk |= flip & ~(inside[:-1] & inside[1:])
        return brk

    for _ in range(_MAX_REFINE):
        brk = breaks(t, X, dval)
        with np.errstate(invalid="ignore"):
            length = np.hypot(*(X[1:] - X[:-1]).T)
            need = (length > CHORD) & _segment_hits_window(X) & ~brk
        idx = np.flatnonzero(need)
        if idx.size == 0:
            break
        a, b = t[idx], t[idx + 1]
        with np.errstate(invalid="ignore", over="ignore"):
            tm = np.where(b > 1.5 * a, np.sqrt(a * b), 0.5 * (a + b))
        tm = np.where(a == 0.0, b / 8.0, np.where(np.isinf(b), 8.0 * a, tm))
        Xm, dm = _evaluate(cramer, tm)
        order = np.argsort(np.concatenate([t, tm]), kind="stable")
        t = np.concatenate([t, tm])[order]
        X = np.concatenate([X, Xm])[order]
        dval = np.concatenate([dval, dm])[order]
    info["n_samples"] = int(t.size)
    brk = breaks(t, X, dval)
    with np.errstate(invalid="ignore"):
        keep = _segment_hits_window(X) & ~brk
    # Runs of consecutive kept segments become polylines.
    edges = np.diff(np.concatenate([[0], keep.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    for s0, s1 in zip(starts, stops, strict=True):
        pts, tt = X[s0 : s1 + 1], t[s0 : s1 + 1]
        # Drop consecutive vertices in the same 1e-9 cell (converging tails, round-off):
        # the polyline moves by at most one cell, and GEOS noding stays fast.
        cell = np.floor(pts / _QUANTUM)
        keep_v = np.concatenate([[True], np.any(cell[1:] != cell[:-1], axis=1)])
        pts, tt = pts[keep_v], tt[keep_v]
        if len(pts) >= 2:
            curves.append(RawCurve("complex", contour.name, _overshoot(pts), _pad(tt)))
    return curves, info


def _limit(cramer: list[np.ndarray], end: int) -> np.ndarray | None:
    """Limit of ``(N1/d, N2/d)`` as t -> 0 (``end = 0``) or t -> inf (``end = -1``)."""
    polys = [p if end == -1 else p[::-1] for p in cramer]  # lowest power first for t -> 0

    def order(p):  # degree (t -> inf) or lowest power (t -> 0); None for p = 0
        nz = np.flatnonzero(p)
        if nz.size == 0:
            return None
        return p.size - 1 - nz[0] if end == -1 else nz[0]

    orders = [order(p) for p in polys]
    od = orders[0]
    if od is None:
        return None
    out = []
    for p, o in zip(polys[1:], orders[1:], strict=True):
        if o is None:
            out.append(0.0)
            continue
        if (end == -1 and o > od) or (end == 0 and o < od):
            return None  # the curve runs off to infinity at this end
        same = o == od
        lead_p = p[np.flatnonzero(p)[0]]
        lead_d = polys[0][np.flatnonzero(polys[0])[0]]
        out.append(lead_p / lead_d if same else 0.0)
    return np.array(out)


def _pad(t: np.ndarray) -> np.ndarray:
    return np.concatenate([t[:1], t, t[-1:]])


def _overshoot(pts: np.ndarray) -> np.ndarray:
    """Extend both ends by OVERSHOOT so that curve ends node with the curve they meet."""

    def ext(end: np.ndarray, rest: np.ndarray) -> np.ndarray:
        dist = np.hypot(*(rest - end).T)
        j = np.flatnonzero(dist > 1e-9)
        if j.size == 0:
            return end
        v = end - rest[j[0]]
        return end + OVERSHOOT * v / np.hypot(*v)

    head = ext(pts[0], pts[1:])
    tail = ext(pts[-1], pts[-2::-1])
    return np.vstack([head, pts, tail])

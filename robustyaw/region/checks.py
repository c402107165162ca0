"""Robustness checks of the yaw loop for one gain pair (Kharitonov, vertices, edges, value set).

For gains (Kp, Kd), the frozen-time family over the steering-machine box
tau1 x tau2 x zeta and the burn window t in (t0, t1) has the characteristic polynomials
(paper eq. 18, ``docs/model.md``), highest power first,

    p(s) = c5 s^5 + c4 s^4 + c3 s^3 + c2 s^2 + c1 s + c0,
    c5 = tau1 tau2^2,  c4 = 2 zeta tau1 tau2 + tau2^2,  c3 = tau1 + 2 zeta tau2,  c2 = 1,
    c1 = -a Kd,        c0 = -a Kp,                a = a_psidelta(t) in [a_min, a_max].

c5, c4, c3 increase in each (positive) actuator parameter, so their exact ranges are
reached at the low and high corners; a ranges over the exact range of a_psidelta on
the window (:meth:`Vehicle.coefficient_range`). The checks here apply the generic
analyses to this family:

* :func:`kharitonov_check`: Kharitonov's theorem on the coefficient intervals. The
  intervals over-bound the family (c5, c4, c3 are correlated through the actuator, c1 and
  c0 through a), so an unstable Kharitonov polynomial need not be a physical member.
* :func:`vertex_check`: box corners x time grid (with the extrema of a). A proof only
  for a single actuator (degenerate box): then the family is the segment in a along
  the direction Kd s + Kp, for which the vertex lemma makes the endpoints sufficient.
* :func:`edge_check`: edge theorem on a polytopic over-bound (the convex hulls of the
  multilinear over-bound below).
* :func:`valueset_check`: zero exclusion on a multilinear over-bound (tau2^2 replaced by
  an independent u on sub-intervals of tau2), via :mod:`robustyaw.analyses.valueset`.
* :func:`worst_member_search`: seeded sampling for the least stable member: evidence,
  not proof.

Every witness of an ``UNSTABLE_MEMBER`` verdict is a physical member, reported as
(t, tau1, tau2, zeta) with a = a_psidelta(t).

References
----------
Source paper, eqs. (11), (14)-(18); ``docs/model.md``. Theorems: see
:mod:`robustyaw.analyses.kharitonov`, :mod:`robustyaw.analyses.polytopic`,
:mod:`robustyaw.analyses.valueset`.
"""

from __future__ import annotations

import itertools

import numpy as np

from robustyaw.analyses.kharitonov import kharitonov
from robustyaw.analyses.polynomials import hurwitz_stable, roots
from robustyaw.analyses.polytopic import edge_test, vertex_test
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.errors import ModelError
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients
from robustyaw.family.yaw import OVERBOUND_PARAMS, OVERBOUND_POLYS
from robustyaw.model.vehicle import Vehicle
from robustyaw.validation import finite_float, interval

__all__ = [
    "coefficient_intervals",
    "time_of_a",
    "kharitonov_check",
    "vertex_check",
    "edge_check",
    "valueset_check",
    "worst_member_search",
]

_WINDOW = (0.3, 0.7)
_WORST_SOURCE = "least stable box corner at the window ends / extrema of a_psidelta (sampled)"


def _box(value, name: str) -> tuple[float, float]:
    if np.ndim(value) == 0 and not isinstance(value, (str, bytes)):
        x = finite_float(value, name)
        value = (x, x)
    return interval(value, name, ModelError, positive=True)


def _setup(kp, kd, tau1, tau2, zeta, window, vehicle):
    kp = finite_float(kp, "kp")
    kd = finite_float(kd, "kd")
    boxes = (_box(tau1, "tau1"), _box(tau2, "tau2"), _box(zeta, "zeta"))
    vehicle = Vehicle.paper() if vehicle is None else vehicle
    if not isinstance(vehicle, Vehicle):
        raise ModelError(f"`vehicle` must be a Vehicle, got {type(vehicle).__name__}")
    window = vehicle.check_window(window)
    return kp, kd, boxes, window, vehicle


def _a_range(vehicle: Vehicle, window) -> tuple[float, float]:
    return vehicle.coefficient_range("a_psidelta", window)


def _critical_times(vehicle: Vehicle, window) -> np.ndarray:
    """Window ends and interior critical points of a_psidelta (its extrema are there)."""
    t0, t1 = window
    p = np.polynomial.Polynomial(vehicle.coefficients["a_psidelta"])
    crit = p.deriv().roots()
    crit = crit[np.abs(crit.imag) < 1e-12].real
    return np.unique(np.concatenate([[t0, t1], crit[(crit > t0) & (crit < t1)]]))


def time_of_a(a: float, window=_WINDOW, vehicle: Vehicle | None = None) -> float:
    """An instant t in ``window`` with a_psidelta(t) = ``a`` (closest match if rounding).

    Solves the polynomial equation a_psidelta(t) - a = 0 (numpy roots) and keeps the
    real roots inside the window; window ends and critical points are candidates too,
    so the extreme values (double roots) map back robustly.

    Raises
    ------
    ModelError
        If ``a`` is outside the range of a_psidelta on the window.

    Examples
    --------
    a_psidelta is not monotone on the window, so several instants may qualify; any one
    of them is returned:

    >>> t = time_of_a(-1.5, (0.3, 0.7))
    >>> 0.3 <= t <= 0.7, abs(Vehicle.paper().a_psidelta(t) + 1.5) < 1e-9
    (True, True)
    """
    vehicle = Vehicle.paper() if vehicle is None else vehicle
    window = vehicle.check_window(window)
    a = finite_float(a, "a")
    lo, hi = _a_range(vehicle, window)
    span = max(1.0, abs(lo), abs(hi))
    if not (lo - 1e-9 * span <= a <= hi + 1e-9 * span):
        raise ModelError(f"`a` = {a!r} is outside a_psidelta's range [{lo!r}, {hi!r}] on {window}")
    c = np.array(vehicle.coefficients["a_psidelta"], dtype=float)
    c[0] -= a
    r = np.polynomial.Polynomial(c).roots()
    cand = r[np.abs(r.imag) < 1e-6].real
    cand = np.concatenate([cand, _critical_times(vehicle, window)])
    cand = cand[(cand >= window[0] - 1e-12) & (cand <= window[1] + 1e-12)]
    cand = np.clip(cand, *window)
    err = np.abs(np.asarray(vehicle.a_psidelta(cand)) - a)
    return float(cand[int(np.argmin(err))])


def coefficient_intervals(
    kp, kd, tau1, tau2, zeta, window=_WINDOW, vehicle: Vehicle | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Exact coefficient ranges of p = s^2 D(s) - a (Kp + Kd s) over the box and window.

    Returns
    -------
    lower, upper : numpy.ndarray, shape (6,)
        Highest power first (c5 ... c0).

    Examples
    --------
    >>> lo, up = coefficient_intervals(1.33, 0.2, 0.001, 0.02, 0.4)
    >>> lo[:4].round(8).tolist(), up[:4].round(8).tolist()
    ([4e-07, 0.000416, 0.017, 1.0], [4e-07, 0.000416, 0.017, 1.0])
    >>> round(float(lo[5]), 3), round(float(up[5]), 3)     # 1.33 * [1.003, 2.791]
    (1.334, 3.712)
    """
    kp, kd, boxes, window, vehicle = _setup(kp, kd, tau1, tau2, zeta, window, vehicle)
    return _intervals(kp, kd, boxes, _a_range(vehicle, window))


def _intervals(kp, kd, boxes, a_rng):
    lo_corner, hi_corner = [b[0] for b in boxes], [b[1] for b in boxes]
    p_lo, _, _ = characteristic_coefficients(*lo_corner, a_rng[0])
    p_hi, _, _ = characteristic_coefficients(*hi_corner, a_rng[0])
    lower, upper = p_lo.copy(), p_hi.copy()
    for k, g in ((4, kd), (5, kp)):
        vals = [-a * g for a in a_rng]
        lower[k], upper[k] = min(vals), max(vals)
    return lower, upper


def _members(kp, kd, params: np.ndarray, times: np.ndarray, vehicle: Vehicle):
    """Polynomials (n_t, n_p, 6) and their physical labels."""
    a = np.asarray(vehicle.a_psidelta(times), dtype=float)
    p0, p1, p2 = characteristic_coefficients(
        params[None, :, 0], params[None, :, 1], params[None, :, 2], a[:, None]
    )
    return p0 + kp * p1 + kd * p2


def _label(t: float, prm) -> dict[str, float]:
    return {"t": float(t), "tau1": float(prm[0]), "tau2": float(prm[1]), "zeta": float(prm[2])}


def _sample(kp, kd, params, times, vehicle):
    """Stability of a sample: (worst label, worst roots, unstable label or None, n)."""
    polys = _members(kp, kd, params, times, vehicle)
    r = roots(polys)
    absc = r.real.max(axis=-1)
    ok = hurwitz_stable(polys)
    it, ip = np.unravel_index(int(np.argmax(absc)), absc.shape)
    worst = _label(times[it], params[ip])
    worst["spectral_abscissa"] = float(absc[it, ip])
    witness = None
    if not ok.all():
        bad = np.where(ok, -np.inf, absc)
        jt, jp = np.unravel_index(int(np.argmax(bad)), bad.shape)
        witness = _label(times[jt], params[jp])
        witness["a"] = float(vehicle.a_psidelta(times[jt]))
        witness["spectral_abscissa"] = float(absc[jt, jp])
    return worst, r[it, ip], witness, int(ok.size)


def _corner_times(boxes, window, vehicle):
    params = np.unique(np.array(list(itertools.product(*boxes)), dtype=float), axis=0)
    return params, _critical_times(vehicle, window)


def _degenerate(boxes) -> bool:
    return all(lo == hi for lo, hi in boxes)


def _physical_or_inconclusive(base: RobustnessResult, kp, kd, boxes, window, vehicle, what):
    """Turn an over-bound's unstable member into a physical witness, or NOT_CERTIFIED."""
    params, times = _corner_times(boxes, window, vehicle)
    worst, wr, witness, _ = _sample(kp, kd, params, times, vehicle)
    details = dict(base.details)
    details["overbound_witness"] = base.witness
    if witness is not None:
        details["witness_source"] = "box corner at a window end or critical point of a_psidelta"
        return RobustnessResult(base.theorem, base.assumptions, Verdict.UNSTABLE_MEMBER,
                                worst, wr, witness, details)
    details["reason"] = (
        f"{what} has an unstable member, but no box corner at an extremum of a_psidelta is "
        "unstable: the over-bound is inconclusive"
    )
    return RobustnessResult(base.theorem, base.assumptions, Verdict.NOT_CERTIFIED,
                            worst, wr, None, details)


def kharitonov_check(
    kp, kd, tau1, tau2, zeta, window=_WINDOW, vehicle: Vehicle | None = None
) -> RobustnessResult:
    """Kharitonov's theorem on the exact coefficient intervals of the yaw family.

    Parameters
    ----------
    kp, kd : float
        PD gains (finite).
    tau1, tau2, zeta : (float, float) or float
        Steering-machine intervals (s, s, -), positive; a float is a degenerate interval.
    window : (float, float)
        Burn window (s) inside the vehicle's fit window.
    vehicle : Vehicle, optional
        Default :meth:`Vehicle.paper`.

    Returns
    -------
    RobustnessResult
        ``CERTIFIED_STABLE`` proves every frozen-time member Hurwitz. An unstable
        Kharitonov polynomial is reported as ``UNSTABLE_MEMBER`` only when it is, or
        the box-corner sample contains, a physical member (witness (t, tau1, tau2, zeta));
        otherwise ``NOT_CERTIFIED`` (the intervals over-bound the correlated coefficients).
        ``worst_member`` is the least stable box corner at an extremum of a.

    Raises
    ------
    ModelError
        NaN gains, inverted intervals, non-positive time constants, window outside the fit.

    Examples
    --------
    >>> kharitonov_check(1.33, 0.2, 0.001, 0.02, 0.4).verdict   # the paper's design
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    """
    kp, kd, boxes, window, vehicle = _setup(kp, kd, tau1, tau2, zeta, window, vehicle)
    a_rng = _a_range(vehicle, window)
    lo, up = _intervals(kp, kd, boxes, a_rng)
    res = kharitonov(lo, up)
    assumptions = {"coefficient intervals enclose the family (exact bounds)": True,
                   **res.assumptions}
    details = {**res.details, "lower": lo, "upper": up, "a_range": a_rng, "window": window}
    params, times = _corner_times(boxes, window, vehicle)
    worst, wr, _, _ = _sample(kp, kd, params, times, vehicle)
    details["worst_member_source"] = _WORST_SOURCE
    base = RobustnessResult(res.theorem + " on the coefficient intervals", assumptions,
                            res.verdict, worst, wr, res.witness, details)
    if res.verdict is not Verdict.UNSTABLE_MEMBER:
        return base
    return _physical_or_inconclusive(base, kp, kd, boxes, window, vehicle,
                                     "the interval over-bound (" + res.details["reason"] + ")")


def vertex_check(
    kp, kd, tau1, tau2, zeta, window=_WINDOW, vehicle: Vehicle | None = None, *, n_times: int = 9
) -> RobustnessResult:
    """Hurwitz test of the box corners over a time grid (extrema of a included).

    A proof only for a single actuator (degenerate intervals): the members then form
    the segment p(a), a in [a_min, a_max], with direction proportional to Kd s + Kp, and
    the vertex lemma (Bhattacharyya, Chapellat & Keel 1995) makes its endpoints
    sufficient. Otherwise all-stable corners give ``NOT_CERTIFIED``.

    Examples
    --------
    >>> vertex_check(1.33, 0.2, 0.001, 0.02, 0.4).verdict
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    >>> vertex_check(1.33, 0.2, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4)).verdict
    <Verdict.NOT_CERTIFIED: 'not certified'>
    """
    kp, kd, boxes, window, vehicle = _setup(kp, kd, tau1, tau2, zeta, window, vehicle)
    if int(n_times) < 2:
        raise ModelError(f"`n_times` must be >= 2, got {n_times!r}")
    params, crit = _corner_times(boxes, window, vehicle)
    times = np.unique(np.concatenate([np.linspace(*window, int(n_times)), crit]))
    worst, wr, witness, n = _sample(kp, kd, params, times, vehicle)
    details = {"n_members": n, "n_corners": int(params.shape[0]), "times": times}
    theorem = "vertex test (box corners x time grid)"
    assumptions = {"time grid contains the extrema of a_psidelta": True}
    if witness is not None:
        details["reason"] = "an unstable corner member"
        return RobustnessResult(theorem, assumptions, Verdict.UNSTABLE_MEMBER, worst, wr,
                                witness, details)
    if _degenerate(boxes):
        a_rng = _a_range(vehicle, window)
        seg = _members(kp, kd, params, np.array([time_of_a(a, window, vehicle) for a in a_rng]),
                       vehicle)[:, 0, :]
        seg_res = vertex_test(seg)
        details["reason"] = seg_res.details["reason"]
        details["segment"] = seg
        return RobustnessResult(seg_res.theorem + " on the a-segment", {**assumptions,
                                **seg_res.assumptions}, seg_res.verdict, worst, wr, None, details)
    details["reason"] = (
        "all corner members stable; corners alone do not prove stability of a family that "
        "is multilinear/quadratic in (tau1, tau2, zeta)"
    )
    return RobustnessResult(theorem, assumptions, Verdict.NOT_CERTIFIED, worst, wr, None, details)


def _split(box: tuple[float, float], n: int) -> list[tuple[float, float]]:
    if box[0] == box[1]:
        return [box]
    e = np.linspace(box[0], box[1], n + 1)
    return [(float(a), float(b)) for a, b in zip(e[:-1], e[1:], strict=True)]


def _split_counts(n_split) -> tuple[int, int, int]:
    """``n_split`` as pieces per (tau1, tau2, zeta): an int splits tau2 only."""
    counts = (1, n_split, 1) if np.ndim(n_split) == 0 else tuple(n_split)
    if len(counts) != 3 or any(int(c) != c or int(c) < 1 for c in counts):
        raise ModelError(
            "`n_split` must be an int >= 1 or three ints >= 1 (tau1, tau2, zeta), "
            f"got {n_split!r}"
        )
    return tuple(int(c) for c in counts)


def _multilinear_boxes(boxes, a_rng, n_split) -> list[dict[str, tuple[float, float]]]:
    """Boxes in (tau1, tau2, u, zeta, b), u standing for tau2^2 on each tau2 piece."""
    n1, n2, n3 = _split_counts(n_split)
    b = (-a_rng[1], -a_rng[0])
    return [
        {"tau1": t1, "tau2": t2, "u": (t2[0] ** 2, t2[1] ** 2), "zeta": z, "b": b}
        for t1, t2, z in itertools.product(_split(boxes[0], n1), _split(boxes[1], n2),
                                          _split(boxes[2], n3))
    ]


def _multilinear_coefficients(kp, kd, tau1, tau2, u, zeta, b) -> np.ndarray:
    """p of the u over-bound (from :data:`robustyaw.family.yaw.OVERBOUND_POLYS`)."""
    vals = dict(zip(OVERBOUND_PARAMS, np.broadcast_arrays(
        *(np.asarray(x, float) for x in (tau1, tau2, u, zeta, b))), strict=True))
    shape = vals["tau1"].shape
    p0, p1, p2 = ([np.broadcast_to(c.evaluate(vals), shape) for c in p] for p in OVERBOUND_POLYS)
    return np.stack([x + kp * y + kd * z for x, y, z in zip(p0, p1, p2, strict=True)], axis=-1)


def _overbound_terms(kp, kd) -> dict[tuple[str, ...], np.ndarray]:
    """Monomial -> coefficient vector (highest power first) of p0 + kp p1 + kd p2."""
    terms: dict[tuple[str, ...], np.ndarray] = {}
    for polys, g in zip(OVERBOUND_POLYS, (1.0, kp, kd), strict=True):
        for i, p in enumerate(polys):
            for e, c in p.terms.items():
                names = tuple(n for n, k in zip(OVERBOUND_PARAMS, e, strict=True) if k)
                terms.setdefault(names, np.zeros(len(polys)))[i] += g * float(c)
    return terms


def edge_check(
    kp, kd, tau1, tau2, zeta, window=_WINDOW, vehicle: Vehicle | None = None, *, n_split=4
) -> RobustnessResult:
    """Edge theorem on a polytopic over-bound of the yaw family.

    With tau2^2 replaced by an independent u in [l^2, h^2] on sub-intervals [l, h] of
    tau2, the coefficients are multilinear in
    (tau1, tau2, u, zeta, a); a multilinear map sends a box into the convex hull of its
    32 vertex images (multilinear interpolation is exact), so the union of these hulls
    contains the family. Each hull is a polytope of polynomials; every pair of its
    vertices is tested with Bialas' exact segment criterion
    (:func:`robustyaw.analyses.polytopic.edge_test`; all pairs include the exposed
    edges). This is the same over-bound as :func:`valueset_check`, tested by another
    theorem. For a single actuator the over-bound is exact (the a-segment).

    Parameters
    ----------
    kp, kd, tau1, tau2, zeta, window, vehicle
        As in :func:`kharitonov_check`.
    n_split : int or (int, int, int)
        Pieces per actuator interval: an int splits tau2 only; a triple splits
        (tau1, tau2, zeta). Finer splits shrink the over-bound (fewer NOT_CERTIFIED).

    Examples
    --------
    >>> edge_check(1.33, 0.2, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4)).verdict
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    """
    kp, kd, boxes, window, vehicle = _setup(kp, kd, tau1, tau2, zeta, window, vehicle)
    n_split = _split_counts(n_split)
    a_rng = _a_range(vehicle, window)
    names = OVERBOUND_PARAMS
    verts, edges = [], []
    for sub in _multilinear_boxes(boxes, a_rng, n_split):
        corners = np.array(list(itertools.product(*(sub[n] for n in names))))
        v = np.unique(_multilinear_coefficients(kp, kd, *corners.T), axis=0)
        pairs = np.array(list(itertools.combinations(range(len(v)), 2)), dtype=int)
        edges.append(pairs.reshape(-1, 2) + sum(len(x) for x in verts))
        verts.append(v)
    res = edge_test(np.concatenate(verts), np.concatenate(edges), n_grid=0)
    return _on_overbound(res, "polytopic", "polytopes enclose the family", "the polytope",
                         kp, kd, boxes, window, vehicle, n_split, a_rng)


def _on_overbound(res, kind, enclosure, what, kp, kd, boxes, window, vehicle, n_split, a_rng):
    """Wrap a generic check run on an over-bound of the yaw family: worst sampled member,
    the enclosure assumption, and a physical witness (or 'inconclusive') if it failed."""
    params, times = _corner_times(boxes, window, vehicle)
    worst, wr, _, _ = _sample(kp, kd, params, times, vehicle)
    details = {"worst_member_source": _WORST_SOURCE, **res.details,
               "n_split": n_split, "a_range": a_rng}
    assumptions = {enclosure: True, **res.assumptions}
    theorem = f"{res.theorem} on a {kind} over-bound"
    base = RobustnessResult(theorem, assumptions, res.verdict, worst, wr, res.witness, details)
    if res.verdict is not Verdict.UNSTABLE_MEMBER:
        return base
    return _physical_or_inconclusive(base, kp, kd, boxes, window, vehicle, what)


def valueset_check(
    kp, kd, tau1, tau2, zeta, window=_WINDOW, vehicle: Vehicle | None = None, *, n_split=4
) -> RobustnessResult:
    """Zero exclusion (mapping theorem) on a multilinear over-bound of the yaw family.

    p is multilinear in (tau1, tau2, u, zeta, a) once tau2^2 is replaced by an
    independent u; on each sub-interval [l, h] of tau2, u ranges over [l^2, h^2]. The
    union of these boxes contains the family; the test is
    :func:`robustyaw.analyses.valueset.zero_exclusion_test`. ``n_split`` as in
    :func:`edge_check`.

    Examples
    --------
    >>> valueset_check(1.33, 0.2, 0.001, 0.02, 0.4).verdict
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    """
    from robustyaw.analyses.valueset import MultilinearFamily, zero_exclusion_test

    kp, kd, boxes, window, vehicle = _setup(kp, kd, tau1, tau2, zeta, window, vehicle)
    n_split = _split_counts(n_split)
    a_rng = _a_range(vehicle, window)
    fam = MultilinearFamily.from_terms(_overbound_terms(kp, kd))
    sub_boxes = _multilinear_boxes(boxes, a_rng, n_split)
    res = zero_exclusion_test(fam, sub_boxes)
    return _on_overbound(res, "multilinear", "multilinear boxes enclose the family",
                         "the over-bound", kp, kd, boxes, window, vehicle, n_split, a_rng)


def worst_member_search(
    kp, kd, tau1, tau2, zeta, window=_WINDOW, vehicle: Vehicle | None = None, *,
    n_random: int = 512, n_times: int = 17, seed: int = 0,
) -> RobustnessResult:
    """Sampled search for the member with the largest spectral abscissa (evidence, not proof).

    Samples: the box corners and ``n_random`` seeded uniform interior points, at
    ``n_times`` instants of the window plus the extrema of a_psidelta.

    Returns
    -------
    RobustnessResult
        ``UNSTABLE_MEMBER`` with a physical witness if a sampled member is not Hurwitz,
        else ``NOT_CERTIFIED`` (sampling proves nothing); ``details`` holds the sample
        sizes and ``seed``.

    Examples
    --------
    >>> res = worst_member_search(1.33, 0.2, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4), n_random=64)
    >>> res.verdict.name, res.worst_member["spectral_abscissa"] < 0
    ('NOT_CERTIFIED', True)
    """
    kp, kd, boxes, window, vehicle = _setup(kp, kd, tau1, tau2, zeta, window, vehicle)
    if int(n_random) < 0 or int(n_times) < 2:
        raise ModelError(f"`n_random` must be >= 0 and `n_times` >= 2, got {n_random}, {n_times}")
    corners, crit = _corner_times(boxes, window, vehicle)
    parts = [corners]
    if int(n_random) > 0:
        parts.append(actuator_samples(*boxes, kind="random", n=int(n_random), seed=int(seed)))
    params = np.concatenate(parts)
    times = np.unique(np.concatenate([np.linspace(*window, int(n_times)), crit]))
    worst, wr, witness, n = _sample(kp, kd, params, times, vehicle)
    details = {"n_members": n, "n_params": int(params.shape[0]), "n_times": int(times.size),
               "seed": int(seed)}
    theorem = "sampled worst-member search (evidence, not proof)"
    if witness is not None:
        details["reason"] = "a sampled member is not Hurwitz"
        return RobustnessResult(theorem, {}, Verdict.UNSTABLE_MEMBER, worst, wr, witness, details)
    details["reason"] = "all sampled members Hurwitz; sampling is evidence, not proof"
    return RobustnessResult(theorem, {}, Verdict.NOT_CERTIFIED, worst, wr, None, details)

"""Value-set zero exclusion for multilinear polynomial families (mapping theorem).

A *multilinear family* has coefficients that are multilinear functions of
independent parameters ``q`` ranging over a box ``Q``::

    p(s, q) = sum_m c_m(s) prod_{i in m} q_i        (each q_i at most once per monomial).

Robust stability test (Barmish 1994, ch. 7 and 14; Bhattacharyya, Chapellat and
Keel 1995, ch. 11): the family is Hurwitz stable for every ``q`` in ``Q`` when

(a) *degree invariance*: the leading coefficient does not vanish on ``Q``;
(b) *one stable member*: the centre of ``Q`` gives a Hurwitz polynomial;
(c) *zero exclusion*: ``0`` is not in the value set ``p(jw, Q)`` for any
    ``w >= 0``.

Zero exclusion is proven, not sampled:

- *Mapping theorem*: ``p(jw, Q)`` lies in the convex hull of the images of the
  vertices of ``Q``. For a unit direction ``d`` the functional
  ``Re(conj(d) p(jw, q))`` is multilinear in ``q``, so its minimum over ``Q`` is
  the minimum over the vertices; ``min_v Re(conj(d) z_v) > 0`` proves exclusion
  at ``w``. ``d`` runs over the iterates of Gilbert's nearest-point algorithm
  started at the (sub-)box centre's image, and the four axis directions (which
  make the test exact for interval polynomials, whose value set is Kharitonov's
  rectangle); the best margin is kept.
- *Frequency cut-off*: the even part ``E(w) = Re p(jw)`` and the odd part
  ``O(w) = Im p(jw) / w`` are polynomials in ``w`` whose coefficients range over
  the vertex intervals. A Fujiwara/Cauchy-type bound: if
  ``|w| > (m |c_k|max / |c_lead|min)^(1/(deg - k))`` for each of the ``m``
  non-zero lower terms, then ``|c_lead w^deg| > sum |c_k w^k|`` and the part has no
  zero. Beyond the smaller of the two bounds no member can reach 0.
- *Between grid points*: on ``[w_lo, w_hi]`` with centre ``w_c`` and half-width
  ``h``, ``|d/dw Re(conj(d) p(jw, q))| <= |d_r| L_re + |d_i| L_im`` where ``L_re``,
  ``L_im`` bound the derivatives of the even and odd parts by interval arithmetic
  over the coefficient ranges and the interval. Exclusion on the whole interval
  holds when ``margin(w_c) > L h``; intervals that fail are bisected.

A union of boxes may be given (e.g. sub-boxes of an over-bounding
reparametrisation); the value set of the union is covered by the union of the
sub-box hulls, and each sub-box is tested with its own direction.

Floating point: a margin counts as positive only when it exceeds
``rtol * scale`` (``scale`` = largest vertex image modulus plus ``L h``).

References
----------
B. R. Barmish, *New Tools for Robustness of Linear Systems*, Macmillan, 1994:
zero exclusion condition (ch. 7), mapping theorem (ch. 14).
S. P. Bhattacharyya, H. Chapellat, L. H. Keel, *Robust Control: The Parametric
Approach*, Prentice Hall, 1995, ch. 11.
L. A. Zadeh, C. A. Desoer, *Linear System Theory*, 1963 (mapping theorem).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable, roots
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.errors import PolynomialError
from robustyaw.validation import interval

__all__ = [
    "MultilinearFamily",
    "zero_exclusion_test",
    "frequency_cutoff",
    "gilbert_directions",
    "THEOREM",
]

THEOREM = "zero exclusion + mapping theorem"
#: Fixed directions tried besides the centre phase: they make the test exact for
#: interval polynomials, whose value set is an axis-parallel rectangle.
_AXES = (1.0 + 0j, 1j, -1.0 + 0j, -1j)
Box = Mapping[str, tuple[float, float]]


@dataclass(frozen=True, eq=False)
class MultilinearFamily:
    """Coefficients multilinear in named parameters.

    Parameters
    ----------
    names : tuple of str
        Parameter names, in the order used by :meth:`coefficients`.
    monomials : tuple of tuple of str
        Each monomial is a tuple of distinct names (``()`` is the constant term).
    vectors : numpy.ndarray, shape (n_monomials, n + 1)
        Coefficient vector of each monomial, highest power of ``s`` first.

    Examples
    --------
    ``p(s) = s^2 + q1 s + q1 q2`` (Barmish 1994 style two-parameter family):

    >>> fam = MultilinearFamily.from_terms({(): [1, 0, 0], ("q1",): [0, 1, 0],
    ...                                     ("q1", "q2"): [0, 0, 1]})
    >>> fam.names, fam.degree
    (('q1', 'q2'), 2)
    >>> fam.coefficients([[2.0, 3.0]]).tolist()
    [[1.0, 2.0, 6.0]]
    """

    names: tuple[str, ...]
    monomials: tuple[tuple[str, ...], ...]
    vectors: np.ndarray

    @classmethod
    def from_terms(
        cls, terms: Mapping[tuple[str, ...] | str, Sequence[float]]
    ) -> MultilinearFamily:
        """Build from ``{monomial: coefficient vector}``; a str key is a one-name monomial."""
        if not terms:
            raise PolynomialError("`terms` must hold at least one monomial")
        monos, vecs = [], []
        n1 = None
        for key, vec in terms.items():
            mono = (key,) if isinstance(key, str) else tuple(key)
            if len(set(mono)) != len(mono):
                raise PolynomialError(
                    f"`terms` monomial {mono!r} repeats a parameter (not multilinear)"
                )
            v = np.asarray(vec, dtype=float)
            if v.ndim != 1 or not np.all(np.isfinite(v)):
                raise PolynomialError(f"`terms[{mono!r}]` must be a finite 1-D coefficient vector")
            if n1 is None:
                n1 = v.size
            elif v.size != n1:
                raise PolynomialError(
                    f"`terms[{mono!r}]` has {v.size} coefficients, expected {n1} (same degree)"
                )
            monos.append(tuple(sorted(mono)))
            vecs.append(v)
        names = tuple(sorted({n for m in monos for n in m}))
        arr = np.array(vecs)
        arr.setflags(write=False)
        return cls(names, tuple(monos), arr)

    @classmethod
    def interval_polynomial(
        cls, lower: Sequence[float], upper: Sequence[float]
    ) -> tuple[MultilinearFamily, dict[str, tuple[float, float]]]:
        """An interval polynomial: coefficient ``k`` (highest power first) is parameter ``c{k}``.

        Returns the family and its box.
        """
        lo = np.asarray(lower, dtype=float)
        hi = np.asarray(upper, dtype=float)
        if lo.shape != hi.shape or lo.ndim != 1:
            raise PolynomialError("`lower` and `upper` must be 1-D of the same length")
        n1 = lo.size
        terms = {}
        box = {}
        for k in range(n1):
            e = np.zeros(n1)
            e[k] = 1.0
            name = f"c{k}"
            terms[(name,)] = e
            box[name] = interval((lo[k], hi[k]), f"lower/upper[{k}]", PolynomialError)
        return cls.from_terms(terms), box

    @property
    def degree(self) -> int:
        """Nominal degree ``n`` (length of the coefficient vectors minus one)."""
        return self.vectors.shape[1] - 1

    def coefficients(self, values) -> np.ndarray:
        """Coefficients at parameter values ``(..., n_params)`` -> ``(..., n + 1)``."""
        q = np.asarray(values, dtype=float)
        if q.shape[-1] != len(self.names):
            raise PolynomialError(
                f"`values` must end with {len(self.names)} parameters {self.names}, got {q.shape}"
            )
        idx = {n: i for i, n in enumerate(self.names)}
        out = np.zeros(q.shape[:-1] + (self.vectors.shape[1],))
        for mono, vec in zip(self.monomials, self.vectors, strict=True):
            w = np.ones(q.shape[:-1])
            for n in mono:
                w = w * q[..., idx[n]]
            out += w[..., None] * vec
        return out

    def _boxes(self, box: Box | Sequence[Box]) -> np.ndarray:
        boxes = [box] if isinstance(box, Mapping) else list(box)
        if not boxes:
            raise PolynomialError("`box` must be a box or a non-empty sequence of boxes")
        out = np.empty((len(boxes), len(self.names), 2))
        for b, bx in enumerate(boxes):
            missing = set(self.names) - set(bx)
            extra = set(bx) - set(self.names)
            if missing or extra:
                raise PolynomialError(
                    f"`box` must give exactly the parameters {self.names}; "
                    f"missing {sorted(missing)}, unknown {sorted(extra)}"
                )
            for i, n in enumerate(self.names):
                out[b, i] = interval(bx[n], f"box[{n!r}]", PolynomialError)
        return out


def _vertices(boxes: np.ndarray) -> np.ndarray:
    """(B, m, 2) boxes -> (B, 2^m, m) vertices."""
    m = boxes.shape[1]
    corners = np.array(list(itertools.product((0, 1), repeat=m)), dtype=int).reshape(-1, m)
    return boxes[:, np.arange(m)[None, :], corners]


def _part_bound(lead_min_abs: float, lower_max_abs: np.ndarray, degs: np.ndarray,
                deg: int) -> float:
    """Fujiwara/Cauchy-type bound on |w| for the zeros of one part (inf if lead can vanish)."""
    if not lead_min_abs > 0:
        return math.inf
    nz = lower_max_abs > 0
    m = int(nz.sum())
    if m == 0:
        return 0.0
    return float(np.max((m * lower_max_abs[nz] / lead_min_abs) ** (1.0 / (deg - degs[nz]))))


def frequency_cutoff(cmin: np.ndarray, cmax: np.ndarray) -> float:
    """Frequency beyond which ``p(jw) != 0`` for every coefficient vector in the box.

    Parameters
    ----------
    cmin, cmax : array_like, shape (n + 1,)
        Coefficient ranges, highest power first.

    Examples
    --------
    ``s^2 + 2``: the even part ``2 - w^2`` vanishes at ``sqrt(2)``, the bound is
    ``sqrt(2)`` (the odd part is identically zero, so it gives no bound):

    >>> round(frequency_cutoff([1.0, 0.0, 2.0], [1.0, 0.0, 2.0]), 6)
    1.414214

    ``s^2 + s + 1``: the odd part ``O(w) = 1`` never vanishes, so no ``w > 0`` can
    give a zero and the cut-off is 0 (``w = 0`` is the constant coefficient):

    >>> frequency_cutoff([1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    0.0
    """
    cmin = np.asarray(cmin, dtype=float)[::-1]  # ascending powers
    cmax = np.asarray(cmax, dtype=float)[::-1]
    absmax = np.maximum(np.abs(cmin), np.abs(cmax))
    absmin = np.where(cmin * cmax > 0, np.minimum(np.abs(cmin), np.abs(cmax)), 0.0)
    n = cmin.size - 1
    bounds = []
    for parity in (0, 1):  # even part E(w) (powers k), odd part O(w) (powers k - 1)
        ks = np.arange(parity, n + 1, 2)
        if ks.size == 0:
            continue
        lead = int(ks[-1])
        bounds.append(_part_bound(absmin[lead], absmax[ks[:-1]], ks[:-1] - parity, lead - parity))
    return float(min(bounds))


def _derivative_bounds(cmin, cmax, wl, wh):
    """Bounds on |d Re p(jw)/dw| and |d Im p(jw)/dw| on [wl, wh] x coefficient box.

    cmin, cmax: (..., n + 1) highest first; wl, wh: (I,) -> (I, ...) each.
    """
    n = cmin.shape[-1] - 1
    lo_re = hi_re = lo_im = hi_im = 0.0
    for k in range(1, n + 1):
        sgn = (-1.0) ** (k // 2)
        a = sgn * k * cmin[..., n - k]
        b = sgn * k * cmax[..., n - k]
        a, b = np.minimum(a, b), np.maximum(a, b)
        pl = (wl ** (k - 1)).reshape(wl.shape + (1,) * a.ndim)
        ph = (wh ** (k - 1)).reshape(wh.shape + (1,) * a.ndim)
        lo = np.minimum(a * pl, a * ph)
        hi = np.maximum(b * pl, b * ph)
        if k % 2 == 0:
            lo_re, hi_re = lo_re + lo, hi_re + hi
        else:
            lo_im, hi_im = lo_im + lo, hi_im + hi
    l_re = np.maximum(np.abs(lo_re), np.abs(hi_re))
    l_im = np.maximum(np.abs(lo_im), np.abs(hi_im))
    return l_re, l_im


def _jw_powers(w: np.ndarray, n: int) -> np.ndarray:
    """(I,) -> (I, n + 1) of (jw)^(n - i), matching highest-first coefficients."""
    k = np.arange(n, -1, -1)
    return (1j * w[:, None]) ** k


def gilbert_directions(z: np.ndarray, x0: np.ndarray, iterations: int) -> list[np.ndarray]:
    """Unit directions from Gilbert's nearest-point iteration on conv(z), batched.

    ``z`` (..., V) are points, ``x0`` (...) a point of their convex hull (e.g. the
    image of a multilinear family's box centre, the mean of the vertex images).
    Each iterate ``x_k`` is the hull point nearest 0 found so far; its phase is a
    candidate separating direction. Any direction gives a valid lower bound
    ``min_v Re(conj(d) z_v)`` on the distance; the iteration only picks good ones.

    References
    ----------
    E. G. Gilbert, "An iterative procedure for computing the minimum of a quadratic
    form on a convex set", SIAM J. Control 4 (1), 1966.
    """
    x = x0.astype(complex)
    prev = x
    out = []
    for _ in range(iterations + 1):
        mod = np.abs(x)
        d = np.where(mod > 0, x / np.where(mod > 0, mod, 1.0), 1.0)
        out.append(d)
        proj = (np.conj(d)[..., None] * z).real
        s = np.take_along_axis(z, np.argmin(proj, axis=-1)[..., None], axis=-1)[..., 0]
        # Next iterate: the nearer of the points of [x, s] and [prev, s] closest to 0
        # (both segments lie in the hull); the second makes polygon edges converge.
        x1, x2 = _nearest_on_segment(x, s), _nearest_on_segment(prev, s)
        x = np.where(np.abs(x2) < np.abs(x1), x2, x1)
        prev = s
    return out


def _nearest_on_segment(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Point of the segment [a, b] nearest the origin (complex, batched)."""
    step = b - a
    den = np.abs(step) ** 2
    t = np.where(den > 0, -(np.conj(a) * step).real / np.where(den > 0, den, 1.0), 0.0)
    return a + np.clip(t, 0.0, 1.0) * step


def _interval_margins(vc, cc, cmin, cmax, wl, wh, iterations):
    """Normalised margins (I, B) of intervals [wl, wh]; > 0 proves exclusion there.

    vc: (B, V, n + 1) vertex coefficients; cc: (B, n + 1) centre coefficients;
    cmin/cmax: (B, n + 1) coefficient ranges per sub-box.
    """
    n = vc.shape[-1] - 1
    w = 0.5 * (wl + wh)
    h = 0.5 * (wh - wl)
    pw = _jw_powers(w, n)
    z = np.einsum("ik,bvk->ibv", pw, vc)  # (I, B, V)
    pc = pw @ cc.T  # (I, B): centre image = mean of the vertex images (multilinear)
    l_re, l_im = _derivative_bounds(cmin, cmax, wl, wh)  # (I, B)
    scale = np.max(np.abs(z), axis=-1)
    best = np.full(pc.shape, -np.inf)
    dirs = gilbert_directions(z, pc, iterations)
    dirs += [np.full(pc.shape, d0) for d0 in _AXES]
    for d in dirs:
        m = np.min((np.conj(d)[..., None] * z).real, axis=-1)
        lip = np.abs(d.real) * l_re + np.abs(d.imag) * l_im
        best = np.maximum(best, (m - lip * h[:, None]) / (scale + lip * h[:, None]))
    return best


def zero_exclusion_test(
    family: MultilinearFamily,
    box: Box | Sequence[Box],
    *,
    n_initial: int = 64,
    max_depth: int = 24,
    max_intervals: int = 200_000,
    rtol: float = 1e-9,
    iterations: int = 12,
    n_random: int = 2000,
    seed: int = 0,
) -> RobustnessResult:
    """Prove robust Hurwitz stability of a multilinear family by zero exclusion.

    Parameters
    ----------
    family : MultilinearFamily
    box : mapping name -> (lo, hi), or a sequence of such boxes whose union is the
        uncertainty set.
    n_initial : int
        Initial number of uniform frequency intervals on ``[0, cutoff]``.
    max_depth : int
        Maximum number of bisections of an initial interval.
    max_intervals : int
        Give up (``NOT_CERTIFIED``) beyond this many pending intervals.
    rtol : float
        A normalised margin must exceed ``rtol`` to count (floating-point guard).
    iterations : int
        Gilbert iterations used to choose separating directions at each interval.
    n_random, seed : int
        When zero exclusion cannot be proven, ``n_random`` members drawn uniformly
        (seeded) are tested for a counter-example (``UNSTABLE_MEMBER``).

    Returns
    -------
    RobustnessResult
        ``theorem`` = ``'zero exclusion + mapping theorem'``; ``details`` holds
        ``frequency_cutoff``, ``n_intervals``, ``min_normalised_margin``,
        ``breakpoints`` (the certified interval ends) and ``n_boxes``.

    Examples
    --------
    Interval polynomial ``s^3 + [2, 3] s^2 + [3, 4] s + [1, 2]`` (Kharitonov-stable):

    >>> fam, box = MultilinearFamily.interval_polynomial([1, 2, 3, 1], [1, 3, 4, 2])
    >>> zero_exclusion_test(fam, box).verdict.name
    'CERTIFIED_STABLE'
    """
    boxes = family._boxes(box)
    names = family.names
    verts = _vertices(boxes)  # (B, V, m)
    vc = family.coefficients(verts)  # (B, V, n + 1)
    centres = boxes.mean(axis=-1)  # (B, m)
    cc = family.coefficients(centres)
    full_centre = family.coefficients(centres.mean(axis=0))
    assumptions = {"degree invariance": False, "stable member": False, "zero exclusion": False}

    def member(q):
        return {n: float(v) for n, v in zip(names, q, strict=True)}

    lead = vc[..., 0]
    if not (np.all(lead > 0) or np.all(lead < 0)):
        i = np.unravel_index(np.argmin(np.abs(lead)), lead.shape)
        return RobustnessResult(
            THEOREM, assumptions, Verdict.NOT_CERTIFIED, worst_member=member(verts[i]),
            details={"reason": "degree invariance failed: the leading coefficient can vanish"},
        )
    assumptions["degree invariance"] = True
    sample = np.concatenate([full_centre[None], cc, vc.reshape(-1, vc.shape[-1])])
    qs = np.concatenate([centres.mean(axis=0)[None], centres, verts.reshape(-1, len(names))])
    r = roots(sample)
    absc = r.real.max(axis=-1)
    worst = int(np.argmax(absc))
    ok = hurwitz_stable(sample)
    base = dict(worst_member=member(qs[worst]), worst_roots=r[worst])
    if not ok[0]:
        return RobustnessResult(THEOREM, assumptions, Verdict.UNSTABLE_MEMBER,
                                witness=member(qs[0]), details={"reason": "centre unstable"},
                                **base)
    assumptions["stable member"] = True
    if not np.all(ok):
        bad = int(np.flatnonzero(~ok)[0])
        return RobustnessResult(THEOREM, assumptions, Verdict.UNSTABLE_MEMBER,
                                witness=member(qs[bad]),
                                details={"reason": "unstable vertex or sub-box centre"}, **base)
    cmin_b, cmax_b = vc.min(axis=1), vc.max(axis=1)  # (B, n + 1)
    cutoff = frequency_cutoff(cmin_b.min(axis=0), cmax_b.max(axis=0))
    edges = np.linspace(0.0, cutoff, n_initial + 1)
    wl, wh = edges[:-1], edges[1:]
    done_l, done_h, margins = [], [], []
    depth = 0
    reason = None
    while wl.size:
        chunk = max(1, 2_000_000 // max(1, vc.shape[0] * vc.shape[1]))
        mm = np.concatenate([
            _interval_margins(vc, cc, cmin_b, cmax_b, wl[i:i + chunk], wh[i:i + chunk],
                              iterations)
            .min(axis=1)
            for i in range(0, wl.size, chunk)
        ])
        good = mm > rtol
        done_l.append(wl[good])
        done_h.append(wh[good])
        margins.append(mm[good])
        wl, wh = wl[~good], wh[~good]
        if not wl.size:
            break
        depth += 1
        if depth > max_depth or 2 * wl.size > max_intervals:
            reason = (f"zero exclusion not proven on {wl.size} frequency interval(s) near "
                      f"w = {float(wl[0]):.6g} rad/s")
            break
        mid = 0.5 * (wl + wh)
        wl, wh = np.concatenate([wl, mid]), np.concatenate([mid, wh])
    dl, dh, mg = (np.concatenate(x) for x in (done_l, done_h, margins))
    order = np.argsort(dl)
    details = {
        "frequency_cutoff": cutoff,
        "n_intervals": int(dl.size),
        "min_normalised_margin": float(mg.min()) if mg.size else float("nan"),
        "breakpoints": np.concatenate([dl[order], dh[order][-1:]]) if dl.size else np.zeros(0),
        "n_boxes": int(boxes.shape[0]),
        "max_depth_used": depth,
    }
    if reason is not None:
        details["reason"] = reason
        details["failed_intervals"] = np.stack([wl, wh], axis=-1)
        # Look for a counter-example among seeded random members of the boxes.
        rng = np.random.default_rng(seed)
        pick = rng.integers(0, boxes.shape[0], n_random)
        lo, hi = boxes[pick, :, 0], boxes[pick, :, 1]
        qr = lo + rng.random(lo.shape) * (hi - lo)
        bad = ~hurwitz_stable(family.coefficients(qr))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            details["reason"] += "; a random member is unstable"
            return RobustnessResult(THEOREM, assumptions, Verdict.UNSTABLE_MEMBER,
                                    witness=member(qr[k]), details=details, **base)
        return RobustnessResult(THEOREM, assumptions, Verdict.NOT_CERTIFIED, details=details,
                                **base)
    assumptions["zero exclusion"] = True
    return RobustnessResult(THEOREM, assumptions, Verdict.CERTIFIED_STABLE, details=details, **base)

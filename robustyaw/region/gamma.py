"""Certified D-stability: every member's roots in a region Gamma of the left half-plane.

Gamma is the intersection of up to two constraints on every root ``s``:

- **decay** ``Re s < -sigma``: the family is shifted, ``p(s - sigma)`` (exact rational
  arithmetic on the coefficient polynomials, :func:`shifted_family`), and the shifted
  family's Hurwitz stability is certified by the unchanged engine;
- **damping** ``zeta >= zeta_min``: the roots lie in the open sector
  ``|arg(-s)| < arccos(zeta_min)``. Its boundary, the ray ``s = w u`` with
  ``u = -zeta + j sqrt(1 - zeta^2)``, ``w >= 0`` (and its mirror image, covered by the
  real coefficients), is mapped by :class:`SectorOracle`: the engine's zero exclusion
  along the ray, Bernstein bounds of ``Re(conj(d) p(w u))`` with the exact rational
  powers of ``u`` (``u`` is a rational point of the unit circle with ``zeta >=
  zeta_min``: a claim at least as strong as asked), a modulus cut-off beyond which the
  leading term dominates, and one member inside the sector: the centre member, proven
  by the exact Routh test of ``g(s) = p(-j u s) p(j conj(u) s)`` (real coefficients,
  Hurwitz iff the roots of ``p`` lie in the open sector).

The zero-exclusion argument is the one for the imaginary axis (Barmish 1994, ch. 7;
for general regions, ch. 14): roots move continuously, cannot come from infinity
(degree invariance) and cannot cross the boundary; one member inside means all are.

References
----------
B. R. Barmish, *New Tools for Robustness of Linear Systems*, 1994, ch. 7 and 14.
J. Ackermann, *Robust Control: The Parameter Space Approach*, Springer 2002, ch. 3
(Gamma-stability, damping sectors).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from math import comb
from typing import Any

import numpy as np
import shapely

from robustyaw.analyses.dpartition import stability_region
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import RegionError
from robustyaw.family.expr import Polynomial
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.certified import RefinementBudget, certified_region
from robustyaw.region.engine import EngineSettings, certify_cells, verify_cells
from robustyaw.region.exact import exact_member, exact_routh
from robustyaw.region.oracles import (
    BernsteinOracle,
    _arb_matrix,
    _dense,
    _transform_axis,
    arb_power_ranges,
)
from robustyaw.validation import finite_float

__all__ = ["shifted_family", "sector_point", "SectorOracle", "GammaRegion", "gamma_region",
           "CertifiedBound", "certified_damping", "certified_decay"]


def _check_plain(family):
    from robustyaw.family.delay import DelayFamily

    if not isinstance(family, ParametricFamily) or isinstance(family, DelayFamily):
        raise RegionError(f"`family` must be a (delay-free) ParametricFamily, got "
                          f"{type(family).__name__}")


def shifted_family(family: ParametricFamily, sigma: float) -> ParametricFamily:
    """The family of ``p(s - sigma)`` (exact): Hurwitz iff every root has ``Re s < -sigma``.

    Examples
    --------
    >>> fam = ParametricFamily(["1", "3", "2"])          # (s + 1)(s + 2)
    >>> shifted_family(fam, 0.5).coefficients([[]]).tolist()   # (s + 0.5)(s + 1.5)
    [[1.0, 2.0, 0.75]]
    """
    _check_plain(family)
    sigma = finite_float(sigma, "sigma", RegionError)
    if sigma < 0:
        raise RegionError(f"`sigma` must be >= 0, got {sigma!r}")
    sg = Fraction(sigma)
    out = []
    for x in family.polynomials():
        n = len(x) - 1
        asc = list(x[::-1])
        new = []
        for i in range(n + 1):
            acc = Polynomial.constant(family.names, 0)
            for j in range(i, n + 1):
                f = comb(j, i) * (-sg) ** (j - i)
                acc = acc + (asc[j] * f if family.n_params else Polynomial.constant(
                    family.names, asc[j].constant_value() * f))
            new.append(acc)
        out.append(new[::-1])
    return ParametricFamily(*out, params=dict(zip(family.names, family.box, strict=True)),
                            gains=family.gain_names,
                            name=f"{family.name} shifted by {sigma:g}")


def sector_point(zeta_min: float) -> tuple[Fraction, Fraction, float]:
    """A rational ``u = (ur, ui)`` on the unit circle with ``-ur = zeta >= zeta_min``
    (``zeta - zeta_min < 1e-9``): the sector ray's direction; returns ``(ur, ui, zeta)``."""
    z = finite_float(zeta_min, "damping", RegionError)
    if not 0.0 < z < 1.0:
        raise RegionError(f"`damping` must lie in the open interval (0, 1), got {z!r}")
    t = Fraction(int(np.ceil(np.sqrt((1 + z) / (1 - z)) * 1e9)) + 1, 10 ** 9)
    ur = (1 - t * t) / (1 + t * t)
    ui = 2 * t / (1 + t * t)
    while -ur < Fraction(z):          # guard the rounding of the square root
        t += Fraction(1, 10 ** 9)
        ur, ui = (1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)
    return ur, ui, float(-ur)


def _upow(ur: Fraction, ui: Fraction, n: int):
    out = [(Fraction(1), Fraction(0))]
    for _ in range(n):
        a, b = out[-1]
        out.append((a * ur - b * ui, a * ui + b * ur))
    return out


class SectorOracle(BernsteinOracle):
    """Bounds of ``Re(conj(d) p(w u))`` along the damping sector's ray (see module text)."""

    name = "sector-bernstein"

    def __init__(self, family: ParametricFamily, damping: float):
        _check_plain(family)
        self.ur, self.ui, self.zeta = sector_point(damping)
        self.requested = float(damping)
        self._pow = _upow(self.ur, self.ui, family.degree)
        self._u = complex(float(self.ur), float(self.ui))
        super().__init__(family)

    def _parts(self):
        T = self.family.tensor
        re = np.array([float(a) for a, _ in self._pow])
        im = np.array([float(b) for _, b in self._pow])
        extra = (None,) * (T.ndim - 1)
        return re[(slice(None), *extra)] * T, im[(slice(None), *extra)] * T

    def image(self, w, z) -> np.ndarray:
        """``p(w u)`` at points ``z``."""
        c = self.family.evaluate_tensor(z)
        x = (np.asarray(w, float) * self._u)[:, None] ** np.arange(self.family.degree + 1)
        return np.sum(c * x, axis=1)

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """``w`` beyond which ``|c_n| w^n > sum_j |c_j| w^j`` on the box (modulus)."""
        from robustyaw.region.delay_oracle import delay_cutoff_from_bounds

        clo, chi = self.coefficient_bounds(zlo, zhi)
        n = self.family.degree
        amax = np.maximum(np.abs(clo[:, :n]), np.abs(chi[:, :n]))
        return delay_cutoff_from_bounds(clo[:, n], chi[:, n], amax)

    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """Bernstein coefficients in arb balls (exact powers of ``u``): True where > 0."""
        import flint

        entries = self.family.exact_tensor_entries()
        q = [(flint.arb(flint.fmpq(a.numerator, a.denominator)),
              flint.arb(flint.fmpq(b.numerator, b.denominator))) for a, b in self._pow]
        out = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            dr, di = flint.arb(float(d[r].real)), flint.arb(float(d[r].imag))
            F: dict = {}
            for idx, c in entries:
                a, b = q[idx[0]]
                v = flint.arb(flint.fmpq(c.numerator, c.denominator)) * (dr * a + di * b)
                F[idx] = F.get(idx, flint.arb(0)) + v
            F = _dense(F, self._shape)
            for ax, size in enumerate(self._shape):
                if size > 1:
                    F = _transform_axis(F, self._shape, ax, _arb_matrix(
                        float(zlo[r, ax]), float(zhi[r, ax]), size - 1))
            out[r] = all(x > 0 for x in F)
        return out

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """The modulus cut-off's inequality at ``W`` in arb balls."""
        import flint

        entries = self.family.exact_tensor_entries()
        shape = self.family.tensor.shape
        n = self.family.degree
        ok = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            lo_b, hi_b = arb_power_ranges(entries, shape, n, zlo[r], zhi[r])
            if not (lo_b[n] > 0 or hi_b[n] < 0):
                continue
            lead = lo_b[n] if lo_b[n] > 0 else -hi_b[n]
            amax = [max(abs(lo_b[j]).upper(), abs(hi_b[j]).upper(), key=float)
                    for j in range(n)]
            m = sum(1 for a in amax if a != 0)
            Wb = flint.arb(float(W[r]))
            ok[r] = all(m * amax[j] * Wb ** j < lead * Wb ** n for j in range(n)
                        if amax[j] != 0)
        return ok

    def member_ok(self, vlo, vhi, rigorous: bool = False) -> np.ndarray:
        """The centre member's roots lie in the open sector (exact Routh test of ``g``).

        With ``v = -j u`` (the rotation taking the sector to the left half-plane),
        ``p(v s) = A(s) + j B(s)`` with real ``A``, ``B`` and ``g = A^2 + B^2``: exact
        rationals (``flint.fmpq``), the same test for floats and balls.
        """
        return sector_member_ok(self.family, self.ur, self.ui, vlo, vhi)


def _fmpq(x):
    import flint

    return flint.fmpq(x.numerator, x.denominator)


def centre_coefficients(family: ParametricFamily, vlo, vhi) -> list:
    """Exact (``flint.fmpq``) ascending coefficients of each box's centre member."""
    import flint

    entries = [(idx, _fmpq(c)) for idx, c in family.exact_tensor_entries()]
    n = family.degree
    out = []
    for r in range(vlo.shape[0]):
        zc = [flint.fmpq(*Fraction(float(x)).as_integer_ratio())
              for x in 0.5 * (vlo[r] + vhi[r])]
        out.append(exact_member(entries, zc, n, flint.fmpq(0)))
    return out


def sector_member_ok(family, ur, ui, vlo, vhi) -> np.ndarray:
    """Per box: the centre member's roots lie in the open sector of the ray ``(ur, ui)``."""
    import flint

    n = family.degree
    rot = [(_fmpq(a), _fmpq(b)) for a, b in _upow(ui, -ur, n)]
    out = np.zeros(vlo.shape[0], dtype=bool)
    for r, c in enumerate(centre_coefficients(family, vlo, vhi)):
        A = flint.fmpq_poly([c[i] * rot[i][0] for i in range(n + 1)])
        B = flint.fmpq_poly([c[i] * rot[i][1] for i in range(n + 1)])
        g = A * A + B * B
        out[r] = g.degree() == 2 * n and exact_routh(g.coeffs()[::-1])
    return out


@dataclass(frozen=True, eq=False)
class GammaRegion:
    """Gains whose every member has its roots in Gamma (certified) and the sampled region.

    Attributes
    ----------
    family : ParametricFamily
    window : ((k1_lo, k1_hi), (k2_lo, k2_hi))
    damping, decay : float or None
        The claim: every root has damping >= ``damping`` and ``Re s < -decay``.
    parts : dict
        ``"damping"`` / ``"decay"`` -> :class:`CertifiedRegion` of each constraint.
    sampled_geometry : shapely geometry
        Intersection of the sampled members' D-partition Gamma regions (evidence).
    """

    family: ParametricFamily
    window: tuple
    damping: float | None
    decay: float | None
    parts: dict
    sampled_geometry: Any
    n_members: int
    timings: dict

    @property
    def geometry(self):
        """The certified Gamma region: the intersection of the parts' unions."""
        g = shapely.box(self.window[0][0], self.window[1][0], self.window[0][1],
                        self.window[1][1])
        for p in self.parts.values():
            g = shapely.intersection(g, p.geometry)
        return g

    @property
    def area(self) -> float:
        """Certified area."""
        return float(self.geometry.area)

    @property
    def sampled_area(self) -> float:
        """Sampled area."""
        return float(self.sampled_geometry.area)

    @property
    def coverage(self) -> float:
        """Certified area inside the sampled region over the sampled area."""
        a = self.sampled_area
        return float(shapely.intersection(self.geometry, self.sampled_geometry).area) / a \
            if a > 0 else float("nan")

    def contains(self, k1, k2) -> np.ndarray:
        """True where ``(k1, k2)`` is certified by every part."""
        out = np.ones(np.broadcast(np.asarray(k1), np.asarray(k2)).shape, dtype=bool)
        for p in self.parts.values():
            out &= p.contains(k1, k2)
        return out

    def verify(self, *, rigorous: bool = False) -> VerificationReport:
        """Re-check every part against the claim (family, damping, decay), then its cells."""
        checks = []
        want = self.family.to_dict()
        if self.damping is not None:
            p = self.parts.get("damping")
            o = None if p is None else p.oracle
            good = isinstance(o, SectorOracle) and _sector_claims(o, self.damping) \
                and _same_family(o.family, want)
            checks.append(_flag(f"damping part proves zeta >= {self.damping:g} for this family",
                                bool(good)))
            if good:
                checks.append(_cells_rechecked(p, "damping", rigorous))
        if self.decay is not None:
            p = self.parts.get("decay")
            good = p is not None and _same_family(
                p.oracle.family, shifted_family(self.family, self.decay).to_dict()) \
                and type(p.oracle) is BernsteinOracle
            checks.append(_flag(f"decay part is the family shifted by {self.decay:g}",
                                bool(good)))
            if good:
                checks.append(_cells_rechecked(p, "decay", rigorous))
        if not checks:
            return VerificationReport.failure("no Gamma constraint to check", rigorous=rigorous)
        return VerificationReport.from_checks(tuple(checks), rigorous=rigorous)

    def summary(self) -> str:
        """A short account."""
        what = " and ".join(x for x in (
            f"damping >= {self.damping:g}" if self.damping is not None else "",
            f"decay >= {self.decay:g}" if self.decay is not None else "") if x)
        return (f"Gamma region ({what}) of {self.family.name!r}: certified area "
                f"{self.area:.4g}, sampled {self.sampled_area:.4g} ({self.n_members} "
                f"members), certified share of the sampled region {100 * self.coverage:.2f} %")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"family": self.family.name, "window": [list(w) for w in self.window],
                "damping": self.damping, "decay": self.decay, "area": self.area,
                "sampled_area": self.sampled_area, "coverage": self.coverage,
                "parts": {k: v.to_dict() for k, v in self.parts.items()},
                "timings": dict(self.timings)}

    def plot(self, ax=None):
        """Sampled (blue) and certified (green) Gamma regions; the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        for geom, colour, label in ((self.sampled_geometry, "tab:blue", "sampled (evidence)"),
                                    (self.geometry, "tab:green", "certified (proof)")):
            for i, g in enumerate(shapely.get_parts(geom)):
                if hasattr(g, "exterior"):
                    x, y = g.exterior.xy
                    ax.fill(x, y, color=colour, alpha=0.4, lw=0,
                            label=label if i == 0 else None)
        ax.legend(loc="best")
        return ax


def _sector_claims(o, zeta) -> bool:
    """The oracle's exact ray direction is on the unit circle with damping >= ``zeta``."""
    return bool(o.ur * o.ur + o.ui * o.ui == 1 and o.ui > 0
                and -o.ur >= Fraction(float(zeta)) and o.zeta == float(-o.ur)
                and o._pow == _upow(o.ur, o.ui, o.family.degree))


def _same_family(fam, data) -> bool:
    d = fam.to_dict()
    return d.get("p0") == data.get("p0") and d.get("p1") == data.get("p1") \
        and d.get("p2") == data.get("p2") and d.get("params") == data.get("params")


def _cells_rechecked(part, name: str, rigorous: bool) -> Check:
    """Every cell of a part re-checked from its certificate (and at least one cell)."""
    ok = part.verify_all(rigorous=rigorous)
    return _flag(f"{name} cells re-checked: {int(ok.sum())} of {ok.size}",
                 bool(ok.size and ok.all()))


def _flag(name: str, ok: bool) -> Check:
    return Check(name, 0.0 if ok else 1.0, 0.0, bool(ok))


def gamma_region(family: ParametricFamily, bounds, *, damping: float | None = None,
                 decay: float | None = None, n_samples: int = 3,
                 budget: RefinementBudget | None = None,
                 settings: EngineSettings | None = None) -> GammaRegion:
    """Certified gains whose every member has damping >= ``damping`` and decay >= ``decay``.

    Each constraint is one certified region (the damping sector by
    :class:`SectorOracle`, the decay by the shifted family); the certified Gamma region is
    their intersection. The sampled region intersects the D-partition Gamma regions of
    ``n_samples**m`` grid members (evidence, an outer estimate); the quadtrees start on it.
    """
    from robustyaw.region.robust import _member_polys, sample_members

    _check_plain(family)
    if family.n_gains != 2:
        raise RegionError(f"`gamma_region` needs a family with two gain terms, got "
                          f"{family.n_gains}")
    if damping is None and decay is None:
        raise RegionError("`gamma_region` needs `damping` and/or `decay`")
    (b1, b2) = bounds
    t0 = time.perf_counter()
    q = sample_members(family, n_samples)
    p0s, p1s, p2s = _member_polys(family, q)
    geom = shapely.box(b1[0], b2[0], b1[1], b2[1])
    for k in range(q.shape[0]):
        reg = stability_region(p0s[k], p1s[k], p2s[k], (b1, b2), damping=damping,
                               decay=0.0 if decay is None else decay)
        geom = shapely.intersection(geom, reg.geometry)
        if geom.is_empty:
            break
    t1 = time.perf_counter()
    parts = {}
    if damping is not None:
        parts["damping"] = certified_region(SectorOracle(family, damping), (b1, b2),
                                            sampled=geom, budget=budget, settings=settings)
    if decay is not None:
        sf = shifted_family(family, decay)
        parts["decay"] = certified_region(BernsteinOracle(sf), (b1, b2), sampled=geom,
                                          budget=budget, settings=settings)
    return GammaRegion(family, ((float(b1[0]), float(b1[1])), (float(b2[0]), float(b2[1]))),
                       None if damping is None else float(damping),
                       None if decay is None else float(decay), parts, geom,
                       int(q.shape[0]), {"sampled_s": t1 - t0,
                                         "certified_s": time.perf_counter() - t1})


# ---------------------------------------------------------------- design hooks
@dataclass(frozen=True, eq=False)
class CertifiedBound:
    """A certified lower bound (worst damping or decay) of a family at fixed gains.

    ``value`` is proven for every member: the damping of every root is at least
    ``value`` (``kind="damping"``), or every root has ``Re s < -value``
    (``kind="decay"``). ``upper`` is the smallest value tried that could not be certified
    (nan when none failed). ``oracle`` and ``certificate`` re-check it.
    """

    kind: str
    value: float
    upper: float
    gains: np.ndarray
    oracle: Any
    certificate: Any
    steps: int

    def verify(self, family: ParametricFamily, gains, *, rigorous: bool = True) -> bool:
        """Re-check against the claim: this family and these gains, then the proof."""
        g = np.zeros(2)
        g[:family.n_gains] = np.asarray(gains, float).reshape(-1)[:family.n_gains]
        cell = np.array([g[0], g[0], g[1], g[1]])
        if self.certificate is None or not np.array_equal(self.certificate.cells,
                                                          cell[None]):
            return False
        o = self.oracle
        if self.kind == "damping":
            good = isinstance(o, SectorOracle) and _sector_claims(o, self.value) and \
                _same_family(o.family, family.to_dict())
        else:
            good = type(o) is BernsteinOracle and _same_family(
                o.family, shifted_family(family, self.value).to_dict())
        return bool(good and verify_cells(o, self.certificate, rigorous=rigorous).all())

    def summary(self) -> str:
        """One line."""
        what = "worst damping" if self.kind == "damping" else "worst decay rate"
        return (f"certified {what} >= {self.value:.4g} at gains {self.gains.tolist()} "
                f"({self.steps} bisection steps; {self.upper:.4g} not certified)")


def _bisect(family, gains, kind, lo, hi, tol, max_steps, settings):
    from robustyaw.region.robust import gains_vector

    g = gains_vector(family, gains)
    cell = np.array([[g[0], g[0], g[1], g[1]]])

    def attempt(v):
        o = SectorOracle(family, v) if kind == "damping" else \
            BernsteinOracle(shifted_family(family, v))
        ok, cert = certify_cells(o, cell, settings=settings)
        if ok[0] and verify_cells(o, cert, rigorous=False)[0]:
            return o, cert
        return None

    first = attempt(lo)
    if first is None:
        return CertifiedBound(kind, float("nan"), lo, g, None, None, 1)
    value, (o, cert), upper, steps = bisect_proofs(attempt, lo, first, hi, tol, max_steps)
    return CertifiedBound(kind, value, upper, g, o, cert, steps + 1)


def bisect_proofs(attempt, lo: float, first, hi: float, tol: float, max_steps: int):
    """Bisection of proofs between a proven ``lo`` (its proof ``first``) and ``hi``.

    ``attempt(v)`` returns a proof that ``v`` holds, or None. Returns the largest proven
    value, its proof, the smallest value found not proven (NaN if none) and the number
    of attempts after the first; at most ``max_steps`` attempts (work, not time).
    """
    best, a, b, upper, steps = (lo, first), lo, hi, float("nan"), 0
    while b - a > tol and steps < max_steps:
        m = 0.5 * (a + b)
        steps += 1
        r = attempt(m)
        if r is None:
            b = upper = m
        else:
            a, best = m, (m, r)
    return float(best[0]), best[1], float(upper), steps


def certified_damping(family: ParametricFamily, gains, *, tol: float = 0.005,
                      max_steps: int = 12, settings: EngineSettings | None = None
                      ) -> CertifiedBound:
    """Largest ``zeta`` (to ``tol``, bisection budgeted in steps) such that every member
    at ``gains`` has every root's damping ``>= zeta``, certified; nan if even
    ``zeta = 0.001`` is not."""
    _check_plain(family)
    return _bisect(family, gains, "damping", 0.001, 0.999, tol, max_steps, settings)


def certified_decay(family: ParametricFamily, gains, *, upper: float = 100.0,
                    tol: float = 0.01, max_steps: int = 16,
                    settings: EngineSettings | None = None) -> CertifiedBound:
    """Largest ``sigma`` (to ``tol`` relative to ``upper``) such that every member at
    ``gains`` has every root in ``Re s < -sigma``, certified; nan if ``sigma = 0`` fails."""
    _check_plain(family)
    upper = finite_float(upper, "upper", RegionError)
    return _bisect(family, gains, "decay", 0.0, upper, tol * upper, max_steps, settings)

"""Robust stability of any parametric family: one member set, or a gain region.

- :func:`robust_stability`: is every member of a family (gains fixed) Hurwitz? A
  :class:`~robustyaw.analyses.results.RobustnessResult` with
  ``CERTIFIED_STABLE`` (a proof from the certified engine, re-verified before it
  is returned), ``UNSTABLE_MEMBER`` (a witness found by sampling) or
  ``NOT_CERTIFIED``.
- :func:`robust_region`: the gains ``(k1, k2)`` in a window that keep every member
  stable, as the pair ``.sampled`` (intersection of the D-partition regions of
  sampled members: an outer estimate, evidence) and ``.certified`` (proof).

Both run through the same engine (:mod:`robustyaw.region.engine`) and the generic
Bernstein oracle unless an oracle is given (the yaw family has a faster exact one).

Examples
--------
A third-order loop ``s^3 + a2 s^2 + a1 s + a0`` whose coefficients depend on one
parameter polynomially (``a1 = 2 + q**2``): with ``q in [0.5, 1]`` and ``a2 = 3``,
``a0 = 4`` every member satisfies ``a2 a1 > a0``.

>>> from robustyaw.family.parametric import ParametricFamily
>>> fam = ParametricFamily(["1", "3", "2 + q**2", "4"], params={"q": (0.5, 1.0)})
>>> robust_stability(fam).verdict.name
'CERTIFIED_STABLE'
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from robustyaw.analyses.dpartition import stability_region
from robustyaw.analyses.polynomials import hurwitz_stable, roots
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.errors import ModelError, RegionError
from robustyaw.family.delay import DelayFamily
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.certified import (
    MAX_GAIN,
    CertifiedRegion,
    RefinementBudget,
    certified_region,
)
from robustyaw.region.engine import EngineSettings, certify_cells, verify_cells
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.validation import interval

__all__ = ["robust_stability", "robust_region", "RobustRegion", "sample_members",
           "gains_vector", "THEOREM"]

THEOREM = "zero exclusion (branch and bound over the parameter box)"

#: Most grid members sampled by :func:`robust_stability` before the proof (3 per
#: parameter while ``3**m`` stays below it, then the ``2**m`` vertices, then the centre
#: only), besides the random ones.
MAX_GRID = 20_000


def _oracle(family, oracle):
    if oracle is None:
        if isinstance(family, DelayFamily):
            from robustyaw.region.delay_oracle import DelayOracle
            from robustyaw.region.yaw_delay_oracle import YawDelayOracle

            try:       # the delayed yaw loop from zero delay: its own tight oracle
                return YawDelayOracle(family)
            except RegionError:
                return DelayOracle(family)
        return BernsteinOracle(family)
    if oracle.family is not family:
        raise RegionError("`oracle` was built for another family")
    return oracle


def sample_members(family: ParametricFamily, n: int = 3, n_random: int = 0,
                   seed: int = 0) -> np.ndarray:
    """Parameter points ``(K, m)``: an ``n``-point grid per parameter (vertices
    included) plus ``n_random`` seeded uniform draws."""
    if family.n_params == 0:
        return np.zeros((1, 0))
    axes = [np.unique(np.linspace(lo, hi, n)) for lo, hi in family.box]
    grid = np.array(list(itertools.product(*axes)), dtype=float)
    if n_random:
        rng = np.random.default_rng(seed)
        grid = np.concatenate([grid, family.lower + rng.random((n_random, family.n_params))
                               * (family.upper - family.lower)])
    return grid


def gains_vector(family, gains) -> np.ndarray:
    """``gains`` checked against the family's gain terms, as ``(k1, k2)`` (zeros for the
    terms it does not have)."""
    if family.n_gains == 0:
        if gains not in (None, (), []):
            raise ModelError("this family has no gain terms; `gains` must be omitted")
        return np.zeros(2)
    if gains is None:
        raise ModelError(f"`gains` must give {', '.join(family.gain_names)}")
    g = np.atleast_1d(np.asarray(gains, dtype=float))
    if g.size != family.n_gains or not np.all(np.isfinite(g)):
        raise ModelError(f"`gains` must be {family.n_gains} finite number(s), got {gains!r}")
    out = np.zeros(2)
    out[:g.size] = g
    return out


def _member_roots(c) -> np.ndarray:
    """Roots of one member's polynomial; a vanishing leading coefficient lowers the degree
    (a member on the box edge where the degree drops) instead of dividing by zero."""
    c = np.trim_zeros(np.asarray(c, dtype=float), "f")
    return roots(c) if c.size > 1 else np.zeros(0, dtype=complex)


def robust_stability(family: ParametricFamily, gains=None, *, oracle=None,
                     settings: EngineSettings | None = None, n_random: int = 2000,
                     seed: int = 0) -> RobustnessResult:
    """Zero-exclusion proof that every member (at fixed ``gains``) is Hurwitz.

    The engine subdivides the parameter box as needed (branch and bound), so the
    coefficients may depend polynomially on the parameters (not only
    multilinearly). Before ``CERTIFIED_STABLE`` is returned the certificate is
    re-checked by :func:`~robustyaw.region.engine.verify_cells` in ball arithmetic.
    Members are sampled first (a grid of the box, at most :data:`MAX_GRID` points, and
    ``n_random`` seeded ones): a member that is not Hurwitz, confirmed by the Routh test
    in exact rationals, gives ``UNSTABLE_MEMBER`` with it as the ``witness`` and no
    proof is attempted (none can exist). ``NOT_CERTIFIED`` means every sampled member
    is stable but the proof did not close.
    """
    if not isinstance(family, ParametricFamily):
        raise RegionError(f"`family` must be a ParametricFamily, got {type(family).__name__}")
    g = gains_vector(family, gains)
    if isinstance(family, DelayFamily):   # quasi-polynomial members: their own sampling
        from robustyaw.region.delay import delay_robust_stability

        return delay_robust_stability(family, g, _oracle(family, oracle), settings=settings,
                                      n_random=min(n_random, 500), seed=seed)
    t0 = time.perf_counter()
    names = list(family.names)
    # members first (cheap): one that is not Hurwitz, confirmed in exact rationals, is
    # the answer, and no proof can exist
    n_grid = next((n for n in (3, 2) if n ** family.n_params <= MAX_GRID), 1)
    q = sample_members(family, n_grid, n_random, seed) if n_grid > 1 else np.concatenate(
        [family.centre()[None], sample_members(family, 1, n_random, seed)[1:]])
    gg = np.broadcast_to(g[:family.n_gains], (q.shape[0], family.n_gains)) \
        if family.n_gains else None
    coeffs = family.coefficients(q, gg)
    stable = hurwitz_stable(coeffs)
    bad = next((int(k) for k in np.flatnonzero(~stable)
                if not _exactly_hurwitz(family, q[k], g)), None)
    details: dict[str, Any] = {"n_members_sampled": int(q.shape[0])}
    if bad is not None:
        witness = dict(zip(names, q[bad].tolist(), strict=True))
        witness.update(dict(zip(family.gain_names, g.tolist(), strict=False)))
        details["reason"] = ("an unstable member was found by sampling (not Hurwitz in "
                             "exact rational arithmetic)")
        details["time_s"] = time.perf_counter() - t0
        return RobustnessResult(THEOREM, {"degree invariance": True,
                                          "stable member": bool(stable.any()),
                                          "zero exclusion": False},
                                Verdict.UNSTABLE_MEMBER,
                                worst_member=dict(zip(names, q[bad].tolist(), strict=True)),
                                worst_roots=_member_roots(coeffs[bad]), witness=witness,
                                details=details)
    orc = _oracle(family, oracle)
    cell = np.array([[g[0], g[0], g[1], g[1]]])
    ok, cert = certify_cells(orc, cell, settings=settings)
    verified = bool(ok[0]) and bool(verify_cells(orc, cert, rigorous=True)[0])
    centre = dict(zip(names, family.centre().tolist(), strict=True))
    details.update({"oracle": orc.name, "n_boxes": cert.n_boxes,
                    "time_s": time.perf_counter() - t0})
    if verified:
        details["frequency_cutoff"] = float(cert.cutoff[0])
        details["min_normalised_margin"] = cert.min_margin
        details["verification"] = "re-checked in ball arithmetic (python-flint)"
        c = family.coefficients(family.centre()[None], g[None, :family.n_gains]
                                if family.n_gains else None)[0]
        return RobustnessResult(THEOREM, {"degree invariance": True, "stable member": True,
                                          "zero exclusion": True},
                                Verdict.CERTIFIED_STABLE, worst_member=centre,
                                worst_roots=_member_roots(c), details=details)
    worst = int(np.argmin(stable))
    tried = int(cert.stats.get("boxes_evaluated", 0))
    details["boxes_evaluated"] = tried
    if ok[0]:
        details["reason"] = "the rigorous re-check did not confirm the proof"
    elif tried == 0:
        details["reason"] = ("no box was evaluated: the parameter box failed the engine's "
                             "pre-checks (a leading coefficient that keeps its sign, a "
                             "Hurwitz centre member)")
    else:
        details["reason"] = (f"zero exclusion was not proven within the engine's box budget "
                             f"({tried} boxes evaluated)")
    return RobustnessResult(THEOREM, {"degree invariance": True, "stable member": True,
                                      "zero exclusion": False}, Verdict.NOT_CERTIFIED,
                            worst_member=dict(zip(names, q[worst].tolist(), strict=True)),
                            worst_roots=_member_roots(coeffs[worst]), details=details)


def _exactly_hurwitz(family, q, g) -> bool:
    """Routh test of the member ``q`` (gains ``g``) in exact rationals."""
    from fractions import Fraction

    from robustyaw.region.exact import exact_routh

    vals = {n: Fraction(float(v)) for n, v in zip(family.names, q, strict=True)}
    coeffs = []
    for i in range(family.degree + 1):
        c = Fraction(0)
        for x, k in zip(family.polynomials(), (1.0, g[0], g[1]), strict=False):
            p = x[i]
            term = sum((Fraction(cc) * _prod(vals, p.names, e) for e, cc in p.terms.items()),
                       Fraction(0))
            c += Fraction(float(k)) * term
        coeffs.append(c)
    return exact_routh(coeffs)


def _prod(vals, names, e):
    out = 1
    for n, k in zip(names, e, strict=True):
        if k:
            out = out * vals[n] ** k
    return out


@dataclass(frozen=True, eq=False)
class RobustRegion:
    """Sampled (outer estimate, evidence) and certified (proof) gain regions.

    Attributes
    ----------
    family : ParametricFamily
    window : ((k1_lo, k1_hi), (k2_lo, k2_hi))
    sampled_geometry : shapely geometry
        Intersection of the D-partition regions of ``n_members`` sampled members.
    certified : CertifiedRegion
    timings : dict
    """

    family: ParametricFamily
    window: tuple
    sampled_geometry: Any
    certified: CertifiedRegion
    n_members: int
    timings: dict

    @property
    def sampled_area(self) -> float:
        """Area of the sampled region."""
        return float(self.sampled_geometry.area)

    @property
    def conservatism(self) -> float:
        """Certified area over sampled area."""
        a = self.sampled_area
        return self.certified.area / a if a > 0 else float("nan")

    def summary(self) -> str:
        """A short account."""
        return (f"{self.family.summary()}\n  sampled (evidence, {self.n_members} members): "
                f"area {self.sampled_area:.4g}\n  {self.certified.summary()}\n"
                f"  certified / sampled: {100 * self.conservatism:.2f} %")

    def plot(self, ax=None):
        """Sampled and certified regions; the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        for i, g in enumerate(shapely.get_parts(self.sampled_geometry)):
            if hasattr(g, "exterior"):
                x, y = g.exterior.xy
                ax.fill(x, y, color="tab:blue", alpha=0.25, lw=0,
                        label="sampled (evidence)" if i == 0 else None)
        self.certified.plot(ax)
        ax.legend(loc="best")
        return ax

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {"family": self.family.to_dict(), "window": [list(w) for w in self.window],
                "sampled_area": self.sampled_area, "n_members": self.n_members,
                "certified": self.certified.to_dict(), "conservatism": self.conservatism,
                "timings": dict(self.timings)}


def robust_region(family: ParametricFamily, bounds, *, oracle=None, n_samples: int = 3,
                  n_freq: int = 400, budget: RefinementBudget | None = None,
                  settings: EngineSettings | None = None,
                  progress: Callable[[dict], None] | None = None) -> RobustRegion:
    """The robust region of the gains ``(k1, k2)`` over ``bounds``.

    Parameters
    ----------
    family : ParametricFamily
        With two gain terms.
    bounds : ((k1_lo, k1_hi), (k2_lo, k2_hi))
        The gain window.
    oracle : optional
        Bounds for the engine (default: generic Bernstein bounds).
    n_samples : int
        Grid points per parameter for the sampled region (vertices included).
    budget, settings : refinement target/limits and engine limits.
    """
    if not isinstance(family, ParametricFamily):
        raise RegionError(f"`family` must be a ParametricFamily, got {type(family).__name__}")
    if family.n_gains != 2:
        raise RegionError(f"`robust_region` needs a family with two gain terms, got "
                          f"{family.n_gains} (use robust_stability for fixed gains)")
    try:
        b1 = interval(bounds[0], "bounds[0]", RegionError, allow_degenerate=False)
        b2 = interval(bounds[1], "bounds[1]", RegionError, allow_degenerate=False)
    except (TypeError, IndexError):
        raise RegionError(f"`bounds` must be ((k1_lo, k1_hi), (k2_lo, k2_hi)), got "
                          f"{bounds!r}") from None
    big = max(abs(x) for x in (*b1, *b2))
    if big > MAX_GAIN:
        raise RegionError(f"`bounds` reach |k| = {big:.3g}; the engine resolves gain windows "
                          f"within |k| <= {MAX_GAIN:g} (float coefficients overflow beyond)")
    orc = _oracle(family, oracle)
    t0 = time.perf_counter()
    if isinstance(family, DelayFamily):
        from robustyaw.region.delay import delay_sampled_region

        if any(lo > 0 for lo, _ in family.delay_box) and oracle is None:
            from robustyaw.region.delay_oracle import DelayOracle

            orc = DelayOracle(family, anchors=True)
        q = sample_members(family, min(n_samples, 2))
        from robustyaw.region.yaw_delay_oracle import YawDelayOracle

        if isinstance(orc, YawDelayOracle):     # the delayed yaw loop's D-partition
            from robustyaw.region.yaw_delay_region import delayed_members, delayed_sampled_region

            q = delayed_members(family)
            geom = delayed_sampled_region(family, (b1, b2))
        else:
            geom = delay_sampled_region(family, b1, b2, n_samples=min(n_samples, 2))
    else:
        q = sample_members(family, n_samples)
        p0s, p1s, p2s = _member_polys(family, q)
        geom = shapely.box(b1[0], b2[0], b1[1], b2[1])
        for k in range(q.shape[0]):
            reg = stability_region(p0s[k], p1s[k], p2s[k], (b1, b2), n_freq=n_freq)
            geom = shapely.intersection(geom, reg.geometry)
            if geom.is_empty:
                break
    t1 = time.perf_counter()
    cert = certified_region(orc, (b1, b2), sampled=geom, budget=budget, settings=settings,
                            progress=progress)
    t2 = time.perf_counter()
    return RobustRegion(family, (b1, b2), geom, cert, int(q.shape[0]),
                        {"sampled_s": t1 - t0, "certified_s": t2 - t1})


def _member_polys(family, q):
    """``p0, p1, p2`` coefficient arrays (highest first) of members ``q``."""
    K = q.shape[0]
    base = family.coefficients(q, np.zeros((K, 2)))
    e1 = family.coefficients(q, np.tile([1.0, 0.0], (K, 1))) - base
    e2 = family.coefficients(q, np.tile([0.0, 1.0], (K, 1))) - base
    return base, e1, e2

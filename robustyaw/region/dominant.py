"""Certified dominant-mode damping of one gain pair: the slow modes are damped.

The design's damping floor is about the *dominant* (yaw) modes: the actuator's own fast
pair keeps the actuator's damping whatever the gains (on the paper's box the steering
machine's pair is damped below 0.1 at its ``zeta = 0.1`` corner for every gain pair), so
a floor on every root is not what the requirement asks. The certified statement here is

    every root ``s`` of every member has damping ``-Re s / |s| > zeta_min``
    or lies left of the separation, ``Re s < -sigma``:

the roots lie in ``R = S ∪ H``, the open damping sector ``S`` and the half-plane
``H = {Re s < -sigma}``. Every mode slower than ``sigma`` (the yaw modes) has damping at
least ``zeta_min``; the dominant (rightmost) root has it whenever it is slower than
``sigma``, else every root decays faster than ``sigma``.

The proof is the zero exclusion of :mod:`robustyaw.region.gamma` on the boundary of
``R`` (its upper half; the lower half is the mirror image, real coefficients): the
sector's ray from ``0`` to the point ``P`` where it meets ``Re s = -sigma``
(:class:`SegmentSectorOracle`, the ray ``s = w u`` for ``w`` in ``[0, sigma / zeta]``)
and the line ``Re s = -sigma`` (:class:`LineOracle`: the whole line, the imaginary axis of
the shifted family ``p(s - sigma)``, a stronger statement than its part above ``P``),
with the centre member's roots proven in ``R`` by rigorous root isolation (python-flint's
``fmpq_poly.complex_roots`` of the exact rational polynomial, ball comparisons). Roots move
continuously over the connected box, cannot come from infinity (the leading coefficient
keeps its sign) and cannot cross the boundary, so every member's roots stay in ``R``.

The separation ``sigma`` is chosen from sampled members' roots (the geometric mean of the
gap between the slowest dominant group and the fastest next root); the choice is
evidence, the claim with the chosen ``sigma`` is certified and stated with it.

References
----------
J. Ackermann, *Robust Control: The Parameter Space Approach*, Springer 2002, ch. 3
(Gamma-stability: the region as a union of a damping sector and a half-plane).
B. R. Barmish, *New Tools for Robustness of Linear Systems*, 1994, ch. 14 (zero
exclusion for general regions).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from robustyaw.errors import RegionError
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.engine import EngineSettings, certify_cells, verify_cells
from robustyaw.region.gamma import (
    SectorOracle,
    _check_plain,
    _same_family,
    _sector_claims,
    bisect_proofs,
    centre_coefficients,
    sector_point,
    shifted_family,
)
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.validation import finite_float

__all__ = ["SegmentSectorOracle", "LineOracle", "union_member_ok", "dominant_separation",
           "DominantDamping", "certified_dominant_damping"]


def _fq(x: Fraction):
    import flint

    return flint.fmpq(x.numerator, x.denominator)


def union_member_ok(family, ur, ui, sigma: Fraction, vlo, vhi) -> np.ndarray:
    """Per box: every root of the centre member lies in the open sector of ``(ur, ui)`` or
    in ``Re s < -sigma``, proven by isolating balls of the exact polynomial's roots."""
    import flint

    s = flint.arb(_fq(sigma))
    a2, b2 = flint.arb(_fq(ur * ur)), flint.arb(_fq(ui * ui))
    out = np.zeros(vlo.shape[0], dtype=bool)
    for r, c in enumerate(centre_coefficients(family, vlo, vhi)):
        P = flint.fmpq_poly(c)
        if P.degree() != family.degree or P.degree() < 1:
            continue
        out[r] = all(z.real < -s or (z.real < 0 and b2 * z.real * z.real > a2 * z.imag
                                     * z.imag) for z, _ in P.complex_roots())
    return out


def _exact_sigma(sigma) -> Fraction:
    v = finite_float(sigma, "separation", RegionError)
    if not v > 0:
        raise RegionError(f"`separation` must be > 0 (a decay rate, 1/s), got {sigma!r}")
    return Fraction(v)


class SegmentSectorOracle(SectorOracle):
    """The damping sector's ray from ``0`` to ``Re s = -sigma`` (``w`` in ``[0, sigma /
    zeta]``); the centre member's roots in the sector or left of ``-sigma``."""

    name = "sector-segment-bernstein"

    def __init__(self, family: ParametricFamily, damping: float, separation: float):
        super().__init__(family, damping)
        self.sigma = _exact_sigma(separation)
        self.length = self.sigma / (-self.ur)        # |P|: the ray meets Re s = -sigma

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """The segment's length (the proof covers ``[0, W]`` with ``W >= |P|``)."""
        return np.full(zlo.shape[0], float(self.length))

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """``W >= |P|`` in exact rationals."""
        return np.array([Fraction(float(w)) >= self.length for w in W], dtype=bool)

    def member_ok(self, vlo, vhi, rigorous: bool = False) -> np.ndarray:
        """The centre member's roots lie in the union region (root isolation)."""
        return union_member_ok(self.family, self.ur, self.ui, self.sigma, vlo, vhi)


class LineOracle(BernsteinOracle):
    """No member has a root on ``Re s = -sigma``: the imaginary axis of the shifted family.

    The shifted family is not Hurwitz (the slow roots lie right of ``-sigma``), so the
    engine's Hurwitz centre test is replaced by this oracle's member test: the centre
    member has no root on the line (root isolation). The claim is pure exclusion.
    """

    name = "line-bernstein"
    hurwitz_centre = False

    def __init__(self, family: ParametricFamily, separation: float):
        _check_plain(family)
        self.base = family
        self.sigma = _exact_sigma(separation)
        super().__init__(shifted_family(family, float(self.sigma)))

    def member_ok(self, vlo, vhi, rigorous: bool = False) -> np.ndarray:
        """The centre member of the shifted family has no root on the imaginary axis."""
        import flint

        out = np.zeros(vlo.shape[0], dtype=bool)
        for r, c in enumerate(centre_coefficients(self.family, vlo, vhi)):
            P = flint.fmpq_poly(c)
            out[r] = P.degree() == self.family.degree and all(
                z.real < 0 or z.real > 0 for z, _ in P.complex_roots())
        return out


def dominant_separation(family: ParametricFamily, gains, n_samples: int = 3) -> float | None:
    """A separation ``sigma`` between the dominant roots and the next ones (sampled).

    For the grid members (``n_samples`` per parameter, corners included) the roots are
    sorted by real part. For a slow group of ``k`` roots (``k = 1`` or ``2``: a real root,
    a complex or two real ones) let ``a`` be the largest ``|Re|`` of the ``k``-th root and
    ``b`` the smallest ``|Re|`` of the next one over the members; the ``k`` with the
    largest ``b / a`` is kept and ``sigma = sqrt(a b)`` when ``b > 2 a``, else None (no
    clear separation: the damping of every root is then the one to certify).
    """
    from robustyaw.region.robust import gains_vector

    axes = [np.linspace(lo, hi, n_samples) for lo, hi in family.box]
    q = np.array(list(itertools.product(*axes))) if axes else np.zeros((1, 0))
    rows = [np.sort(-np.roots(c).real) for c in
            family.coefficients(q, gains_vector(family, gains))]
    if any(r.size < 3 or r[0] <= 0 for r in rows):
        return None
    best, sigma = 2.0, None
    for k in (1, 2):
        a = max(r[k - 1] for r in rows)
        b = min(r[k] for r in rows)
        if b > best * a:
            best, sigma = b / a, float(np.sqrt(a * b))
    return sigma


@dataclass(frozen=True, eq=False)
class DominantDamping:
    """A certified floor on the damping of every mode slower than ``separation``.

    ``value`` is proven for every member at ``gains``: every root has damping ``>=
    value`` or ``Re s < -separation`` (module docstring); nan when even the first value
    tried (``lowest``) was not certified. ``upper`` is the smallest value tried that could
    not be certified (nan when none failed). ``ray`` and ``line`` are the two proofs
    ``(oracle, certificate)``; ``sampled`` is the worst dominant damping over the sampled
    members (evidence, beside the proof).
    """

    value: float
    separation: float
    upper: float
    lowest: float
    gains: np.ndarray
    ray: tuple
    line: tuple
    steps: int
    sampled: float = float("nan")

    @property
    def certified(self) -> bool:
        """A floor was proven (``value`` finite)."""
        return bool(np.isfinite(self.value))

    def meets(self, floor: float) -> bool:
        """The floor ``floor`` is certified (``value >= floor``)."""
        return self.certified and self.value >= float(floor)

    def verify(self, family: ParametricFamily, gains, *, rigorous: bool = True) -> bool:
        """Re-check against the claim (this family, these gains, this floor and separation),
        then both proofs; falsy on any failure."""
        from robustyaw.region.robust import gains_vector

        if not self.certified or self.ray[1] is None or self.line[1] is None:
            return False
        g = np.zeros(2)
        g[:family.n_gains] = gains_vector(family, gains)[:family.n_gains]
        cell = np.array([[g[0], g[0], g[1], g[1]]])
        ro, rc = self.ray
        lo, lc = self.line
        try:
            sigma = _exact_sigma(self.separation)
        except RegionError:
            return False
        good = (type(ro) is SegmentSectorOracle and _sector_claims(ro, self.value)
                and _same_family(ro.family, family.to_dict()) and ro.sigma == sigma
                and ro.length == sigma / (-ro.ur)
                and type(lo) is LineOracle and lo.sigma == sigma
                and _same_family(lo.base, family.to_dict())
                and _same_family(lo.family, shifted_family(family, float(sigma)).to_dict())
                and np.array_equal(rc.cells, cell) and np.array_equal(lc.cells, cell))
        if not good:
            return False
        return bool(verify_cells(ro, rc, rigorous=rigorous).all()
                    and verify_cells(lo, lc, rigorous=rigorous).all())

    def summary(self) -> str:
        """One line."""
        if not self.certified:
            return (f"dominant damping at gains {self.gains.tolist()}: {self.lowest:g} not "
                    f"certified (modes slower than {self.separation:.4g} 1/s); sampled worst "
                    f"{self.sampled:.4g}")
        return (f"certified: every mode slower than {self.separation:.4g} 1/s has damping >= "
                f"{self.value:.4g} at gains {self.gains.tolist()} ({self.steps} proofs; "
                f"{self.upper:.4g} not certified); sampled worst dominant damping "
                f"{self.sampled:.4g} (evidence)")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        def f(x):
            return float(x) if np.isfinite(x) else None
        return {"certified": self.certified, "value": f(self.value),
                "separation_per_s": self.separation, "not_certified_at": f(self.upper),
                "gains": self.gains.tolist(), "proofs": self.steps,
                "sampled_worst_dominant_damping": f(self.sampled),
                "claim": "every root of every member has damping >= value or Re s < "
                         "-separation (certified, re-checked in ball arithmetic)"}


def certified_dominant_damping(family: ParametricFamily, gains, *, separation=None,
                               lowest: float = 0.001, tol: float = 0.005,
                               max_steps: int = 10, sampled: float = float("nan"),
                               settings: EngineSettings | None = None) -> DominantDamping:
    """Largest ``zeta`` (bisection budgeted in proofs) such that every mode slower than
    ``separation`` of every member at ``gains`` has damping ``>= zeta``, certified.

    ``lowest`` is tried first (a requirement check passes ``lowest = floor`` and
    ``max_steps = 0``: one proof decides pass or fail). ``separation`` defaults to
    :func:`dominant_separation`; without a separation a :class:`RegionError` says so.
    """
    from robustyaw.region.robust import gains_vector

    _check_plain(family)
    if family.n_gains != 2:
        raise RegionError(f"`certified_dominant_damping` needs a family with two gain terms, "
                          f"got {family.n_gains}")
    lowest = finite_float(lowest, "lowest", RegionError)
    sector_point(lowest)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 0:
        raise RegionError(f"`max_steps` must be an integer >= 0, got {max_steps!r}")
    g = gains_vector(family, gains)
    if separation is None:
        separation = dominant_separation(family, g)
        if separation is None:
            raise RegionError("no separation between the dominant roots and the others at "
                              f"gains {g.tolist()}; give `separation` (1/s)")
    sigma = float(_exact_sigma(separation))
    cell = np.array([[g[0], g[0], g[1], g[1]]])
    lo_o = LineOracle(family, sigma)
    ok, lc = certify_cells(lo_o, cell, settings=settings)
    line = (lo_o, lc if ok[0] and verify_cells(lo_o, lc)[0] else None)

    def attempt(z):
        o = SegmentSectorOracle(family, z, sigma)
        ok, cert = certify_cells(o, cell, settings=settings)
        return (o, cert) if ok[0] and verify_cells(o, cert)[0] else None

    nan = float("nan")
    first = attempt(lowest) if line[1] is not None else None
    if first is None:
        return DominantDamping(nan, sigma, lowest, lowest, g, (None, None), line, 1,
                               float(sampled))
    value, proof, upper, steps = bisect_proofs(attempt, lowest, first, 0.999, tol, max_steps)
    return DominantDamping(value, sigma, upper, lowest, g, proof, line, steps + 1,
                           float(sampled))

"""Certified delay margin of a gain pair: the largest loop delay proven harmless.

For a loop whose gain terms act through a delay, ``p(s) = p0(s) + exp(-s T) (k1 p1(s) +
k2 p2(s))`` (the yaw loop: the flight computer's latency delays ``Kp + Kd s``), the
certified delay margin of gains ``k`` is the largest ``T_c`` found such that every member
of the parameter box is stable for **every** delay in ``[0, T_c]``: each bisection step
is one certified-engine proof (:mod:`robustyaw.region.delay`) over the box times
``[0, T]``; the budget is a number of steps, never seconds. The sampled delay margin
(``PM / w_c`` at sampled members, :mod:`robustyaw.design.margins`) is an upper estimate;
the certified one is a proof. For the yaw family the proofs use the delayed yaw oracle
(:class:`~robustyaw.region.yaw_delay_oracle.YawDelayOracle`, exact phase minimum per
box), for any other family the generic delay oracle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.errors import RegionError
from robustyaw.family.delay import DelayFamily
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.engine import EngineSettings, certify_cells, verify_cells
from robustyaw.validation import finite_float

__all__ = ["DelayMargin", "certified_delay_margin", "delayed_gain_family", "margin_oracle"]


def delayed_gain_family(family: ParametricFamily, tmax: float,
                        name: str = "T") -> DelayFamily:
    """``p0 + exp(-s T) (k1 p1 + k2 p2)`` with ``T in [0, tmax]`` (the gain terms delayed)."""
    if isinstance(family, DelayFamily) or not isinstance(family, ParametricFamily):
        raise RegionError(f"`family` must be a delay-free ParametricFamily with gain terms, "
                          f"got {type(family).__name__}")
    if family.n_gains == 0:
        raise RegionError("`family` has no gain terms to delay")
    if name in family.names:
        raise RegionError(f"delay name {name!r} is already a parameter of the family")
    polys = family.polynomials()
    keys = ("p1", "p2")[:family.n_gains]
    term = {"delay": name, **{k: [repr(p) for p in x] for k, x in zip(keys, polys[1:],
                                                                      strict=True)}}
    zero = ["0"] * len(polys[0])
    params = {n: b for n, b in zip(family.names, family.box, strict=True)}
    params[name] = (0.0, float(tmax))
    return DelayFamily([repr(p) for p in polys[0]], *([zero] * family.n_gains),
                       delayed=[term], params=params, gains=family.gain_names,
                       name=f"{family.name} with loop delay")


def margin_oracle(family: ParametricFamily, tmax: float):
    """The oracle of the proofs for ``family`` with its gain terms delayed by ``[0, tmax]``:
    the delayed yaw oracle for the yaw family, the generic delay oracle otherwise."""
    from robustyaw.family.yaw import YAW_GAINS, YAW_PARAMS, YawFamily
    from robustyaw.region.delay_oracle import DelayOracle
    from robustyaw.region.yaw_delay_oracle import YawDelayOracle

    fam = delayed_gain_family(family, tmax)
    yaw = tuple(family.names) == YAW_PARAMS and tuple(family.gain_names) == YAW_GAINS \
        and bool(np.all(family.lower > 0))
    if yaw:
        ref, have = YawFamily(*family.box).to_dict(), family.to_dict()
        yaw = all(have.get(k) == ref.get(k) for k in ("p0", "p1", "p2"))
    return YawDelayOracle(fam) if yaw else DelayOracle(fam)


@dataclass(frozen=True, eq=False)
class DelayMargin:
    """A certified delay margin (see the module docstring).

    Attributes
    ----------
    value : float
        Every member is proven stable for every delay in ``[0, value]`` (s).
    upper : float
        Smallest delay tried that could not be certified (nan if none failed).
    gains : numpy.ndarray
    family : DelayFamily
        The family whose delay interval is ``[0, value]``.
    certificate : CellCertificates
        Its zero-exclusion certificate (re-checkable without the search).
    oracle : DelayOracle
    steps : int
        Engine proofs tried.
    """

    value: float
    upper: float
    gains: np.ndarray
    family: Any
    certificate: Any
    oracle: Any
    steps: int

    def verify(self, family: ParametricFamily, gains, *, rigorous: bool = True) -> bool:
        """Re-check against the claim: ``family`` (delay-free) with its gain terms delayed
        by ``[0, value]``, these ``gains``, then the certificate (ball arithmetic)."""
        if self.certificate is None or not np.isfinite(self.value):
            return False
        try:
            oracle = margin_oracle(family, self.value)
        except (ValueError, TypeError):
            return False
        want = oracle.family.to_dict()
        have = self.family.to_dict() if hasattr(self.family, "to_dict") else None
        g = np.zeros(2)
        g[:family.n_gains] = np.asarray(gains, float).reshape(-1)[:family.n_gains]
        cell = np.array([[g[0], g[0], g[1], g[1]]])
        if have != want or not np.array_equal(self.certificate.cells, cell) \
                or self.certificate.boxes is not None:
            return False
        # the claim's own oracle re-checks the stored boxes (never the stored oracle)
        return bool(verify_cells(oracle, self.certificate, rigorous=rigorous).all())

    def summary(self) -> str:
        """One line."""
        up = f"; {self.upper:.4g} s not certified" if np.isfinite(self.upper) else ""
        return (f"certified delay margin {self.value:.4g} s at gains {self.gains.tolist()} "
                f"({self.steps} engine proofs{up})")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"certified_delay_margin_s": self.value, "not_certified_s": self.upper,
                "gains": self.gains.tolist(), "steps": self.steps,
                "n_boxes": None if self.certificate is None else self.certificate.n_boxes}


def certified_delay_margin(family_or_scenario, gains, *, t_max: float = 1.0,
                           tol: float = 0.002, max_steps: int = 14,
                           settings: EngineSettings | None = None) -> DelayMargin:
    """Certified delay margin of ``gains`` (bisection on ``T`` with the certified engine).

    Parameters
    ----------
    family_or_scenario : ParametricFamily or Scenario
        A delay-free family with gain terms (their terms get the delay), or a scenario
        (its yaw family).
    gains : (k1, k2)
    t_max : float
        Upper end of the bisection (s).
    tol : float
        Bisection stops when the bracket is narrower (s).
    max_steps : int
        Most engine proofs (the budget).
    """
    from robustyaw.family.yaw import YawFamily
    from robustyaw.region.robust import gains_vector

    if isinstance(family_or_scenario, ParametricFamily):
        fam = family_or_scenario
    elif hasattr(family_or_scenario, "tau1") and hasattr(family_or_scenario, "b_range"):
        fam = YawFamily.from_scenario(family_or_scenario)
    else:
        raise RegionError(f"`family_or_scenario` must be a ParametricFamily or a Scenario, "
                          f"got {type(family_or_scenario).__name__}")
    t_max = finite_float(t_max, "t_max", RegionError)
    tol = finite_float(tol, "tol", RegionError)
    if not 0 < t_max <= 100 or not 0 < tol < t_max:
        raise RegionError(f"`t_max` must be in (0, 100] s and `tol` in (0, t_max), got "
                          f"{t_max!r}, {tol!r}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise RegionError(f"`max_steps` must be an integer >= 1, got {max_steps!r}")
    g = gains_vector(fam, gains)
    cell = np.array([[g[0], g[0], g[1], g[1]]])

    def attempt(T):
        o = margin_oracle(fam, T)
        ok, cert = certify_cells(o, cell, settings=settings)
        return (o, cert) if ok[0] and verify_cells(o, cert)[0] else None

    steps = 0
    best = None
    lo, hi, upper = 0.0, t_max, float("nan")
    r = attempt(t_max)
    steps += 1
    if r is not None:
        return DelayMargin(t_max, float("nan"), g, r[0].family, r[1], r[0], steps)
    upper = t_max
    while hi - lo > tol and steps < max_steps:
        m = 0.5 * (lo + hi)
        r = attempt(m)
        steps += 1
        if r is None:
            hi = upper = m
        else:
            lo, best = m, r
    if best is None:
        return DelayMargin(float("nan") if lo == 0 else lo, upper, g, None, None, None, steps)
    return DelayMargin(lo, upper, g, best[0].family, best[1], best[0], steps)

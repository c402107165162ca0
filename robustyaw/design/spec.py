"""Which steering-machine specification makes given gains meet the engine limit.

The engine limit is set by the lightly damped actuators of the box: a steering machine
with ``zeta = 0.1`` overshoots the PD command. :func:`zeta_spec` finds the smallest
lower bound ``zeta_min`` of the damping interval such that the gains keep
``max_t |delta| <= limit`` over the box with ``zeta`` in ``[zeta_min, zeta_hi]`` (the
other intervals unchanged): a k-section search on the worst case over the 8 corners of
the narrowed box, confirmed by a seeded Monte Carlo over it. Sampled evidence.

Gains certified for the scenario's box stay certified for any narrower box (a sub-box
of a certified family), so the specification changes only the engine-limit question.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.model.published import PAPER_GAINS
from robustyaw.sim.delayed import loop_delay_of
from robustyaw.sim.integrate import simulate_extremes
from robustyaw.sim.montecarlo import box_draws

__all__ = ["ZetaSpec", "zeta_spec"]


@dataclass(frozen=True)
class ZetaSpec:
    """The damping specification that makes a gain pair meet the engine limit.

    Attributes
    ----------
    kp, kd : float
    zeta_min : float or None
        Smallest lower bound of zeta that keeps the corners within the limit (``None``
        when no zeta up to ``zeta_search_max`` does).
    zeta_box : (float, float)
        The scenario's zeta interval.
    already_feasible : bool
        The gains meet the limit on the scenario's box as it is.
    corner_peak : float
        Worst corner peak |delta| (rad) with zeta in ``[zeta_min, zeta_hi]``.
    corner_ratio : float
        Worst corner |psi(t1)| / psi(0) on that box.
    mc_peak, mc_ratio : float
        Monte Carlo figures over that box (``n_mc`` runs, corners included).
    probe_zeta, probe_peak : numpy.ndarray
        Worst corner peak against the zeta lower bound (the searched profile).
    """

    kp: float
    kd: float
    zeta_min: float | None
    zeta_box: tuple[float, float]
    already_feasible: bool
    limit: float
    resolution: float
    corner_peak: float
    corner_ratio: float
    mc_peak: float
    mc_ratio: float
    n_mc: int
    seed: int
    probe_zeta: np.ndarray
    probe_peak: np.ndarray

    @property
    def monotone(self) -> bool:
        """The probed worst peak never rises with the zeta lower bound."""
        return bool(np.all(np.diff(self.probe_peak) <= 1e-12))

    def summary(self) -> str:
        """One paragraph."""
        head = f"gains ({self.kp:g}, {self.kd:g}): "
        if self.already_feasible:
            return head + (f"already within the engine limit on zeta in "
                           f"[{self.zeta_box[0]:g}, {self.zeta_box[1]:g}] [sampled evidence]")
        if self.zeta_min is None:
            return head + "no zeta lower bound in the searched range meets the engine limit"
        return head + (
            f"meet |delta| <= {self.limit:.4f} rad if the steering machine's damping is at "
            f"least zeta_min = {self.zeta_min:.4f} (box lower bound {self.zeta_box[0]:g}; "
            f"corners {self.corner_peak:.5f} rad, Monte Carlo {self.n_mc} runs "
            f"{self.mc_peak:.5f} rad; worst |psi(t1)|/psi(0) {self.corner_ratio:.3f}) "
            f"[sampled evidence; profile {'monotone' if self.monotone else 'NOT monotone'}]")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {"kind": "sampled evidence (corners + Monte Carlo of the narrowed box)",
                "kp": self.kp, "kd": self.kd, "zeta_min": self.zeta_min,
                "zeta_box": list(self.zeta_box), "already_feasible": self.already_feasible,
                "limit": self.limit, "resolution": self.resolution,
                "corner_peak_delta": self.corner_peak, "corner_psi_ratio": self.corner_ratio,
                "monte_carlo_peak_delta": self.mc_peak, "monte_carlo_psi_ratio": self.mc_ratio,
                "n_mc": self.n_mc, "seed": self.seed, "profile_monotone": self.monotone,
                "probe_zeta": self.probe_zeta.tolist(), "probe_peak": self.probe_peak.tolist()}


def _corner_peaks(scenario, kp, kd, zlo, zhi, dt):
    """Worst corner peak and ratio for each zeta lower bound in ``zlo``."""
    acts = np.vstack([box_draws(scenario.tau1, scenario.tau2, (z, max(z, zhi)), 8)
                      for z in zlo])
    e = simulate_extremes(kp, kd, acts[:, 0], acts[:, 1], acts[:, 2],
                          vehicle=scenario.vehicle, t0=scenario.simulation_span[0],
                          t_final=scenario.simulation_span[1], dt=dt,
                          loop_delay=loop_delay_of(scenario))
    peak = e.delta_abs_max.reshape(len(zlo), 8).max(axis=1)
    ratio = (np.abs(e.psi_final) / abs(scenario.vehicle.psi0)).reshape(len(zlo), 8).max(axis=1)
    return peak, ratio


def zeta_spec(
    scenario,
    gains: tuple[float, float] = PAPER_GAINS,
    *,
    zeta_search_max: float = 1.0,
    resolution: float = 1e-4,
    n_points: int = 17,
    backoff: float = 1e-5,
    dt: float = 2e-4,
    dt_check: float = 1e-4,
    n_mc: int = 1000,
    seed: int = 0,
) -> ZetaSpec:
    """Smallest zeta lower bound for which ``gains`` keep |delta| within the engine limit.

    k-section (``n_points`` per round, rounds until the bracket is below ``resolution``)
    of the worst corner peak against the zeta lower bound ``z``, on the box with zeta in
    ``[z, max(z, zeta_hi)]``; the constraint is ``peak <= limit - backoff``. The result is
    confirmed by an ``n_mc``-run Monte Carlo of the narrowed box. The search assumes the
    worst peak falls as ``z`` rises; the first round's profile is kept and
    :attr:`ZetaSpec.monotone` says whether it did.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> s = zeta_spec(Scenario.paper(), resolution=5e-3, n_mc=8)
    >>> bool(0.4 < s.zeta_min < 0.45)        # on the burn window: above the box's 0.4
    True
    """
    kp, kd = (float(g) for g in gains)
    limit = scenario.delta_limit
    bound = limit - float(backoff)
    z0, z1 = scenario.zeta
    if not zeta_search_max >= z1:
        raise ModelError(f"`zeta_search_max` must be >= the box's upper zeta {z1}, "
                         f"got {zeta_search_max!r}")
    n = max(3, int(n_points))
    zs = np.linspace(z0, zeta_search_max, n)
    peak, _ = _corner_peaks(scenario, kp, kd, zs, z1, dt)
    probe = (zs.copy(), peak.copy())
    already = bool(peak[0] <= bound)
    zmin = None
    if already:
        zmin = z0
    elif (peak <= bound).any():
        j = int(np.argmax(peak <= bound))
        lo, hi = zs[j - 1], zs[j]            # infeasible, feasible
        while hi - lo > resolution:
            zs = np.linspace(lo, hi, n)
            peak, _ = _corner_peaks(scenario, kp, kd, zs, z1, dt)
            j = int(np.argmax(peak <= bound))
            lo, hi = zs[j - 1], zs[j]
        zmin = float(hi)
    z_box = (zmin if zmin is not None else z0, max(zmin or z0, z1))
    cp, cr = _corner_peaks(scenario, kp, kd, np.array([z_box[0]]), z1, dt_check)
    draws = box_draws(scenario.tau1, scenario.tau2, z_box, int(n_mc), seed)
    e = simulate_extremes(kp, kd, draws[:, 0], draws[:, 1], draws[:, 2],
                          vehicle=scenario.vehicle, t0=scenario.simulation_span[0],
                          t_final=scenario.simulation_span[1], dt=dt_check,
                          loop_delay=loop_delay_of(scenario))
    return ZetaSpec(kp, kd, zmin, (float(z0), float(z1)), already, limit, float(resolution),
                    float(cp[0]), float(cr[0]), float(e.delta_abs_max.max()),
                    float((np.abs(e.psi_final) / abs(scenario.vehicle.psi0)).max()),
                    int(n_mc), int(seed), probe[0], probe[1])

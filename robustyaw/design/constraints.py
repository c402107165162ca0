"""The stated requirements as constraints on candidate gain pairs (design screening).

:class:`Screen` holds the worst-case figures of candidate pairs over the design set
(time domain: peak |delta|, peak |delta'|, |psi(t1)|/|psi(t0)|; frozen time: worst
dominant damping, phase, gain and disk margins over a sample of the family) and
:class:`Constraints` turns the scenario's :class:`~robustyaw.model.requirements.Requirements`
into violations (positive: violated, in the requirement's unit), feasibility, the
fewest requirements to relax when no pair meets them all (and the pair that comes closest
to them), and what each requirement costs in attitude correction. Every figure is sampled
evidence.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np

from robustyaw.design.damping import screening_damping
from robustyaw.design.margins import screening_margins
from robustyaw.design.performance import WorstCase

__all__ = ["Screen", "Constraints", "screen_pairs", "REQUIREMENT_LABELS"]

#: Requirement name -> (label, unit).
REQUIREMENT_LABELS = {
    "deflection": ("peak |delta| <= limit - back-off", "rad"),
    "deflection_rate": ("peak |delta'| <= rate limit", "rad/s"),
    "phase_margin": ("worst phase margin >= minimum", "deg"),
    "gain_margin": ("worst upper gain margin >= minimum", "dB"),
    "disk_margin": ("worst disk margin >= minimum", "-"),
    "damping": ("worst dominant damping >= floor", "-"),
    "attitude": ("|psi(t1)|/|psi(t0)| <= target", "-"),
}


@dataclass(frozen=True, eq=False)
class Screen:
    """Worst-case figures of candidate pairs (arrays of shape (n,))."""

    kp: np.ndarray
    kd: np.ndarray
    peak: np.ndarray
    rate: np.ndarray
    ratio: np.ndarray
    damping: np.ndarray
    pm: np.ndarray
    gm: np.ndarray
    disk: np.ndarray

    def __len__(self) -> int:
        return int(self.kp.size)

    def take(self, idx) -> Screen:
        """The pairs at ``idx``."""
        return Screen(*(getattr(self, f)[idx] for f in _FIELDS))

    def concat(self, other: Screen) -> Screen:
        """Both sets of pairs."""
        return Screen(*(np.concatenate([getattr(self, f), getattr(other, f)]) for f in _FIELDS))


_FIELDS = ("kp", "kd", "peak", "rate", "ratio", "damping", "pm", "gm", "disk")


def screen_pairs(scenario, w: WorstCase, damping=None, *, peak_cap: float | None = None
                 ) -> Screen:
    """Add the frozen-time figures (damping, margins) to the time-domain worst case ``w``.

    With ``peak_cap``, the margins (the costly part) are computed only for pairs whose
    peak |delta| is at most ``peak_cap``; the others get NaN (never feasible).
    """
    n = w.kp.size
    keep = np.ones(n, bool) if peak_cap is None else w.peak <= peak_cap
    damp = np.full(n, np.nan)
    if damping is not None:
        damp = np.asarray(damping, float)
    elif keep.any():
        damp[keep] = screening_damping(scenario, w.kp[keep], w.kd[keep])
    pm, gm, disk = (np.full(n, np.nan) for _ in range(3))
    if keep.any():
        m = screening_margins(scenario, w.kp[keep], w.kd[keep])
        pm[keep], gm[keep], disk[keep] = m["pm"], m["gm_upper"], m["disk_alpha"]
    return Screen(w.kp, w.kd, w.peak, w.rate, w.ratio, damp, pm, gm, disk)


@dataclass(frozen=True)
class Constraints:
    """The requirements in the units of the screen.

    Attributes
    ----------
    bound : float
        Deflection bound, ``limit - backoff`` (rad).
    rate, pm, gm, disk, damping, ratio : float or None
        Rate limit (rad/s), minimum phase margin (deg), minimum gain margin (ratio),
        minimum disk margin, damping floor, attitude target; ``None`` when not stated.
    """

    limit: float
    backoff: float
    rate: float | None
    pm: float | None
    gm: float | None
    disk: float | None
    damping: float | None
    ratio: float | None

    @classmethod
    def of(cls, scenario) -> Constraints:
        """The scenario's requirements."""
        r = scenario.requirements
        lim = scenario.delta_limit
        return cls(lim, r.backoff(scenario.vehicle.delta_limit), r.delta_rate_limit_rad_per_s,
                   r.phase_margin_min_deg, r.gain_margin_min(), r.disk_margin_min,
                   r.damping_min, r.psi_ratio_max)

    @property
    def bound(self) -> float:
        """The deflection the design allows (rad)."""
        return self.limit - self.backoff

    def stated(self) -> list[str]:
        """Names of the requirements that constrain the design."""
        out = ["deflection"]
        for name, v in (("deflection_rate", self.rate), ("phase_margin", self.pm),
                        ("gain_margin", self.gm), ("disk_margin", self.disk),
                        ("damping", self.damping), ("attitude", self.ratio)):
            if v is not None and v > 0:
                out.append(name)
        return out

    def violations(self, s: Screen) -> dict[str, np.ndarray]:
        """Violation of each stated requirement (> 0 violated), in its unit (gain margin in dB)."""
        out = {"deflection": s.peak - self.bound}
        if self.rate is not None:
            out["deflection_rate"] = s.rate - self.rate
        if self.pm:
            out["phase_margin"] = self.pm - s.pm
        if self.gm:
            with np.errstate(divide="ignore"):
                out["gain_margin"] = 20 * np.log10(self.gm) - 20 * np.log10(
                    np.maximum(s.gm, 1e-300))
        if self.disk:
            out["disk_margin"] = self.disk - s.disk
        if self.damping:
            out["damping"] = self.damping - s.damping
        if self.ratio is not None:
            out["attitude"] = s.ratio - self.ratio
        return out

    def scales(self) -> dict[str, float]:
        """The size of each requirement (to compare violations of different units)."""
        return {"deflection": self.bound, "deflection_rate": self.rate or 1.0,
                "phase_margin": self.pm or 1.0,
                "gain_margin": 20 * np.log10(self.gm) if self.gm else 1.0,
                "disk_margin": self.disk or 1.0, "damping": self.damping or 1.0,
                "attitude": self.ratio or 1.0}

    def feasible(self, s: Screen, drop: tuple[str, ...] = ()) -> np.ndarray:
        """Pairs meeting every stated requirement except those in ``drop``."""
        ok = np.ones(len(s), bool)
        for name, v in self.violations(s).items():
            if name not in drop:
                ok &= v <= 0
        return ok

    def least_violating(self, s: Screen) -> int:
        """Index of the pair whose largest relative violation is smallest (ties: ratio)."""
        sc = self.scales()
        rel = np.max([np.maximum(v, 0) / sc[k] for k, v in self.violations(s).items()], axis=0)
        return int(np.lexsort((s.ratio, rel))[0])

    def relaxation(self, s: Screen) -> tuple[tuple[str, ...], int]:
        """The fewest stated requirements to relax for a feasible pair, and that pair.

        Among the smallest sets of requirements whose removal leaves a pair meeting all the
        others, the set and pair with the smallest largest relative violation of the
        relaxed requirements (ties: the better correction ratio). A pair whose figure is
        unknown (NaN, not screened) never meets a requirement on it.

        Returns
        -------
        drop : tuple of str
            The requirements to relax (names of :meth:`stated`, at least one).
        index : int
            The pair, meeting every stated requirement outside ``drop``.
        """
        viol, sc = self.violations(s), self.scales()
        rel = {k: np.where(np.isnan(v), np.inf, np.maximum(v, 0.0) / sc[k])
               for k, v in viol.items()}
        names = list(viol)
        for size in range(1, len(names) + 1):
            best = None
            for drop in combinations(names, size):
                ok = np.flatnonzero(self.feasible(s, drop))
                if ok.size == 0:
                    continue
                r = np.max([rel[k][ok] for k in drop], axis=0)
                i = int(np.lexsort((s.ratio[ok], r))[0])
                j = int(ok[i])
                key = (float(r[i]), float(s.ratio[j]))
                if best is None or key < best[0]:
                    best = (key, drop, j)
            if best is not None:
                return best[1], best[2]
        return tuple(names), self.least_violating(s)

    def costs(self, s: Screen) -> list[dict[str, Any]]:
        """What each stated requirement costs: the best correction ratio with and without it.

        Over the screened pairs (margins are known for pairs whose peak |delta| is within
        the design's screening cap, 1.5 times the deflection bound).
        """
        base = self.feasible(s)
        best = float(s.ratio[base].min()) if base.any() else None
        rows = []
        for name in self.stated():
            ok = self.feasible(s, drop=(name,))
            without = float(s.ratio[ok].min()) if ok.any() else None
            rows.append({"requirement": name, "label": REQUIREMENT_LABELS[name][0],
                         "best_ratio_with": best, "best_ratio_without": without,
                         "cost": None if best is None or without is None else best - without})
        return rows

    def margin_front(self, s: Screen, levels=None) -> list[dict[str, Any]]:
        """Best correction ratio (and its peak |delta|) for each worst-phase-margin floor.

        Every other stated requirement held; the phase-margin requirement replaced by each
        level in turn (deg).
        """
        levels = np.arange(0.0, 91.0, 10.0) if levels is None else np.asarray(levels, float)
        ok = self.feasible(s, drop=("phase_margin",))
        rows = []
        for lev in levels:
            m = ok & (s.pm >= lev)
            if not m.any():
                rows.append({"pm_min_deg": float(lev), "best_ratio": None, "kp": None,
                             "kd_s": None, "peak_delta_rad": None, "pm_deg": None})
                continue
            i = int(np.flatnonzero(m)[np.argmin(s.ratio[m])])
            rows.append({"pm_min_deg": float(lev), "best_ratio": float(s.ratio[i]),
                         "kp": float(s.kp[i]), "kd_s": float(s.kd[i]),
                         "peak_delta_rad": float(s.peak[i]), "pm_deg": float(s.pm[i])})
        return rows

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready constraint values."""
        return {"delta_limit_rad": self.limit, "delta_backoff_rad": self.backoff,
                "delta_bound_rad": self.bound, "delta_rate_limit_rad_per_s": self.rate,
                "phase_margin_min_deg": self.pm,
                "gain_margin_min_db": None if not self.gm else float(20 * np.log10(self.gm)),
                "disk_margin_min": self.disk, "damping_min": self.damping,
                "psi_ratio_max": self.ratio, "stated": self.stated()}

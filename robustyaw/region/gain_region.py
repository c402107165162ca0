"""The robust gain region of the yaw PD loop: sampled candidate and certified part.

Two answers, with their provenance kept apart:

- ``sampled``: the intersection of the D-partition stability regions of a dense
  sample of the family (a grid of ``n_actuator`` values per steering-machine
  parameter, which contains the box vertices and points on every edge, times
  ``n_times`` instants of the burn window plus the two instants where
  ``a_psidelta`` is extreme). An *outer* estimate: sampled evidence, not proof.
  Since ``a`` enters only through ``b (Kp + Kd s)`` with ``b = -a > 0``, the region
  of member ``(theta, b)`` is the region of ``(theta, b = 1)`` scaled by ``1/b`` in
  both gains: one D-partition per actuator sample, scaled exactly.
- ``certified``: a union of gain cells, each proven robustly stable for the whole
  actuator box and every ``a`` of the continuous burn window by the value-set test
  (:mod:`robustyaw.region.certified`): a proof, re-checkable with
  ``certified.verify_all()``.

With a loop delay in the scenario (``loop_delay = [T_lo, T_hi]``) the certified part is
proven for the delayed family ``s^2 D(s) + b exp(-sT)(Kp + Kd s)`` and every delay in
``[0, T_hi]`` (which covers the scenario's interval; :mod:`robustyaw.region.
yaw_delay_oracle`), and ``delayed_sampled`` is the sampled region of that delayed family
(:mod:`robustyaw.region.yaw_delay_region`), the outer estimate it is compared with.

References
----------
Source paper, section 5 (D-partition, eq. 19; Figs. 12-14), see ``docs/model.md``;
Barmish 1994 (zero exclusion, mapping theorem); ``docs/engine.md`` (the certified
engine).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import shapely

from robustyaw.analyses.verification import VerificationReport
from robustyaw.errors import RegionError
from robustyaw.family.yaw import YawFamily, yaw_family_for
from robustyaw.model.published import PAPER_GAINS
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import CertifiedRegion, certified_region
from robustyaw.region.engine import EngineSettings
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.region.sampled import (  # the sampled region lives in region/sampled.py
    BoundaryStretch,
    RegionResolution,
    SampledRegion,
    sampled_region,
)
from robustyaw.region.yaw_oracle import YawOracle

__all__ = [
    "RegionResolution",
    "BoundaryStretch",
    "SampledRegion",
    "GainRegion",
    "sampled_region",
    "robust_gain_region",
    "PAPER_GAINS",
]


@dataclass(frozen=True, eq=False)
class GainRegion:
    """The robust gain region: sampled outer estimate and certified inner part.

    Attributes
    ----------
    scenario : Scenario
    sampled : SampledRegion
        Sampled evidence, not proof (outer estimate).
    certified : CertifiedRegion
        Proven for the whole box and burn window (inner part).
    resolution : RegionResolution
    timings : dict
        Wall-clock seconds per stage (``sampled``, ``certified``, ``total``) and
        process CPU seconds (``sampled_cpu``, ``certified_cpu``).
    delayed_sampled : shapely geometry or None
        With a loop delay: the sampled region of the delayed family over ``[0, T_hi]``
        (evidence, outer estimate of the delayed region); None otherwise.
    """

    scenario: Scenario
    sampled: SampledRegion
    certified: CertifiedRegion
    resolution: RegionResolution
    timings: dict[str, float]
    delayed_sampled: Any = None

    @property
    def sampled_area(self) -> float:
        """Area of the sampled region the certified part is compared with (the delayed
        one when the scenario has a loop delay)."""
        return self.sampled.area if self.delayed_sampled is None else \
            float(self.delayed_sampled.area)

    @property
    def conservatism(self) -> float:
        """``certified.area / sampled_area`` (1 means nothing lost to the proof)."""
        a = self.sampled_area
        return self.certified.area / a if a > 0 else float("nan")

    def claim_family(self):
        """The family the certified part is claimed for: the scenario's yaw family, with
        its loop delay when it has one (:func:`robustyaw.family.yaw.yaw_family_for`)."""
        return yaw_family_for(self.scenario)

    def verify(self, *, rigorous: bool = False, jobs: int = 1) -> VerificationReport:
        """Re-check the certified part against the scenario's own family (its actuator box,
        b range and loop delay): :meth:`CertifiedRegion.verify` with it as the claim."""
        return self.certified.verify(rigorous=rigorous, jobs=jobs,
                                     family=self.claim_family())

    @property
    def worst_members(self) -> list[dict[str, Any]]:
        """Members of the box and instants of the burn that shape the sampled boundary."""
        return self.sampled.worst_members()

    def summary(self) -> str:
        """A short human-readable account."""
        kp, kd = PAPER_GAINS
        lines = [
            f"Robust gain region for {self.scenario.name!r} "
            f"(digest {self.scenario.digest()[:12]})",
            f"  sampled ({self.sampled.provenance}): area {self.sampled.area:.4g}, "
            f"Kp up to {self.sampled.max_kp:.4g}, Kd up to {self.sampled.max_kd:.4g}, "
            f"{self.sampled.members.shape[0]} members, {self.timings['sampled']:.2f} s",
            f"  certified (proof): area {self.certified.area:.4g} in "
            f"{self.certified.cells.shape[0]} cells, {self.timings['certified']:.2f} s",
            *([] if self.delayed_sampled is None else [
                f"  loop delay {list(self.scenario.loop_delay)} s: certified for every "
                f"delay in [0, {self.scenario.loop_delay[1]:g}] s; sampled delayed region "
                f"area {self.sampled_area:.4g}"]),
            f"  certified / sampled: {100 * self.conservatism:.2f} %",
            f"  paper gains ({kp}, {kd}): certified {bool(self.certified.contains(kp, kd))}",
        ]
        for w in self.worst_members[:3]:
            m = w["member"]
            lines.append(f"  shaping member: t={m['t']:.3g} s tau1={m['tau1']:.3g} "
                         f"tau2={m['tau2']:.3g} zeta={m['zeta']:.3g} "
                         f"({100 * w['boundary_share']:.0f} % of the boundary)")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (polygons as lists)."""
        cert = self.certified.to_dict()
        cert.pop("cells", None)
        return {
            "scenario": self.scenario.to_dict(),
            "scenario_digest": self.scenario.digest(),
            "resolution": self.resolution.to_dict(),
            "sampled": self.sampled.to_dict(),
            "certified": cert,
            "areas": {"sampled": self.sampled.area, "certified": self.certified.area,
                      **({} if self.delayed_sampled is None else
                         {"sampled_delayed": self.sampled_area})},
            "loop_delay_s": None if self.delayed_sampled is None else
            [0.0, float(self.scenario.loop_delay[1])],
            "conservatism": self.conservatism,
            "paper_gains": list(PAPER_GAINS),
            "paper_gains_certified": bool(self.certified.contains(*PAPER_GAINS)),
            "timings": dict(self.timings),
        }

    def plot(self, ax: Any = None, *, labels: bool = True) -> Any:
        """Sampled vs certified region, active-member labels, the paper's gains; the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 5))
        self.sampled.plot(ax)
        self.certified.plot(ax)
        if labels:
            total = sum(s.length for s in self.sampled.stretches) or 1.0
            for s in self.sampled.stretches:
                if s.kind == "member" and s.length > 0.05 * total:
                    ax.plot(s.points[:, 0], s.points[:, 1], lw=1.5)
                    mid = s.points[len(s.points) // 2]
                    ax.annotate(s.label(), mid, fontsize=6)
        ax.plot(*PAPER_GAINS, "r*", ms=10, label="paper gains (1.33, 0.2)")
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        ax.set_title(f"certified / sampled = {100 * self.conservatism:.1f} %")
        ax.legend(loc="lower right", fontsize=7)
        return ax


def robust_gain_region(
    scenario: Scenario,
    *,
    resolution: RegionResolution | None = None,
    settings: EngineSettings | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> GainRegion:
    """Compute the sampled and the certified robust gain regions of a scenario.

    Parameters
    ----------
    scenario : Scenario
    resolution : RegionResolution, optional
    progress : callable(stage, done, total), optional
        Called after each D-partition ("sampled") and quadtree level ("certified").

    Examples
    --------
    >>> sc = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4),
    ...               t=(0.55, 0.6), kp_range=(0.0, 10.0), kd_range=(0.0, 1.0))
    >>> g = robust_gain_region(sc, resolution=RegionResolution(
    ...     n_actuator=2, n_times=3, grid=(8, 8), max_depth=3))
    >>> bool(g.certified.contains(1.33, 0.2)), g.conservatism > 0.8
    (True, True)
    """
    res = resolution or RegionResolution()
    if not isinstance(scenario, Scenario):
        raise RegionError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
    t0, c0 = time.perf_counter(), time.process_time()
    sampled = sampled_region(scenario, res, progress)
    geom = sampled.geometry
    delayed = None
    if scenario.loop_delay is None:
        family = YawFamily.from_scenario(scenario)
        oracle = YawOracle(family) if res.oracle == "exact" else BernsteinOracle(family)
    else:     # proven for every delay in [0, T_hi] (the zero-delay member is the stable one)
        from robustyaw.region.yaw_delay_region import delayed_problem

        _, oracle, delayed = delayed_problem(scenario, exact=res.oracle == "exact")
        geom = delayed = shapely.intersection(geom, delayed)
    t1, c1 = time.perf_counter(), time.process_time()

    def level_progress(info):
        if progress is not None:
            progress("certified", info["depth"] + 1, info["max_depth"] + 1)

    certified = certified_region(oracle, (scenario.kp_range, scenario.kd_range),
                                 sampled=geom, budget=res.budget(),
                                 settings=settings, progress=level_progress,
                                 recheck=res.recheck)
    t2, c2 = time.perf_counter(), time.process_time()
    timings = {"sampled": t1 - t0, "certified": t2 - t1, "total": t2 - t0,
               "sampled_cpu": c1 - c0, "certified_cpu": c2 - c1}
    return GainRegion(scenario, sampled, certified, res, timings, delayed)


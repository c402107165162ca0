"""Robust stability of one PD gain pair over the actuator box and the burn window.

For analyses that need one verdict (a table of checks at chosen gains) without
mapping a region: the certified engine on a degenerate gain cell of the yaw family
(:func:`robustyaw.region.robust.robust_stability`), with the exact yaw oracle or
the generic Bernstein oracle (two independent bound computations of one theorem).
"""

from __future__ import annotations

from robustyaw.analyses.results import RobustnessResult
from robustyaw.errors import RegionError
from robustyaw.family.yaw import YawFamily
from robustyaw.model.scenario import Scenario
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.region.robust import robust_stability
from robustyaw.region.yaw_oracle import YawOracle

__all__ = ["yaw_value_set_test", "METHODS"]

#: Oracles of :func:`yaw_value_set_test`.
METHODS = ("exact", "bernstein")


def yaw_value_set_test(scenario: Scenario, kp: float, kd: float, *,
                       method: str = "exact", seed: int = 0) -> RobustnessResult:
    """Zero-exclusion test of the gain pair ``(kp, kd)`` over the scenario's family.

    Parameters
    ----------
    scenario : Scenario
    kp, kd : float
        The gains.
    method : {"exact", "bernstein"}
        Bounds used by the engine: the yaw family's exact minimisation over the
        actuator box, or the generic Bernstein bounds.
    seed : int
        Seed of the counter-example search (box grid and 2,000 random members).

    Examples
    --------
    >>> yaw_value_set_test(Scenario.paper(), 1.33, 0.2).verdict.name
    'CERTIFIED_STABLE'
    >>> yaw_value_set_test(Scenario.paper(), 60.0, 1.0).verdict.name
    'UNSTABLE_MEMBER'
    """
    if method not in METHODS:
        raise RegionError(f"`method` must be one of {', '.join(map(repr, METHODS))}, "
                          f"got {method!r}")
    fam = YawFamily.from_scenario(scenario)
    oracle = YawOracle(fam) if method == "exact" else BernsteinOracle(fam)
    return robust_stability(fam, (kp, kd), oracle=oracle, seed=seed)

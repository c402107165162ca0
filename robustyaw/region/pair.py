"""Value-set robust-stability test of one PD gain pair over the box and burn window.

For another analysis that needs a single verdict (e.g. a table of checks at the
paper's gains), without mapping a region. Two routes to the same theorem (zero
exclusion + mapping theorem, Barmish 1994, ch. 7 and 14):

- ``"kernel"``: the yaw kernel of :mod:`robustyaw.region.certified` on a
  degenerate gain cell (exact minimum over the actuator box, modulus test,
  actuator partitions);
- ``"generic"``: :func:`robustyaw.analyses.valueset.zero_exclusion_test` on the
  multilinear over-bound ``(tau1, tau2^2, zeta tau2, b)``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.analyses.valueset import THEOREM, MultilinearFamily, zero_exclusion_test
from robustyaw.errors import RegionError
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import UncertaintyBox, certify_cells
from robustyaw.region.yaw_kernel import centre_stable

__all__ = ["yaw_value_set_test", "yaw_multilinear_family"]


def yaw_multilinear_family(tau1, tau2, zeta, b, kp, kd, n_sub: int = 1):
    """The yaw family as a :class:`MultilinearFamily` over (tau1, s2, r, b, Kp, Kd).

    ``kp`` and ``kd`` are numbers (one gain pair) or intervals (a gain cell). Returns
    the family and a list of boxes whose union covers the true parameter set:
    ``n_sub x n_sub`` sub-boxes of (tau2, zeta), each mapped to its (s2, r) box
    (an over-bound: s2 = tau2^2 and r = zeta tau2 are treated as independent).

    Examples
    --------
    >>> from robustyaw.analyses.valueset import zero_exclusion_test
    >>> fam, boxes = yaw_multilinear_family((0.001, 0.01), (0.01, 0.03), (0.1, 0.4),
    ...                                     (1.003, 2.791), 1.33, 0.2, n_sub=4)
    >>> zero_exclusion_test(fam, boxes).verdict.name
    'CERTIFIED_STABLE'
    """
    fam = MultilinearFamily.from_terms({
        (): [0, 0, 0, 1, 0, 0],
        ("tau1", "s2"): [1, 0, 0, 0, 0, 0],
        ("tau1", "r"): [0, 2, 0, 0, 0, 0],
        ("s2",): [0, 1, 0, 0, 0, 0],
        ("tau1",): [0, 0, 1, 0, 0, 0],
        ("r",): [0, 0, 2, 0, 0, 0],
        ("b", "kd"): [0, 0, 0, 0, 1, 0],
        ("b", "kp"): [0, 0, 0, 0, 0, 1],
    })

    def iv(x):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return (float(x[0]), float(x[-1]))

    t2 = np.linspace(*iv(tau2), n_sub + 1)
    z = np.linspace(*iv(zeta), n_sub + 1)
    boxes = [{"tau1": iv(tau1), "s2": (t2[i] ** 2, t2[i + 1] ** 2),
              "r": (z[j] * t2[i], z[j + 1] * t2[i + 1]), "b": iv(b), "kp": iv(kp),
              "kd": iv(kd)} for i in range(n_sub) for j in range(n_sub)]
    return fam, boxes


def yaw_value_set_test(scenario: Scenario, kp: float, kd: float, *,
                       method: str = "kernel", n_sub: int = 4,
                       seed: int = 0) -> RobustnessResult:
    """Value-set robust-stability test of one gain pair over the box and burn window.

    Parameters
    ----------
    scenario : Scenario
    kp, kd : float
        The gains (a degenerate gain cell).
    method : {"kernel", "generic"}
        ``"kernel"``: the vectorised yaw kernel (exact minimum over the actuator box,
        modulus test, actuator partitions); ``"generic"``: the generic multilinear
        mapping-theorem test on the (tau1, tau2^2, zeta tau2, b) over-bound with
        ``n_sub x n_sub`` sub-boxes of (tau2, zeta). A counter-example of the
        over-bound that is no member of the true family gives ``NOT_CERTIFIED``.
    n_sub : int
        Sub-boxes per axis for ``"generic"``.
    seed : int
        Seed of the counter-example search (box vertices and 2,000 random members at
        the gains): an unstable member found gives ``UNSTABLE_MEMBER`` with a witness.

    Examples
    --------
    >>> yaw_value_set_test(Scenario.paper(), 1.33, 0.2).verdict.name
    'CERTIFIED_STABLE'
    >>> yaw_value_set_test(Scenario.paper(), 60.0, 1.0).verdict.name
    'UNSTABLE_MEMBER'

    """
    if method not in ("kernel", "generic"):
        raise RegionError(f"`method` must be one of 'kernel', 'generic', got {method!r}")
    witness = _search_unstable(scenario, kp, kd, seed)
    if method == "generic":
        fam, boxes = yaw_multilinear_family(scenario.tau1, scenario.tau2, scenario.zeta,
                                            scenario.b_range, kp, kd, n_sub=n_sub)
        res = zero_exclusion_test(fam, boxes, seed=seed)
        if res.verdict is not Verdict.CERTIFIED_STABLE and witness is not None:
            return dataclasses.replace(res, verdict=Verdict.UNSTABLE_MEMBER, witness=witness)
        if res.verdict is Verdict.UNSTABLE_MEMBER:
            # the counter-example belongs to the (s2, r) over-bound, not to the family
            details = dict(res.details)
            details["reason"] = (details.get("reason", "") + "; the unstable member lies in "
                                 "the (tau2^2, zeta tau2) over-bound only")
            return dataclasses.replace(res, verdict=Verdict.NOT_CERTIFIED, witness=None,
                                       details=details)
        return res
    box = UncertaintyBox.from_scenario(scenario)
    cell = np.array([[kp, kp, kd, kd]], dtype=float)
    cert = certify_cells(cell, box)
    ok = bool(cert.passed[0])
    centre_ok = bool(centre_stable(box.rows(cell))[0])
    t1, t2, z = (0.5 * sum(x) for x in scenario.actuator_box)
    centre = {"tau1": t1, "tau2": t2, "zeta": z, "b": 0.5 * sum(scenario.b_range),
              "kp": float(kp), "kd": float(kd)}
    assumptions = {"degree invariance": True, "stable member": centre_ok,
                   "zero exclusion": ok}
    details = {"frequency_cutoff": float(cert.cutoff[0]), "n_intervals": cert.n_intervals,
               "min_normalised_margin": cert.min_margin if ok else float("nan"),
               "method": "yaw kernel (exact actuator minimum, modulus test, partitions)"}
    if not ok:
        details["reason"] = "zero exclusion not proven (or Kp, Kd <= 0, or centre unstable)"
    verdict = Verdict.CERTIFIED_STABLE if ok else (
        Verdict.UNSTABLE_MEMBER if witness is not None else Verdict.NOT_CERTIFIED)
    return RobustnessResult(THEOREM, assumptions, verdict, worst_member=centre,
                            witness=None if ok else witness, details=details)


def _search_unstable(scenario: Scenario, kp: float, kd: float, seed: int,
                     n: int = 2000) -> dict[str, float] | None:
    """A member (box vertices, then seeded random points) unstable at (kp, kd), or None."""
    rng = np.random.default_rng(seed)
    boxes = [*scenario.actuator_box, scenario.b_range]
    verts = np.array(np.meshgrid(*boxes, indexing="ij")).reshape(4, -1).T
    lo = np.array([b[0] for b in boxes])
    hi = np.array([b[1] for b in boxes])
    q = np.concatenate([verts, lo + rng.random((n, 4)) * (hi - lo)])
    p0, p1, p2 = characteristic_coefficients(q[:, 0], q[:, 1], q[:, 2], -q[:, 3])
    bad = ~hurwitz_stable(p0 + kp * p1 + kd * p2)
    if not bad.any():
        return None
    k = int(np.flatnonzero(bad)[0])
    return {"tau1": float(q[k, 0]), "tau2": float(q[k, 1]), "zeta": float(q[k, 2]),
            "b": float(q[k, 3]), "kp": float(kp), "kd": float(kd)}

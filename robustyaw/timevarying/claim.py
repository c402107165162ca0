"""The claim a time-varying certificate is used for: actuator box, a range and rate, gains.

Every time-varying proof (:class:`~robustyaw.timevarying.gain_cell.CellCertificate`,
:class:`~robustyaw.timevarying.certify.TimeVaryingResult`,
:class:`~robustyaw.timevarying.finite_burn.FiniteBurnCertificate`) is a statement
"for every actuator in ``box`` (constant during the burn), every ``a(t)`` in
``a_range`` with ``|a'| <= a_rate``, every gain pair in the cell". A
:class:`BurnClaim` is what a container (a region, a report) needs that statement to
cover; :meth:`BurnClaim.checks` compares the two, so a certificate made for a smaller
box, a shorter a range, a lower rate or another gain cell fails.

Examples
--------
>>> from robustyaw.model.scenario import Scenario
>>> claim = BurnClaim.from_scenario(Scenario.paper())
>>> [c.passed for c in claim.checks(box=claim.box, a_range=claim.a_range, a_rate=0.0)]
[True, True, True, True, False]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from robustyaw.analyses.claims import at_least, covers, covers_box, interval_ok
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import CertificateError

__all__ = ["BurnClaim", "claim_and_cover"]

_BOX_NAMES = ("tau1", "tau2", "zeta")


@dataclass(frozen=True)
class BurnClaim:
    """Actuator box, range and rate bound of a_psidelta, and optionally a gain cell.

    Attributes
    ----------
    box : ((float, float), (float, float), (float, float))
        (tau1, tau2, zeta) intervals the proof must cover.
    a_range : (float, float)
        Range of a_psidelta (1/s^2) the proof must cover.
    a_rate : float
        Bound on ``|a'|`` (1/s^3) the proof must allow (at least).
    kp, kd : (float, float) or None
        Gain cell the proof must cover (``None``: not part of the claim).
    """

    box: tuple[tuple[float, float], ...]
    a_range: tuple[float, float]
    a_rate: float
    kp: tuple[float, float] | None = None
    kd: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        box = tuple(tuple(float(x) for x in b) for b in self.box)
        if len(box) != 3 or not all(interval_ok(b) and b[0] > 0 for b in box):
            raise CertificateError(f"`box` must be three positive intervals (tau1, tau2, "
                                   f"zeta), got {self.box!r}")
        if not interval_ok(self.a_range):
            raise CertificateError(f"`a_range` must be a finite interval, got {self.a_range!r}")
        rate = float(self.a_rate)
        if not (math.isfinite(rate) and rate >= 0):
            raise CertificateError(f"`a_rate` must be a finite number >= 0, got {self.a_rate!r}")
        for name in ("kp", "kd"):
            iv = getattr(self, name)
            if iv is not None and not interval_ok(iv):
                raise CertificateError(f"`{name}` must be a finite interval, got {iv!r}")
            if iv is not None:
                object.__setattr__(self, name, (float(iv[0]), float(iv[1])))
        object.__setattr__(self, "box", box)
        object.__setattr__(self, "a_range", (float(self.a_range[0]), float(self.a_range[1])))
        object.__setattr__(self, "a_rate", rate)

    @classmethod
    def from_scenario(cls, scenario) -> BurnClaim:
        """The scenario's actuator box, a range and rate bound (no gain cell)."""
        return cls(scenario.actuator_box, scenario.a_range, scenario.a_rate_bound)

    def for_cell(self, kp, kd) -> BurnClaim:
        """The same claim for the gain cell ``kp x kd`` (a point: ``(k, k)``)."""
        return replace(self, kp=tuple(kp), kd=tuple(kd))

    def checks(self, *, box, a_range, a_rate: float, kp=None, kd=None,
               any_rate: bool = False) -> list[Check]:
        """Does a proof for (``box``, ``a_range``, ``a_rate``, ``kp x kd``) cover this claim?

        ``any_rate``: the proof holds at every rate of a (a quadratic Lyapunov
        function), so its rate is not compared. The gain cell is compared only when the
        claim has one.
        """
        out = covers_box("actuator box", box, self.box, _BOX_NAMES)
        out.append(covers("a_psidelta range", a_range, self.a_range))
        if not any_rate:
            out.append(at_least("|a'| bound", a_rate, self.a_rate))
        for name, want, have in (("Kp", self.kp, kp), ("Kd", self.kd, kd)):
            if want is not None:
                out.append(covers(name, have if have is not None else (math.nan, math.nan),
                                  want))
        return out

    def covered_by(self, other: BurnClaim) -> list[Check]:
        """``other`` (a container's claim) covers this one."""
        return self.checks(box=other.box, a_range=other.a_range, a_rate=other.a_rate,
                           kp=other.kp, kd=other.kd)

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        return {"box": [list(b) for b in self.box], "a_range": list(self.a_range),
                "a_rate": self.a_rate, "kp": None if self.kp is None else list(self.kp),
                "kd": None if self.kd is None else list(self.kd)}


def claim_and_cover(holder, target: BurnClaim | None, *, what: str, label: str,
                    rigorous: bool) -> tuple[BurnClaim, list] | VerificationReport:
    """The first step of a container's ``verify``: its own claim, and ``target`` covered by it.

    Parameters
    ----------
    holder : object with a ``claim`` property
        A time-varying result or region.
    target : BurnClaim or None
        The claim the holder is used for; ``None`` when there is none to check.
    what : str
        Names the holder in the reason of a malformed claim ("result", "region").
    label : str
        Name of the covering report among the verification's parts.
    rigorous : bool
        Passed on to the reports.

    Returns
    -------
    (BurnClaim, list) or VerificationReport
        The holder's claim and the parts so far (``[(label, report)]`` when ``target``
        is given, else ``[]``); a failed report when the holder's claim is malformed.
    """
    try:
        own = holder.claim
    except CertificateError as exc:
        return VerificationReport.failure(f"the {what}'s claim is malformed: {exc}",
                                          rigorous=rigorous)
    parts = []
    if target is not None:
        parts.append((label, VerificationReport.from_checks(target.covered_by(own),
                                                            rigorous=rigorous)))
    return own, parts

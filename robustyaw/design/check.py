"""Each stated requirement checked for one gain pair over the box: pass or fail, worst member.

:func:`check_requirements` takes what the design computed for the pair (certified region
membership, the global worst-case search of the time-domain figures, the margins over a
sample of the frozen family, the worst damping) and, when available, the certified
finite-burn envelope (:func:`certified_envelope`) and the certified dominant damping
(:meth:`RequirementCheck.with_dominant_damping`), and returns a
:class:`RequirementCheck`: one :class:`RequirementRow` per requirement, with the value
required, the value achieved, by how much it is met or missed, the member that is worst
and the kind of evidence (certified, or sampled evidence).

The certified envelope comes through :func:`certified_envelope`, the one adapter between
the design and the finite-burn certificates: it reads
:class:`robustyaw.timevarying.envelope.EnvelopeCertificate` (peak |delta|, peak
|delta'|, |psi(t1)|), re-verified against the claim of this scenario and these gains,
and :class:`robustyaw.timevarying.finite_burn.FiniteBurnCertificate` (a peak |delta|
bound), checked for the same gains, box and window; given several, each bound is the
smallest of the certified ones (every one is a sound upper bound).

With a loop delay in the scenario the time-domain figures and the margins are of the
delayed loop (the command applied at the worst latency), but the finite-burn envelope and
the certified dominant damping are proofs about the loop **without** the delay: their rows
say :data:`NOT_WITH_DELAY` (verdict "not computed", so the pair does not pass them) and
keep the undelayed value in the note, never as a pass.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace
from typing import Any

__all__ = ["Verdict", "RequirementRow", "RequirementCheck", "EnvelopeBounds", "NOT_WITH_DELAY",
           "certified_envelope", "check_requirements"]


#: What a requirement row that rests on an undelayed proof says when the scenario has a
#: loop delay.
NOT_WITH_DELAY = "not certified with the loop delay"


def _delay(scenario) -> float:
    d = getattr(scenario, "loop_delay", None)
    return 0.0 if d is None else float(d[1])


class Verdict(enum.Enum):
    """Outcome of one requirement."""

    MET = "met"
    NOT_MET = "not met"
    NOT_STATED = "not stated"
    NOT_COMPUTED = "not computed"


@dataclass(frozen=True)
class RequirementRow:
    """One requirement for one gain pair.

    ``margin`` is positive when met (achieved beyond the requirement, in ``unit``) and
    negative when missed, by that much.
    """

    name: str
    label: str
    unit: str
    required: float | None
    achieved: float | None
    verdict: Verdict
    margin: float | None
    evidence: str
    worst_member: dict[str, float] = field(default_factory=dict)
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready row."""
        return {"name": self.name, "label": self.label, "unit": self.unit,
                "required": self.required, "achieved": self.achieved,
                "verdict": self.verdict.value, "passed": self.verdict is Verdict.MET,
                "margin": self.margin, "evidence": self.evidence,
                "worst_member": dict(self.worst_member), "note": self.note}


@dataclass(frozen=True)
class EnvelopeBounds:
    """Certified finite-burn bounds over the box and the burn (``inf`` when not certified)."""

    certified: bool
    delta_peak_rad: float
    delta_rate_peak_rad_s: float
    psi_t1_rad: float
    t_span_s: tuple[float, float]
    method: str
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready bounds (None for infinite)."""
        def f(x):
            return x if math.isfinite(x) else None
        return {"certified": self.certified, "delta_peak_rad": f(self.delta_peak_rad),
                "delta_rate_peak_rad_s": f(self.delta_rate_peak_rad_s),
                "psi_t1_rad": f(self.psi_t1_rad), "t_span_s": list(self.t_span_s),
                "method": self.method, "reason": self.reason}


def certified_envelope(scenario, certificate, gains=None) -> EnvelopeBounds:
    """The adapter: certified bounds from finite-burn certificates, for this scenario's claim.

    ``certificate`` is an :class:`~robustyaw.timevarying.envelope.EnvelopeCertificate`
    (with ``gains``: checked to be about ``EnvelopeClaim.of(scenario, gains)`` and
    re-verified against it with ``verify(rigorous=True)``, the inequalities proven in
    python-flint balls, before a bound counts), a
    :class:`~robustyaw.timevarying.finite_burn.FiniteBurnCertificate`, or a list of them
    (each bound: the smallest certified one). A certificate about another span than the
    scenario's simulation span, another box or other gains is not counted (it proves
    another claim).
    """
    if _delay(scenario) and certificate is not None:
        inner = certified_envelope(replace(scenario, loop_delay=None), certificate, gains)
        held = (f"certified |delta| <= {inner.delta_peak_rad:.4g} rad" if inner.certified
                else "not certified either")
        return EnvelopeBounds(False, math.inf, math.inf, math.inf, inner.t_span_s,
                              inner.method, f"{NOT_WITH_DELAY}: the finite-burn envelope is "
                              f"a proof about the loop without the delay ({held} there)")
    if isinstance(certificate, (list, tuple)):
        parts = [certified_envelope(scenario, c, gains) for c in certificate]
        good = [p for p in parts if p.certified]
        if not good:
            return parts[0] if parts else EnvelopeBounds(
                False, math.inf, math.inf, math.inf, tuple(scenario.simulation_span), "none",
                "no certificate")
        best = [min(getattr(p, k) for p in good)
                for k in ("delta_peak_rad", "delta_rate_peak_rad_s", "psi_t1_rad")]
        return EnvelopeBounds(True, *best, good[0].t_span_s,
                              "; ".join(p.method for p in good),
                              "; ".join(p.reason for p in parts if not p.certified))
    span = tuple(scenario.simulation_span)
    inf = math.inf
    if hasattr(certificate, "delta_peak_rad"):
        claim = getattr(certificate, "claim", None)
        method = "certified finite-burn envelope (robustyaw.timevarying.envelope)"
        cspan = tuple(certificate.t_span_s)
        if gains is not None and claim is not None and hasattr(certificate, "verify"):
            from robustyaw.timevarying.envelope import EnvelopeClaim, EnvelopeStatus

            # the claim it is used for (box, window, band, gains, x0, vehicle), then every
            # bound re-derived against that claim with the inequalities proven in balls
            used = EnvelopeClaim.of(scenario, gains)
            ok = certificate.status is EnvelopeStatus.CERTIFIED
            reason = "" if ok else (certificate.reason or "the envelope did not certify")
            if ok and claim != used:
                ok, reason = False, "the envelope is about another claim (box, window, band, "\
                                    "gains, initial state or vehicle)"
            if ok:
                rep = certificate.verify(used, rigorous=True)
                ok = bool(rep)
                reason = "" if ok else f"the re-check in ball arithmetic failed: {rep.reason}"
                method += ", re-verified for this claim in ball arithmetic"
            bounds = tuple(float(certificate.bounds[:, k].max()) for k in range(3)) if ok \
                else (inf, inf, inf)
        else:
            ok = bool(certificate.certified)
            bounds = (certificate.delta_peak_rad, certificate.delta_rate_peak_rad_s,
                      certificate.psi_t1_rad)
            reason = "" if ok else (getattr(certificate, "reason", "") or
                                    "the envelope did not certify")
    else:
        if gains is not None and (float(certificate.kp), float(certificate.kd)) != (
                float(gains[0]), float(gains[1])):
            return EnvelopeBounds(False, inf, inf, inf, tuple(certificate.window),
                                  "finite-burn invariant ellipsoid",
                                  "the certificate is about other gains")
        ok = bool(certificate.certified)
        cspan = tuple(certificate.window)
        bounds = (certificate.delta_bound, inf, inf)
        method = ("finite-burn invariant ellipsoid (robustyaw.timevarying.finite_burn): a "
                  "peak |delta| bound only")
        reason = "" if ok else (certificate.reason or "the certificate did not re-verify")
    same_box = tuple(map(tuple, getattr(certificate, "box", scenario.actuator_box))) == tuple(
        map(tuple, scenario.actuator_box))
    if ok and (cspan != span or not same_box):
        ok, reason = False, (f"the certificate is about t in {list(cspan)} s"
                             + ("" if same_box else " and another actuator box")
                             + f", not the simulated span {list(span)} s")
    if not ok:
        bounds = (inf, inf, inf)
    return EnvelopeBounds(ok, float(bounds[0]), float(bounds[1]), float(bounds[2]), cspan,
                          method, reason)


@dataclass(frozen=True)
class RequirementCheck:
    """Every requirement checked for one gain pair.

    Attributes
    ----------
    kp, kd : float
    t_span : (float, float)
        The span of the time-domain figures (s).
    rows : tuple of RequirementRow
    envelope : EnvelopeBounds or None
    loop_delay : float
        The loop delay (s) of the time-domain figures and margins (0: none); with one,
        the rows resting on undelayed proofs say :data:`NOT_WITH_DELAY`.
    """

    kp: float
    kd: float
    t_span: tuple[float, float]
    rows: tuple[RequirementRow, ...]
    envelope: EnvelopeBounds | None = None
    loop_delay: float = 0.0

    @property
    def all_met(self) -> bool:
        """Every stated and computed requirement met (a not-computed one is not met)."""
        return all(r.verdict in (Verdict.MET, Verdict.NOT_STATED) for r in self.rows)

    @property
    def failed(self) -> tuple[RequirementRow, ...]:
        """The rows not met (or not computed)."""
        return tuple(r for r in self.rows
                     if r.verdict in (Verdict.NOT_MET, Verdict.NOT_COMPUTED))

    def row(self, name: str) -> RequirementRow:
        """The row called ``name``."""
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(f"no requirement {name!r}; rows: {[r.name for r in self.rows]}")

    def with_envelope(self, scenario, certificate) -> RequirementCheck:
        """The check with the certified envelope row filled from ``certificate`` (one or a
        list, see :func:`certified_envelope`), verified for these gains."""
        env = certified_envelope(scenario, certificate, (self.kp, self.kd))
        lim = scenario.delta_limit
        row = _envelope_row(env, lim)
        rows = tuple(row if r.name == "finite_burn_envelope" else r for r in self.rows)
        return replace(self, rows=rows, envelope=env)

    def with_dominant_damping(self, bound, family=None) -> RequirementCheck:
        """The check with the damping row decided by a certified dominant damping (a
        :class:`robustyaw.region.dominant.DominantDamping` about these gains; the sampled
        worst dominant damping stays beside it in the note, as evidence). With ``family``
        the bound is first re-verified against that family and these gains in ball
        arithmetic; one that fails counts as not certified."""
        if self.loop_delay:             # a proof about the undelayed polynomial family
            return replace(self, rows=tuple(
                _delayed_damping_row(r, bound) if r.name == "damping" else r
                for r in self.rows))
        if family is not None and bound.certified and not bound.verify(
                family, (self.kp, self.kd)):
            bound = replace(bound, value=float("nan"))
        return replace(self, rows=tuple(
            _certified_damping_row(r, bound, (self.kp, self.kd)) if r.name == "damping"
            else r for r in self.rows))

    def summary(self) -> str:
        """One line per requirement."""
        lines = [f"Requirements for Kp={self.kp:.4g}, Kd={self.kd:.4g} over t in "
                 f"[{self.t_span[0]:g}, {self.t_span[1]:g}] s: "
                 + ("all met" if self.all_met else
                    "NOT MET: " + ", ".join(r.label for r in self.failed))]
        for r in self.rows:
            req = "-" if r.required is None else f"{r.required:.4g}"
            ach = "-" if r.achieved is None else f"{r.achieved:.4g}"
            lines.append(f"  {r.label}: required {req} {r.unit}, achieved {ach} {r.unit}: "
                         f"{r.verdict.value} [{r.evidence}]")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready check."""
        return {"kp": self.kp, "kd_s": self.kd, "t_span_s": list(self.t_span),
                "loop_delay_s": self.loop_delay,
                "all_met": self.all_met, "failed": [r.name for r in self.failed],
                "rows": [r.to_dict() for r in self.rows],
                "envelope": None if self.envelope is None else self.envelope.to_dict()}


def _row(name, label, unit, required, achieved, *, higher_is_better, evidence, member=None,
         note="") -> RequirementRow:
    if required is None or (higher_is_better and required == 0):
        return RequirementRow(name, label, unit, required, achieved, Verdict.NOT_STATED, None,
                              evidence, member or {}, note)
    if achieved is None:
        return RequirementRow(name, label, unit, required, None, Verdict.NOT_COMPUTED, None,
                              evidence, member or {}, note)
    margin = achieved - required if higher_is_better else required - achieved
    return RequirementRow(name, label, unit, required, achieved,
                          Verdict.MET if margin >= 0 else Verdict.NOT_MET, margin, evidence,
                          member or {}, note)


def _not_with_delay(name, label, unit, required, note) -> RequirementRow:
    return RequirementRow(name, f"{label}: {NOT_WITH_DELAY}", unit, required, None,
                          Verdict.NOT_COMPUTED, None, "not certified", note=note)


def _delayed_damping_row(row: RequirementRow, bound) -> RequirementRow:
    """The damping row of a delayed loop: the certified (undelayed) value in the note."""
    val = f"{bound.value:.4g}" if bound.certified else "not certified"
    return replace(row, note=row.note + f"; certified dominant damping of the loop without "
                   f"the delay: {val} (not a claim about the delayed loop)")


def _envelope_row(env: EnvelopeBounds | None, limit: float) -> RequirementRow:
    label = "certified finite-burn peak |delta| bound <= limit"
    if env is not None and not env.certified and env.reason.startswith(NOT_WITH_DELAY):
        return _not_with_delay("finite_burn_envelope", label, "rad", limit, env.reason)
    if env is None:
        return RequirementRow("finite_burn_envelope", label, "rad", limit, None,
                              Verdict.NOT_COMPUTED, None, "not certified",
                              note="not computed: the report computes the certified envelope "
                                   "for the recommended gains")
    if not env.certified:
        return RequirementRow("finite_burn_envelope", label, "rad", limit, None,
                              Verdict.NOT_MET, None, "not certified", note=env.reason)
    return _row("finite_burn_envelope", label, "rad", limit, env.delta_peak_rad,
                higher_is_better=False, evidence="certified", note=env.method)


def _certified_damping_row(row: RequirementRow, bound, gains) -> RequirementRow:
    """The damping row from a certified bound; a bound about other gains is not used."""
    label = "certified dominant damping >= floor"
    if tuple(float(x) for x in bound.gains[:2]) != (float(gains[0]), float(gains[1])):
        return replace(row, note="a certified damping about other gains was not used")
    sampled = f"sampled worst dominant damping {row.achieved:.4g} (evidence)" \
        if row.achieved is not None else ""
    claim = (f"every root of every member has damping >= the achieved value or decays "
             f"faster than {bound.separation:.4g} 1/s (the actuator's fast modes), proven "
             f"by zero exclusion and re-checked in ball arithmetic; {sampled}")
    if not bound.certified:
        verdict = Verdict.NOT_STATED if not row.required else Verdict.NOT_MET
        return replace(row, label=label, achieved=None, verdict=verdict, margin=None,
                       evidence="not certified",
                       note=f"damping {bound.lowest:g} not certified for the modes slower "
                            f"than {bound.separation:.4g} 1/s; {sampled}")
    new = _row("damping", label, "-", row.required, float(bound.value), higher_is_better=True,
               evidence="certified", note=claim)
    return new


def check_requirements(scenario, gains, *, certified: bool, fragility: float, search,
                       margins, damping: float, envelope: EnvelopeBounds | None = None
                       ) -> RequirementCheck:
    """Check the scenario's requirements for ``gains`` (module docstring).

    Parameters
    ----------
    certified, fragility
        Membership of the certified frozen-time region and the distance to its boundary.
    search : WorstCaseSearch
        Global worst-case search of the time-domain figures at ``gains``.
    margins : BoxMargins
        Margins over a sample of the frozen family at ``gains``.
    damping : float
        Worst dominant damping over a sample of the family.
    envelope : EnvelopeBounds, optional
        Certified finite-burn bounds (:func:`certified_envelope`).
    """
    req = scenario.requirements
    delay = _delay(scenario)
    at = f" (loop delay {delay:g} s)" if delay else ""
    lim = scenario.delta_limit
    back = req.backoff(scenario.vehicle.delta_limit)
    psi0 = abs(scenario.vehicle.psi0)
    ws = search.worst
    sampled = "sampled evidence"

    def mem(name):
        return dict(ws[name].member)

    def mmem(key):
        return margins.worst(key)[1]

    rows = [
        RequirementRow("frozen_time_certified", "certified frozen-time stability (whole box"
                       + (f", every loop delay in [0, {delay:g}] s)" if delay else ")"),
                       "-", None, fragility, Verdict.MET if certified else Verdict.NOT_MET,
                       fragility if certified else None, "certified",
                       note="distance to the certified region's boundary in the (Kp, Kd) "
                            "plane in the achieved column"),
        _row("deflection", f"peak |delta| <= limit {lim:.4g} - back-off {back:.3g} rad{at}", "rad",
             lim - back, ws["peak_delta"].value, higher_is_better=False, evidence=sampled,
             member=mem("peak_delta"),
             note="worst member found by the global search (a lower bound on the true "
                  "worst case)"),
        _row("deflection_rate", f"peak |delta'| <= rate limit{at}", "rad/s",
             req.delta_rate_limit_rad_per_s, ws["peak_delta_rate"].value,
             higher_is_better=False, evidence=sampled, member=mem("peak_delta_rate")),
        _row("phase_margin", f"worst phase margin >= minimum{at}", "deg", req.phase_margin_min_deg,
             margins.worst("pm")[0], higher_is_better=True, evidence=sampled,
             member=mmem("pm")),
        _row("gain_margin", f"worst upper gain margin >= minimum{at}", "dB", req.gain_margin_min_db,
             _db(margins.worst("gm_upper")[0]), higher_is_better=True, evidence=sampled,
             member=mmem("gm_upper")),
        _row("disk_margin", f"worst disk margin >= minimum{at}", "-", req.disk_margin_min,
             margins.worst("disk_alpha")[0], higher_is_better=True, evidence=sampled,
             member=mmem("disk_alpha")),
        _row("damping", "worst dominant damping >= floor", "-", req.damping_min, float(damping),
             higher_is_better=True, evidence=sampled,
             note="sampled members; the design replaces this row by the certified dominant "
                  "damping (RequirementCheck.with_dominant_damping)") if not delay else
        _not_with_delay("damping", "dominant damping >= floor", "-", req.damping_min,
                        f"the dominant damping is computed for the loop without the delay "
                        f"(sampled worst {float(damping):.4g}); the delayed loop's is not "
                        "computed"),
        _row("attitude", f"|psi({search.t_span[1]:g} s)| / |psi({search.t_span[0]:g} s)| <= "
             f"target{at}", "-", req.psi_ratio_max, ws["psi_t1"].value / psi0 if psi0 else None,
             higher_is_better=False, evidence=sampled, member=mem("psi_t1")),
        _envelope_row(envelope, lim),
    ]
    return RequirementCheck(float(gains[0]), float(gains[1]), tuple(search.t_span),
                            tuple(rows), envelope, delay)


def _db(ratio: float) -> float:
    return math.inf if not math.isfinite(ratio) else (
        -math.inf if ratio <= 0 else 20.0 * math.log10(ratio))

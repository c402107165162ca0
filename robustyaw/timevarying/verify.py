"""Re-verification of time-varying results from their stored numbers.

:func:`verify_sub_box` and :func:`verify_result` back
:meth:`~robustyaw.timevarying.certify.SubBoxCertificate.verify` and
:meth:`~robustyaw.timevarying.certify.TimeVaryingResult.verify`. A result is
verified when its verdict is ``CERTIFIED_STABLE`` and

1. its sub-boxes tile the actuator box exactly (rational arithmetic,
   :func:`~robustyaw.analyses.verification.partition_check`);
2. every sub-box certificate was solved ``OPTIMAL`` and passes
   :meth:`LyapunovCertificate.verify` (ball arithmetic by default);
3. every certificate is about its sub-box: its matrices are the (scaled) cascade
   terms or theta-box vertices of the sub-box's embedding for the result's gains,
   a range and rate bound, with the certificate's own diagonal scaling; and (with
   ``rigorous``) its stored P satisfy the LMIs, proven in ball arithmetic, at the
   exact theta box of the sub-box (ball enclosures of ``1/tau1``, ``1/tau2^2``,
   ``2 zeta/tau2`` at the float bounds), which the float theta box stored in the
   certificate may miss by half an ulp.

The a range and rate bound are the result's own numbers (computed from the vehicle
polynomial in floating point): the guarantee is stated for them.
"""

from __future__ import annotations

import itertools
from typing import Any

import flint
import numpy as np

from robustyaw.analyses.balls import precision
from robustyaw.analyses.certificate import SolverStatus
from robustyaw.analyses.lmi import scale_matrices
from robustyaw.analyses.lmi_checks import BallOps, lmi_checks
from robustyaw.analyses.results import Verdict
from robustyaw.analyses.verification import Check, VerificationReport, partition_check
from robustyaw.timevarying.embedding import YawEmbedding

__all__ = ["verify_sub_box", "verify_result", "exact_theta_values"]


def verify_sub_box(sub: Any, rigorous: bool = True) -> VerificationReport:
    """A sub-box certificate: certified by a test, solved OPTIMAL, and its LMIs verified."""
    if sub.test is None:
        return VerificationReport.failure("no test certified this sub-box")
    if sub.certificate.status is not SolverStatus.OPTIMAL:
        return VerificationReport.failure(
            f"solver status is {sub.certificate.status.value}, not optimal")
    return sub.certificate.verify(rigorous=rigorous)


def exact_theta_values(box, a_range) -> list[list[flint.arb]]:
    """Ball enclosures of the exact ends of each theta interval of the physical ``box``.

    ``theta = (1/tau1, 1/tau2^2, 2 zeta/tau2, a)`` is monotone in each physical
    parameter, so its exact range has its ends at the interval ends; they are
    evaluated in ball arithmetic from the float bounds (one value for a constant).
    Call inside :func:`robustyaw.analyses.balls.precision`.
    """
    (t1a, t1b), (t2a, t2b), (za, zb) = box
    t1a_, t1b_, t2a_, t2b_, za_, zb_ = (flint.arb(float(x)) for x in (t1a, t1b, t2a, t2b, za, zb))
    a_lo, a_hi = (flint.arb(float(x)) for x in a_range)
    return [
        [1 / t1b_] if t1a == t1b else [1 / t1b_, 1 / t1a_],
        [1 / (t2b_ * t2b_)] if t2a == t2b else [1 / (t2b_ * t2b_), 1 / (t2a_ * t2a_)],
        [2 * za_ / t2b_] if (za, t2a) == (zb, t2b) else [2 * za_ / t2b_, 2 * zb_ / t2a_],
        [a_lo] if a_range[0] == a_range[1] else [a_lo, a_hi],
    ]


def _about_its_box(result: Any, sub: Any, rigorous: bool) -> VerificationReport:
    """Is ``sub.certificate`` a proof for ``sub.box``?

    The stored matrices must be the cascade terms (or theta-box vertices) of the
    sub-box with the certificate's own scaling (exact float equality); with
    ``rigorous``, the stored P are then proven to satisfy the LMIs at ball
    enclosures of the *exact* theta box of the sub-box (the float theta box is
    rounded to nearest, so it may miss the exact ends by half an ulp).
    """
    cert = sub.certificate
    emb = YawEmbedding(result.kp, result.kd, *sub.box, result.a_range, result.a_rate)
    A0, terms = emb.terms()
    scaled = scale_matrices((A0, *terms), cert.scaling)
    if cert.method == "pdlf-multiconvex":
        same = (len(cert.matrices) == len(scaled)
                and all(np.array_equal(a, b) for a, b in zip(cert.matrices, scaled, strict=True))
                and all(slo <= lo and hi <= shi for (lo, hi), (slo, shi)
                        in zip(emb.rate_box, cert.rate_box, strict=True))
                and (rigorous or cert.param_box == emb.theta_box))
    else:
        verts = [scaled[0] + sum(t * m for t, m in zip(v, scaled[1:], strict=True))
                 for v in itertools.product(*emb.theta_box)]
        same = cert.method == "quadratic" and len(verts) == len(cert.matrices) and all(
            np.array_equal(a, b) for a, b in zip(verts, cert.matrices, strict=True))
    name = "certificate matrices are those of the sub-box"
    link = VerificationReport.from_checks([Check(name, 0.0 if same else 1.0, 0.0, same)],
                                          rigorous=rigorous)
    if not (same and rigorous and cert.P):
        return link
    estimates = [c.value for c in cert.verify(rigorous=False).checks]
    with precision():
        values = exact_theta_values(sub.box, result.a_range)
        ops = BallOps(estimates)
        if cert.method == "pdlf-multiconvex":
            checks = lmi_checks(cert, ops, param_values=values)
        else:
            balls = [ops.mat(m) for m in scaled]
            verts = [_affine(ops, balls, v) for v in itertools.product(
                *[[vals[0], vals[-1]] for vals in values])]
            checks = lmi_checks(cert, ops, vertices=verts)
    exact = VerificationReport.from_checks(checks, rigorous=True)
    return VerificationReport.combine([("matrices", link), ("exact theta box", exact)])


def _affine(ops, terms, theta):
    out = terms[0]
    for t, m in zip(theta, terms[1:], strict=True):
        out = out + t * m
    return out


def verify_result(result: Any, rigorous: bool = True) -> VerificationReport:
    """Re-verify a :class:`~robustyaw.timevarying.certify.TimeVaryingResult` (module doc)."""
    boxes = [s.box for s in result.sub_boxes]
    parts = [("cover", VerificationReport.from_checks(
        [partition_check(result.box, boxes, "sub-boxes tile the actuator box")], rigorous=True))]
    for j, sub in enumerate(result.sub_boxes):
        rep = verify_sub_box(sub, rigorous)
        parts.append((f"sub-box {j}", VerificationReport.combine(
            [("LMIs", rep), ("its box", _about_its_box(result, sub, rigorous))])))
    report = VerificationReport.combine(parts)
    if result.verdict is not Verdict.CERTIFIED_STABLE:
        return VerificationReport.failure(
            f"verdict is {result.verdict.value!r}: nothing is claimed for the whole box"
            + ("" if report.passed else f" ({report.reason})"),
            rigorous=report.rigorous, checks=report.checks)
    return report

"""Assertions for users' own pytest suites: is a certificate valid?

They take a :class:`~robustyaw.analyses.certificate.LyapunovCertificate` (the message
then names each failing LMI) or any certified result of the package that has a
``certified`` flag and a ``verify()`` re-check, e.g. the
:class:`~robustyaw.timevarying.TimeVaryingResult` of
:func:`~robustyaw.timevarying.time_varying_certificate`: it counts as certified only
when the flag is set **and** ``verify()`` passes.

Examples
--------
>>> import numpy as np
>>> from robustyaw.analyses.lmi import quadratic_stability
>>> assert_certified(quadratic_stability([np.diag([-1.0, -2.0])]))
>>> assert_not_certified(quadratic_stability([np.diag([1.0, -2.0])]))
"""

from __future__ import annotations

from typing import Any

from robustyaw.analyses.certificate import LyapunovCertificate, SolverStatus

__all__ = ["assert_certified", "assert_not_certified"]


def _explain(cert: LyapunovCertificate) -> str:
    lines = [f"method {cert.method!r}, solver status {cert.status.value} ({cert.message})"]
    if not cert.P:
        lines.append("no decision variables stored (the solve returned none)")
        return "\n".join(lines)
    report = cert.verify()
    for c in report.failed:
        lines.append(f"LMI '{c.name}' fails by {c.violation:.3g} "
                     f"(worst eigenvalue {c.value:.6g}, bound {c.bound:.6g})")
    if report.passed:
        w = report.worst
        lines.append(f"all {len(report.checks)} LMIs pass; tightest '{w.name}' with margin "
                     f"{-w.violation:.3g}")
    return "\n".join(lines)


def _check_type(cert) -> None:
    if isinstance(cert, LyapunovCertificate):
        return
    if not (hasattr(cert, "certified") and callable(getattr(cert, "verify", None))):
        raise TypeError("`cert` must be a LyapunovCertificate or a certified result with "
                        f"`certified` and `verify()`, got {type(cert).__name__}")


def _result_text(cert) -> str:
    summary = getattr(cert, "summary", None)
    return summary() if callable(summary) else repr(cert)


def assert_certified(cert: Any) -> None:
    """Raise ``AssertionError`` unless ``cert`` is certified and its ``verify()`` passes.

    For a ``LyapunovCertificate`` (certified: OPTIMAL and verify() passed) the message
    names each failing LMI and by how much it fails, or the solver status when that is
    what failed; for another result it gives the failed check or the result's summary.

    Raises
    ------
    TypeError
        When ``cert`` is neither a ``LyapunovCertificate`` nor a result with
        ``certified`` and ``verify()``.
    """
    _check_type(cert)
    if isinstance(cert, LyapunovCertificate):
        if not cert.certified:
            why = ("solver status is not OPTIMAL" if cert.status is not SolverStatus.OPTIMAL
                   else "verification failed")
            raise AssertionError(f"certificate is not valid: {why}\n{_explain(cert)}")
        return
    if not bool(cert.certified):
        raise AssertionError(f"result is not certified\n{_result_text(cert)}")
    report = cert.verify()
    if not bool(report):
        raise AssertionError(f"result claims to be certified but its verify() fails: "
                             f"{report}\n{_result_text(cert)}")


def assert_not_certified(cert: Any) -> None:
    """Raise ``AssertionError`` if ``cert`` is certified (for a ``LyapunovCertificate``
    the message gives its tightest LMI)."""
    _check_type(cert)
    if isinstance(cert, LyapunovCertificate):
        if cert.certified:
            raise AssertionError(f"certificate is unexpectedly valid\n{_explain(cert)}")
        return
    if bool(cert.certified) and bool(cert.verify()):
        raise AssertionError(f"result is unexpectedly certified\n{_result_text(cert)}")

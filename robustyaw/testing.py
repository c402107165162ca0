"""Assertions for users' own pytest suites: is a Lyapunov certificate valid?

Examples
--------
>>> import numpy as np
>>> from robustyaw.analyses.lmi import quadratic_stability
>>> assert_certified(quadratic_stability([np.diag([-1.0, -2.0])]))
>>> assert_not_certified(quadratic_stability([np.diag([1.0, -2.0])]))
"""

from __future__ import annotations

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
    if not isinstance(cert, LyapunovCertificate):
        raise TypeError(f"`cert` must be a LyapunovCertificate, got {type(cert).__name__}")


def assert_certified(cert: LyapunovCertificate) -> None:
    """Raise ``AssertionError`` unless ``cert.certified`` (OPTIMAL and verify() passed).

    The message names each failing LMI and by how much it fails, or the solver
    status when that is what failed.
    """
    _check_type(cert)
    if not cert.certified:
        why = ("solver status is not OPTIMAL" if cert.status is not SolverStatus.OPTIMAL
               else "verification failed")
        raise AssertionError(f"certificate is not valid: {why}\n{_explain(cert)}")


def assert_not_certified(cert: LyapunovCertificate) -> None:
    """Raise ``AssertionError`` if ``cert.certified``; the message gives its tightest LMI."""
    _check_type(cert)
    if cert.certified:
        raise AssertionError(f"certificate is unexpectedly valid\n{_explain(cert)}")

"""Re-check of an :class:`~robustyaw.timevarying.envelope.EnvelopeCertificate` against a claim.

The verifier trusts nothing the search computed except as a statement to check:

1. the certificate's claim covers the claim it is used for (box containing it, equal
   window, gains, initial state and vehicle polynomials, an a band at least as wide);
2. its sub-boxes tile its box exactly (rational arithmetic);
3. ``eps > 0`` and ``margin > 0``; the weight ``P = T'T`` is positive definite;
4. every stored log-norm bound ``mu`` satisfies ``A'P + PA <= 2 (mu - eps) P`` at the 16
   vertices of each sub-box and segment (proven in balls with ``rigorous``);
5. the bounds recomputed from the tiling, the weight and ``mu`` (the Taylor model, its
   proven defect and the Gronwall remainder of :mod:`robustyaw.timevarying.envelope_core`;
   with ``rigorous`` the norms of the weight and ``exp(mu h)`` are enclosed in balls) are
   at most the stated bounds, per sub-box and on every step of the envelope.
"""

from __future__ import annotations

import numpy as np

from robustyaw.analyses.balls import precision, proven_definite
from robustyaw.analyses.verification import Check, VerificationReport, partition_check
from robustyaw.timevarying import envelope_core as core
from robustyaw.timevarying.envelope_checks import mu_check, weight_norms
from robustyaw.timevarying.envelope_modal import metzler_check, modal_data
from robustyaw.timevarying.envelope_weight import exp_upper

__all__ = ["verify_envelope"]

MAX_STEPS = 20_000
MAX_BOXES = 100_000


def _structure(cert) -> str:
    """Empty when the arrays have consistent shapes and the settings are valid."""
    n_seg, per, degree, samples = cert.grid
    if not (1 <= n_seg and 1 <= per and n_seg * per <= MAX_STEPS and 8 <= degree <= 40
            and 2 <= samples <= 64):
        return f"grid {cert.grid} out of range"
    B = len(cert.boxes)
    if not 1 <= B <= MAX_BOXES or cert.boxes.shape != (B, 3, 2):
        return f"boxes of shape {cert.boxes.shape}"
    shapes = {"mu": (B, n_seg), "bounds": (B, 3), "envelope": (2, n_seg * per),
              "weight": (5, 5), "modal": (B, 5, 5), "blocks": (B, 5), "metzler": (B, n_seg, 5, 5)}
    for name, shape in shapes.items():
        arr = getattr(cert, name)
        if arr.shape != shape:
            return f"`{name}` has shape {arr.shape}, expected {shape}"
        if not np.all(np.isfinite(arr)):
            return f"`{name}` holds non-finite numbers"
    if cert.blocks.dtype.kind not in "iu" or cert.blocks.min() < 0 or cert.blocks.max() > 4:
        return "`blocks` must be integers 0 to 4"
    if np.any(np.abs(np.linalg.det(cert.modal)) < 1e-300):
        return "a modal basis is singular"
    return ""


def verify_envelope(cert, claim, rigorous: bool) -> VerificationReport:
    """See the module docstring; truthy only when every check passes."""
    from robustyaw.timevarying.envelope import EnvelopeStatus, make_grid

    if cert.status is not EnvelopeStatus.CERTIFIED:
        return VerificationReport.failure(f"not certified: {cert.reason}", rigorous=rigorous)
    problem = _structure(cert)
    if problem:
        return VerificationReport.failure(f"malformed certificate: {problem}", rigorous=rigorous)
    target = cert.claim if claim is None else claim
    checks = target.covered_by(cert.claim)
    checks.append(Check("eps > 0", -cert.eps, 0.0, bool(cert.eps > 0)) if cert.eps > 0
                  else Check("eps > 0", 1.0, 0.0, False))
    checks.append(Check("margin > 0", -cert.margin, 0.0, True) if cert.margin > 0
                  else Check("margin > 0", 1.0, 0.0, False))
    checks.append(partition_check(cert.claim.box, cert.boxes.tolist(), "sub-boxes tile the box"))
    if not all(c.passed for c in checks):
        return VerificationReport.from_checks(checks, rigorous=rigorous)
    T = cert.weight
    lmin = float(np.linalg.eigvalsh(T.T @ T)[0])
    if rigorous:
        import flint

        with precision():
            Tb = flint.arb_mat(T.tolist())
            pd = proven_definite(Tb.transpose() * Tb)
        checks.append(Check("P = T'T > 0 (balls)", 0.0 if pd else 1.0, 0.0, pd))
    else:
        checks.append(Check.at_most("P = T'T > 0", -lmin, -1e-300))
    if not checks[-1].passed:
        return VerificationReport.from_checks(checks, rigorous=rigorous)
    kp, kd = cert.claim.gains
    grid = make_grid(cert.claim, cert.grid)
    boxes = core.make_boxes(cert.boxes)
    worst, failed = mu_check(kp, kd, boxes, T, grid.a_lo, grid.a_hi, cert.mu, cert.eps,
                             rigorous)
    if rigorous:
        ok = failed is None
        checks.append(Check("log-norm bounds at every vertex (balls)",
                            min(worst, 0.0) if ok else max(worst, 1.0), 0.0, ok))
    else:
        checks.append(Check.at_most("log-norm bounds at every vertex", worst, 0.0))
    if not checks[-1].passed:
        return VerificationReport.from_checks(checks, rigorous=rigorous)
    mworst = metzler_check(kp, kd, boxes, cert.modal, cert.blocks, grid.a_lo, grid.a_hi,
                           cert.metzler, rigorous)
    checks.append(Check.at_most("comparison-system bounds at every vertex"
                                + (" (balls)" if rigorous else ""), mworst, 0.0))
    if not checks[-1].passed:
        return VerificationReport.from_checks(checks, rigorous=rigorous)
    modal = modal_data(cert.modal, cert.blocks, cert.metzler, grid, rigorous)
    norms = weight_norms(kp, kd, boxes, T, rigorous)
    phi = exp_upper(cert.mu[:, grid.segment] * grid.h_up[None, :]) if rigorous else None
    z0 = np.array([cert.claim.x0[0], cert.claim.x0[1], 0.0, 0.0, 0.0])
    _, _, degree, samples = cert.grid
    with np.errstate(over="ignore", invalid="ignore"):
        out = core.propagate(kp, kd, z0, grid, boxes, norms, cert.mu, degree=degree,
                             samples=samples, modal=modal, phi_table=phi)
    rec = np.stack([out["delta"].max(axis=1), out["rate"].max(axis=1), out["psi_t1"]], axis=1)
    env = np.stack([out["delta"].max(axis=0), out["rate"].max(axis=0)])
    with np.errstate(divide="ignore", invalid="ignore"):
        excess = float(np.nan_to_num((rec / cert.bounds).max(), nan=np.inf)) - 1.0
        env_excess = float(np.nan_to_num((env / cert.envelope).max(), nan=np.inf)) - 1.0
    checks.append(Check.at_most("recomputed sub-box bounds <= stated", excess, 0.0))
    checks.append(Check.at_most("recomputed envelope <= stated", env_excess, 0.0))
    return VerificationReport.from_checks(checks, rigorous=rigorous)

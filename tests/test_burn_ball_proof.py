"""The ball proof of a finite-burn certificate on certificates that differ from the stored
one where the stored one is symmetric: the sign of ``a'`` at the worst vertex, and a
state scaling with ``t2, t3, t4 != 1`` (targets of the ``claims-balls`` mutation profile,
see docs/mutation.md).

No LMI is solved: the certificate is the finite burn stored in
``tests/data/claims_certificates.json``, changed legitimately (a congruence) or forged.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from robustyaw.timevarying.burn_balls import verify_burn_rigorous
from robustyaw.timevarying.finite_burn import FiniteBurnCertificate

DATA = json.loads((Path(__file__).parent / "data" / "claims_certificates.json").read_text())


def burn() -> FiniteBurnCertificate:
    return FiniteBurnCertificate.from_dict(DATA["small_finite_burn"])


def _values(report, marker: str) -> dict[str, float]:
    return {c.name.split(":")[0]: c.value for c in report.checks if marker in c.name}


def rescaled(fb: FiniteBurnCertificate, d) -> FiniteBurnCertificate:
    """The same certificate in the state scaling ``t d`` (``d >= 1``).

    With ``s = z / t`` the stored coordinates and ``s' = s / d``, ``V = s'(D P D)s'``: every
    Lyapunov matrix (``Q0``, ``Q``) and curvature slack (``M``) becomes ``D X D`` and the
    scaled dynamics ``D^-1 A D``, so each derivative LMI is the congruence ``D X D`` of
    the stored one (negative definite with a margin at least ``min(d)^2`` times the
    stored margin, hence valid for ``d >= 1``), and the growth and peak bounds are the
    same numbers (Boyd et al., *Linear Matrix Inequalities in System and Control Theory*,
    SIAM, 1994, section 2.1: congruence preserves definiteness).
    """
    D = np.asarray(d, dtype=float)
    dd = D[:, None] * D[None, :]

    def part(p):
        return dataclasses.replace(p, Q0=p.Q0 * dd, Q=p.Q * dd, M=p.M * dd)

    return dataclasses.replace(fb, scaling=fb.scaling * D, growth=part(fb.growth),
                               peak=part(fb.peak))


@pytest.mark.parametrize("d", [(1.0, 1.0, 1.25, 1.5, 2.0), (1.0, 1.0, 2.0, 1.5, 3.0)])
def test_ball_proof_under_another_state_scaling(d):
    """A valid certificate whose scaling has ``t2, t3, t4`` distinct and not 1 (the stored
    one has ``t2 = t3 = t4 = 1``): the ball proof passes, its bounds equal the float
    recomputation and the stored certificate's bounds (scaling-invariant, above) to 1e-12,
    and its LMI margins agree with the float re-check to 1e-3.  A wrong scaled input
    vector ``B`` (``kd t4`` for ``kd / t4``) or output vector ``c`` (``t3`` for ``t2``)
    changes the LMI or the peak bound."""
    fb = burn()
    stored = _values(verify_burn_rigorous(fb), "bound proven in ball arithmetic")
    cert = rescaled(fb, d)
    assert not np.array_equal(cert.scaling[2:], fb.scaling[2:])
    balls = verify_burn_rigorous(cert)
    assert balls and balls.rigorous
    assert cert.verify(rigorous=True)
    floats = cert._verify_float()
    proven = _values(balls, "bound proven in ball arithmetic")
    recomputed = _values(floats, "recomputed bound")
    assert proven.keys() == recomputed.keys() == stored.keys() == {"growth", "peak"}
    for kind in proven:
        assert proven[kind] == pytest.approx(recomputed[kind], rel=1e-12), kind
        assert proven[kind] == pytest.approx(stored[kind], rel=1e-12), kind
    lmi_balls, lmi_floats = _values(balls, "dV/dt"), _values(floats, "dV/dt")
    for kind in ("growth", "peak"):
        assert lmi_floats[kind] < 0
        assert lmi_balls[kind] == pytest.approx(lmi_floats[kind], rel=1e-3), kind


@pytest.mark.parametrize("kind", ["growth", "peak"])
def test_ball_proof_checks_the_falling_rate(kind):
    """The stored certificate's worst vertex is at the falling rate ``a' = -a_rate``: its
    margin there is about 6 % smaller than at ``+a_rate`` (growth 6.80e-8 against
    7.21e-8, peak 1.018e-7 against 1.082e-7, the LMI evaluated at one sign).  A margin
    ``eps / 2`` 3 % beyond the one the float re-check (independent numpy code) finds
    holds at ``+a_rate`` and fails at ``-a_rate``: the ball proof alone and
    ``verify(rigorous=True)`` must reject it, naming that part's derivative LMI (the
    peak's margin is also beyond the growth LMI's, which fails at both signs)."""
    fb = burn()
    floats = _values(fb._verify_float(), "dV/dt")
    forged = dataclasses.replace(fb, eps=-2.0 * floats[kind] * 1.03)
    rep = verify_burn_rigorous(forged)
    assert not rep and rep.rigorous
    failed = [c for c in rep.checks if not c.passed]
    assert any(c.name.startswith(f"{kind}: dV/dt") for c in failed), failed
    assert all(c.value > c.bound for c in failed)
    assert not forged.verify(rigorous=True)
    balls = _values(verify_burn_rigorous(fb), "dV/dt")
    assert balls[kind] == pytest.approx(floats[kind], rel=1e-3)

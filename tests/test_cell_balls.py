"""Ball-arithmetic re-check of gain-cell certificates (robustyaw.timevarying.cell_balls).

Independent references: the float check of the same certificate, eigenvalues of the
closed-loop matrices of the exact vertex members, and tampered certificates.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.timevarying.cell_balls import ball_cell_matrix, verify_cell_rigorous
from robustyaw.timevarying.cell_geometry import Coordinates, cell_matrix
from robustyaw.timevarying.gain_cell import certify_cell

BOX = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))      # the paper's actuator box
A_RANGE, A_RATE = (-2.791, -1.003), 23.63


#: A small box where every LMI variant certifies the cell (2, 2.2) x (1, 1.1).
SMALL = ((0.001, 0.002), (0.02, 0.022), (0.35, 0.4))


@pytest.fixture(scope="module", params=[
    dict(cell=((2.0, 3.0), (1.0, 1.5)), box=BOX, n_pieces=1),
    dict(cell=((2.0, 3.0), (1.0, 1.5)), box=BOX, n_pieces=2),
    dict(cell=((2.0, 2.2), (1.0, 1.1)), box=SMALL, n_pieces=0),
    dict(cell=((2.0, 2.2), (1.0, 1.1)), box=BOX, n_pieces=1,
         coordinates=Coordinates.TRACKING),
    dict(cell=((2.0, 2.2), (1.0, 1.1)), box=SMALL, n_pieces=1,
         coordinates=Coordinates.CASCADE),
], ids=["natural-1-piece", "natural-2-pieces", "quadratic", "tracking", "cascade"])
def cert(request):
    kw = dict(request.param)
    c = certify_cell(*kw.pop("cell"), kw.pop("box"), A_RANGE, A_RATE, **kw)
    assert c.certified          # each variant certifies its cell (measured when written)
    return c


def _lmi_values(report):
    return [ch.value for ch in report.checks if "dV/dt" in ch.name or "P > 0" in ch.name]


def test_certificates_the_float_check_accepts_are_proven_in_balls(cert):
    report = verify_cell_rigorous(cert)
    assert report and report.rigorous
    assert all(ch.passed and ch.value <= ch.bound for ch in report.checks)


def test_tampered_certificates_are_rejected(cert):
    for bad in (dataclasses.replace(cert, Q0=-cert.Q0),                 # P negated
                dataclasses.replace(cert, kp=(2.0, 30.0)),               # cell enlarged
                dataclasses.replace(cert, box=(cert.box[0], cert.box[1], (0.001, 0.4))),
                dataclasses.replace(cert, a_rate=1e4 if cert.a_rate else 1.0)):
        if bad.a_rate != cert.a_rate and cert.method.value == "quadratic":
            continue                       # the quadratic test holds for any rate of a
        assert not verify_cell_rigorous(bad)


def test_a_check_at_the_margin_is_decided_by_the_proof_not_the_float_estimate(cert):
    """Raising eps to just above the float check's worst margin makes the float check
    fail; the rigorous check must then fail too (it never accepts what floats reject),
    and at eps just below it both pass (rounding is far below the margin)."""
    worst = max(_lmi_values(cert.verify()))                   # <= -eps/2
    tight = dataclasses.replace(cert, eps=-2.0 * worst * (1 + 1e-9))
    assert not tight.verify() and not verify_cell_rigorous(tight)
    loose = dataclasses.replace(cert, eps=-2.0 * worst * (1 - 1e-6))
    assert loose.verify() and verify_cell_rigorous(loose)


def test_ball_matrices_enclose_the_float_ones_and_the_member_eigenvalues():
    rng = np.random.default_rng(5)
    for _ in range(20):
        kp, kd = rng.uniform(0.5, 5.0), rng.uniform(0.1, 2.0)
        t1, t2, z, a = (rng.uniform(0.001, 0.01), rng.uniform(0.01, 0.03),
                        rng.uniform(0.1, 0.4), rng.uniform(*A_RANGE))
        qn = (kp, kd, 1 / t1, 1 / t2, z)
        m = ball_cell_matrix(qn, a, Coordinates.NATURAL)
        ref = cell_matrix(qn, a, Coordinates.NATURAL)
        for i in range(5):
            for j in range(5):
                assert m[i, j].contains(float(ref[i, j])) or abs(
                    float(m[i, j].mid()) - ref[i, j]) <= 1e-12 * (1 + abs(ref[i, j]))
        # same spectrum as the physical closed loop (a similarity of the state)
        mid = np.array([[float(m[i, j].mid()) for j in range(5)] for i in range(5)])
        ev = np.sort_complex(np.linalg.eigvals(mid))
        phys = np.sort_complex(np.linalg.eigvals(closed_loop_matrix(t1, t2, z, a, kp, kd)))
        assert np.allclose(ev, phys, rtol=1e-8, atol=1e-8)

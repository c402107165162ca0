"""Cascade polytopic embedding of the yaw loop (robustyaw.timevarying.embedding).

Source of the loop: the paper's eqs. 11, 14, 17 as restated in
/work/shared/paper/MODEL.md section 3: p(s) = s^2 D(s) - a (Kp + Kd s),
D(s) = (tau1 s + 1)(tau2^2 s^2 + 2 zeta tau2 s + 1). Scenario box and a range
(-2.791, -1.003) over t in [0.3, 0.7] s: /work/shared/ANCHORS.md.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.polynomials import roots
from robustyaw.errors import ModelError
from robustyaw.family.frozen import characteristic_coefficients, closed_loop_matrix
from robustyaw.model.vehicle import Vehicle
from robustyaw.timevarying.embedding import (
    YawEmbedding,
    cascade_matrix,
    cascade_terms,
    theta_box,
    theta_of,
)

BOX = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))
A_RANGE = Vehicle.paper().coefficient_range("a_psidelta", (0.3, 0.7))


def test_a_range_matches_anchor():
    # ANCHORS.md: a_psidelta in [-2.791, -1.003] over t in [0.3, 0.7] s
    assert A_RANGE[0] == pytest.approx(-2.791, abs=1e-3)
    assert A_RANGE[1] == pytest.approx(-1.003, abs=1e-3)


def _sorted(ev):
    ev = np.asarray(ev)
    return ev[np.lexsort((ev.imag, ev.real))]


@settings(max_examples=40, deadline=None)
@given(
    u=st.tuples(*[st.floats(0, 1) for _ in range(4)]),
    kp=st.floats(0.1, 70.0),
    kd=st.floats(0.0, 3.0),
)
def test_eigenvalues_equal_characteristic_roots(u, kp, kd):
    # same closed loop, different realisation: eig(A_cascade) = roots of p(s)
    (l1, h1), (l2, h2), (l3, h3) = BOX
    tau1, tau2, zeta = l1 + u[0] * (h1 - l1), l2 + u[1] * (h2 - l2), l3 + u[2] * (h3 - l3)
    a = A_RANGE[0] + u[3] * (A_RANGE[1] - A_RANGE[0])
    A = cascade_matrix(tau1, tau2, zeta, a, kp, kd)
    p0, p1, p2 = characteristic_coefficients(tau1, tau2, zeta, a)
    p = p0 + kp * p1 + kd * p2
    r = roots(p / p[0])
    ev = np.linalg.eigvals(A)
    scale = np.abs(r).max()
    assert np.allclose(_sorted(ev), _sorted(r), atol=1e-6 * scale)
    # and the family's (psi, psi', delta, delta', delta'') realisation
    ev2 = np.linalg.eigvals(closed_loop_matrix(tau1, tau2, zeta, a, kp, kd))
    assert np.allclose(_sorted(ev), _sorted(ev2), atol=1e-6 * scale)


def test_affine_in_theta():
    A0, terms = cascade_terms(5.0, 1.0)
    th = theta_of(0.004, 0.02, 0.3, -1.5)
    A = A0 + sum(t * m for t, m in zip(th, terms, strict=True))
    assert np.allclose(A, cascade_matrix(0.004, 0.02, 0.3, -1.5, 5.0, 1.0))


@settings(max_examples=50, deadline=None)
@given(u=st.tuples(*[st.floats(0, 1) for _ in range(4)]))
def test_theta_box_contains_every_physical_point(u):
    tb = theta_box(*BOX, A_RANGE)
    (l1, h1), (l2, h2), (l3, h3) = BOX
    pt = (l1 + u[0] * (h1 - l1), l2 + u[1] * (h2 - l2), l3 + u[2] * (h3 - l3),
          A_RANGE[0] + u[3] * (A_RANGE[1] - A_RANGE[0]))
    th = theta_of(*pt)
    for x, (lo, hi) in zip(th, tb, strict=True):
        tol = 1e-12 * max(abs(lo), abs(hi))
        assert lo - tol <= x <= hi + tol


def test_overbounding_vertex_outside_physical_damping():
    # 1/tau2^2 and 2 zeta/tau2 boxed independently: the vertex (1e4, 6.67) is a
    # second-order stage with w = 100 rad/s and damping 6.67/(2*100) = 0.033 < 0.1.
    tb = theta_box(*BOX, A_RANGE)
    w = np.sqrt(tb[1][1])
    zeta_equiv = tb[2][0] / (2 * w)
    assert w == pytest.approx(100.0)
    assert zeta_equiv == pytest.approx(0.0333, abs=1e-3)
    assert zeta_equiv < BOX[2][0]


def test_vertices_and_scaling():
    emb = YawEmbedding(5.0, 1.0, *BOX, A_RANGE, 23.6)
    V = emb.vertices(scaled=False)
    Vs = emb.vertices()
    t = emb.scaling
    assert len(V) == 16
    # similarity: same eigenvalues, smaller spread of entries
    for a, b in zip(V, Vs, strict=True):
        assert np.allclose(np.diag(t) @ b @ np.diag(1 / t), a)
    assert np.abs(Vs[0][Vs[0] != 0]).max() / np.abs(Vs[0][Vs[0] != 0]).min() < \
        np.abs(V[0][V[0] != 0]).max() / np.abs(V[0][V[0] != 0]).min()
    # physical corners are members: they are in the convex hull's theta box
    tb = emb.theta_box
    for corner in itertools.product(*BOX, A_RANGE):
        th = theta_of(*corner)
        assert all(lo - 1e-9 <= x <= hi + 1e-9 for x, (lo, hi) in zip(th, tb, strict=True))
    assert emb.physical_vertices().shape == (16, 5, 5)
    assert emb.rate_box == ((0.0, 0.0),) * 3 + ((-23.6, 23.6),)


def test_validation_names_parameter():
    with pytest.raises(ModelError, match="`tau2"):
        YawEmbedding(1.0, 1.0, (0.001, 0.01), (0.03, 0.01), (0.1, 0.4), A_RANGE)
    with pytest.raises(ModelError, match="`a_rate`"):
        YawEmbedding(1.0, 1.0, *BOX, A_RANGE, -1.0)
    with pytest.raises(ModelError, match="`kp`"):
        cascade_terms(float("nan"), 1.0)

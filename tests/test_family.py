"""Frozen-time family builder: polynomials, state matrices and python-control members agree."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw import ModelError, Vehicle, actuator_samples, build_family
from robustyaw.analyses.polynomials import hurwitz_stable, roots
from robustyaw.family.frozen import characteristic_coefficients, closed_loop_matrix

BOX = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))


def test_family_shapes_and_vectorised_polynomials():
    fam = build_family(
        Vehicle.paper(), np.linspace(0.3, 0.7, 17), actuator_samples(*BOX, "grid", 5)
    )
    assert fam.shape == (17, 125)
    polys = fam.polynomials(np.array([1.0, 2.0]), np.array([0.1, 0.2]))
    assert polys.shape == (2, 17, 125, 6)
    assert not fam.p0.flags.writeable


def test_eigenvalues_of_state_matrices_equal_polynomial_roots():
    fam = build_family(Vehicle.paper(), [0.3, 0.6], actuator_samples(*BOX, "vertices"))
    A = fam.state_matrices(1.33, 0.2)
    eig = np.sort_complex(np.linalg.eigvals(A))
    rts = np.sort_complex(roots(fam.polynomials(1.33, 0.2)))
    assert np.allclose(eig, rts, rtol=1e-6, atol=1e-8)


def test_python_control_member_matches_arrays():
    fam = build_family(Vehicle.paper(), [0.6], [[0.001, 0.02, 0.4]])
    ss = fam.state_space(0, 0, 1.33, 0.2)
    assert np.allclose(
        np.sort_complex(ss.poles()), np.sort_complex(roots(fam.polynomials(1.33, 0.2)[0, 0]))
    )
    # closing the loop on the open-loop plant with python-control gives the same poles
    import control

    plant = fam.transfer_function(0, 0)  # u_c -> psi
    pd = control.tf([0.2, 1.33], [1.0])
    cl = control.feedback(plant, pd, sign=+1)  # u_c = +(Kp psi + Kd psi')
    assert np.allclose(np.sort_complex(cl.poles()), np.sort_complex(ss.poles()), rtol=1e-6)


@settings(max_examples=50, deadline=None)
@given(
    st.floats(0.001, 0.01),
    st.floats(0.01, 0.03),
    st.floats(0.1, 0.4),
    st.floats(-2.8, -1.0),
    st.floats(0.0, 70.0),
    st.floats(0.0, 3.0),
)
def test_hurwitz_equals_eigenvalue_test(t1, t2, z, a, kp, kd):
    p0, p1, p2 = characteristic_coefficients(t1, t2, z, a)
    p = p0 + kp * p1 + kd * p2
    eig = np.linalg.eigvals(closed_loop_matrix(t1, t2, z, a, kp, kd))
    margin = np.max(eig.real)
    if abs(margin) > 1e-6:
        assert bool(hurwitz_stable(p)) == (margin < 0)


def test_invalid_inputs_are_named():
    with pytest.raises(ModelError, match="`tau1`"):
        characteristic_coefficients(-0.001, 0.02, 0.4, -1.0)
    with pytest.raises(ModelError, match="`zeta`"):
        characteristic_coefficients(0.001, 0.02, float("nan"), -1.0)
    with pytest.raises(ModelError, match="`times`"):
        build_family(Vehicle.paper(), [0.1], [[0.001, 0.02, 0.4]])
    with pytest.raises(ModelError, match="`tau2` is inverted"):
        actuator_samples((0.001, 0.01), (0.03, 0.01), (0.1, 0.4))
    with pytest.raises(ModelError, match="`params`"):
        build_family(Vehicle.paper(), [0.3], [[0.001, 0.02]])

"""Steering-machine models against the paper's published roots (section 3)."""

import numpy as np
import pytest

from robustyaw import DetailedSteeringMachine, ModelError, ReducedSteeringMachine
from robustyaw.model.actuator import PUBLISHED_ROOTS


def _sig(x, digits=4):
    return float(f"{x:.{digits}g}")


def test_open_loop_roots_match_published_to_4_significant_digits():
    # Paper section 3 (roots of eq. 8): -388.889 +- 1620.66i, -100 (double), -10 +- 99.499i.
    roots = np.sort_complex(DetailedSteeringMachine().open_loop_roots())
    expected = np.sort_complex(np.array([
        -388.889 + 1620.66j, -388.889 - 1620.66j, -100.0, -100.0, -10 + 99.499j, -10 - 99.499j]))
    for r, e in zip(roots, expected, strict=True):
        assert _sig(r.real) == _sig(e.real)
        assert _sig(r.imag) == _sig(e.imag) or abs(r.imag) < 1e-3 > abs(e.imag)


def test_closed_loop_roots_against_published_with_stated_differences():
    # Paper section 3 (roots of eq. 9):
    # -388.889 +- 1621i, -102.387, -97.615, -9.999 +- 99.527i.
    # With the inferred loop term L = -1e-3 (see DetailedSteeringMachine's docstring) the
    # double root splits into two real roots like the paper's, and every root agrees with
    # the published one to within 0.05 % of its magnitude; the residual is explained there.
    ours = np.sort_complex(DetailedSteeringMachine().closed_loop_roots())
    pub = np.sort_complex(np.array(PUBLISHED_ROOTS["closed_loop"]))
    assert np.all(np.abs(ours.imag[2:4]) < 1e-9)  # two real roots near -100
    rel = np.abs(ours - pub) / np.abs(pub)
    assert rel.max() < 5e-4
    # the opposite sign of feedback would turn the double root into a complex pair:
    neg = np.sort_complex(DetailedSteeringMachine(feedback_sign=-1).closed_loop_roots())
    assert np.abs(neg.imag[2:4]).min() > 1.0


def test_loop_gain_of_scanned_k4_leaves_roots_unmoved():
    # MODEL.md: k4 = 2000 gives a loop gain 2e-7, which leaves the closed-loop roots
    # at the open-loop ones.
    sm = DetailedSteeringMachine(k4=2000.0)
    assert sm.loop_gain == pytest.approx(-2e-7)
    ol = np.sort_complex(sm.open_loop_roots())
    cl = np.sort_complex(sm.closed_loop_roots())
    assert np.abs(cl - ol).max() < 0.05


def test_state_space_eigenvalues_equal_characteristic_roots():
    sm = DetailedSteeringMachine()
    for closed in (False, True):
        eig = np.sort_complex(np.linalg.eigvals(sm.state_space(closed).A))
        ref = np.sort_complex(sm.closed_loop_roots() if closed else sm.open_loop_roots())
        assert np.allclose(eig, ref, rtol=1e-6)


def test_reduced_model_is_the_corner_of_the_box_and_approximates_at_low_frequency():
    # MODEL.md: dropping the rod and spool stages gives tau1 = 0.01, tau2 = 0.01, zeta = 0.1.
    red = DetailedSteeringMachine().reduced()
    assert (red.tau1, red.tau2, red.zeta) == pytest.approx((0.01, 0.01, 0.1))
    err = DetailedSteeringMachine().approximation_error(10.0)
    # the dropped spool lag T3 = 0.01 s alone costs atan(0.1) = 5.7 deg of phase at 10 rad/s
    assert err["max_phase_error_deg"] == pytest.approx(np.degrees(np.arctan(0.1)), rel=0.05)
    assert DetailedSteeringMachine().approximation_error(1.0)["max_relative_error"] < 0.02


def test_reduced_tf_dc_gain_and_poles():
    red = ReducedSteeringMachine(0.001, 0.02, 0.4)
    assert float(red.transfer_function().dcgain()) == pytest.approx(1.0)
    poles = np.sort_complex(red.poles())
    assert poles[0].real == pytest.approx(-1000.0)
    assert np.abs(poles[1:]).tolist() == pytest.approx([50.0, 50.0])


@pytest.mark.parametrize("name", ["tau1", "tau2", "zeta"])
def test_non_positive_parameters_rejected(name):
    kw = {"tau1": 0.01, "tau2": 0.01, "zeta": 0.1, name: 0.0}
    with pytest.raises(ModelError, match=f"`{name}`"):
        ReducedSteeringMachine(**kw)
    with pytest.raises(ModelError, match=f"`{name}`"):
        ReducedSteeringMachine(**{**kw, name: float("nan")})

"""Certified maps of a plane of two parameters at fixed gains (robustyaw.region.parameter_map).

References: the Routh-Hurwitz condition of a cubic s^3 + a2 s^2 + a1 s + a0 (a2 a1 > a0,
all coefficients positive; e.g. Ogata, Modern Control Engineering, section 5-6), and
eigenvalues of the yaw loop's closed-loop matrices (independent of the engine).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robustyaw.errors import ModelError, RegionError
from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily
from robustyaw.model.published import PAPER_GAINS
from robustyaw.model.scenario import Scenario
from robustyaw.region.parameter_map import parameter_map
from robustyaw.region.yaw_oracle import YawOracle

#: s^3 + a s^2 + b s + 1 with a, b > 0 is Hurwitz exactly when a b > 1 (Routh).
CUBIC = ParametricFamily(["1", "a", "b", "1"], params={"a": (0.5, 3.0), "b": (0.5, 3.0)})


@pytest.fixture(scope="module")
def cubic_map():
    return parameter_map(CUBIC, "a", "b", grid=(8, 8), max_depth=3)


def test_cubic_map_is_sound_and_tight_against_the_routh_condition(cubic_map):
    c = cubic_map.cells
    assert c.shape[0] > 0
    # a b is increasing in both: a cell is all-stable iff its lower corner has a b > 1
    assert np.all(c[:, 0] * c[:, 2] > 1.0)
    # exact area of {a b > 1} in [0.5, 3]^2: the integral of 3 - max(0.5, 1/a) over a,
    # i.e. int_0.5^2 (3 - 1/a) da + 2.5 = 7 - ln 4
    exact = 7.0 - np.log(4.0)
    assert cubic_map.area <= exact
    assert cubic_map.area >= 0.93 * exact
    # cells with a counter-example hold it, and it violates the Routh condition
    w = cubic_map.witnesses
    assert w.shape[0] == cubic_map.unstable.shape[0] > 0
    assert np.all(w[:, 0] * w[:, 1] <= 1.0)
    u = cubic_map.unstable
    assert np.all((u[:, 0] <= w[:, 0]) & (w[:, 0] <= u[:, 1]) & (u[:, 2] <= w[:, 1])
                  & (w[:, 1] <= u[:, 3]))


def test_verify_passes_and_rejects_a_certificate_for_another_box(cubic_map):
    assert cubic_map.verify()
    assert cubic_map.verify(rigorous=True)
    # a cell enlarged towards the unstable corner: its stored box no longer matches
    cells = cubic_map.cells.copy()
    cells[0, 0] = 0.5
    cells[0, 2] = 0.5
    assert not dataclasses.replace(cubic_map, cells=cells).verify()
    # the same cells claimed for other gains (a family with gain terms)
    assert not dataclasses.replace(cubic_map, gains=np.array([1.0, 0.0])).verify()
    # nothing certified is not a pass
    empty = dataclasses.replace(cubic_map, cells=np.zeros((0, 4)))
    assert not empty.verify()


def test_yaw_actuator_map_at_the_paper_gains_is_sound_and_tight_by_eigenvalues():
    """Which (tau1, zeta) steering machines do the paper's gains tolerate, with tau2
    and a_psidelta over the paper's ranges? Polynomial dependence (tau1 tau2^2)."""
    sc = Scenario.paper()
    fam = YawFamily((0.001, 0.2), sc.tau2, (0.005, 0.9), sc.b_range)
    m = parameter_map(fam, "tau1", "zeta", PAPER_GAINS, grid=(8, 8), max_depth=2,
                      oracle=YawOracle(fam))
    assert m.verify(rigorous=True)
    assert m.unstable.shape[0] > 0 and m.cells.shape[0] > 0
    rng = np.random.default_rng(3)
    idx = rng.integers(0, m.cells.shape[0], 400)
    c = m.cells[idx]
    t1, z = rng.uniform(c[:, 0], c[:, 1]), rng.uniform(c[:, 2], c[:, 3])
    t2, b = rng.uniform(*sc.tau2, 400), rng.uniform(*sc.b_range, 400)
    A = closed_loop_matrix(t1, t2, z, -b, *PAPER_GAINS)
    assert np.linalg.eigvals(A).real.max() < 0
    # every counter-example is unstable by eigenvalues (parameters: tau1, tau2, zeta, b)
    w = m.witnesses
    A = closed_loop_matrix(w[:, 0], w[:, 1], w[:, 2], -w[:, 3], *PAPER_GAINS)
    assert np.all(np.linalg.eigvals(A).real.max(axis=-1) >= 0)
    # tightness: brute force over a 120 x 120 grid of (tau1, zeta), each point stable
    # when its members at 3 x 3 values of (tau2, b) are (eigenvalues)
    T1, Z = np.meshgrid(np.linspace(0.001, 0.2, 120), np.linspace(0.005, 0.9, 120))
    T2, B = np.meshgrid(np.linspace(*sc.tau2, 3), np.linspace(*sc.b_range, 3))
    ev = np.linalg.eigvals(closed_loop_matrix(T1[..., None, None], T2, Z[..., None, None],
                                              -B, *PAPER_GAINS)).real.max(axis=(-1, -2, -3))
    brute = float(np.mean(ev < 0))
    inside = m.contains(T1, Z)
    assert not np.any(inside & (ev >= 0))
    assert m.fraction <= brute + 0.02 and m.fraction >= brute - 0.12


@pytest.mark.parametrize("kwargs, match", [
    ({"x": "c", "y": "b"}, "`x` must be a parameter"),
    ({"x": "a", "y": "a"}, "different parameters"),
    ({"x": "a", "y": "b", "bounds": ((3.0, 1.0), (0.5, 3.0))}, "`bounds.0.` is inverted"),
    ({"x": "a", "y": "b", "grid": (0, 4)}, "`grid`"),
    ({"x": "a", "y": "b", "max_depth": -1}, "`max_depth`"),
])
def test_bad_input_is_one_clear_error(kwargs, match):
    with pytest.raises((RegionError, ModelError), match=match):
        parameter_map(CUBIC, **kwargs)


def test_a_family_with_gains_needs_them():
    fam = ParametricFamily(["1", "a", "b", "0"], ["0", "0", "0", "1"],
                           params={"a": (0.5, 3.0), "b": (0.5, 3.0)}, gains=("k",))
    with pytest.raises(ModelError, match="gains"):
        parameter_map(fam, "a", "b")
    m = parameter_map(fam, "a", "b", (1.0,), grid=(4, 4), max_depth=1)
    assert m.verify() and np.all(m.cells[:, 0] * m.cells[:, 2] > 1.0)


def test_a_map_with_nothing_certified_does_not_verify():
    """s^3 + a s^2 + b s + 1 with a b <= 0.25 everywhere: no cell is stable, nothing is
    certified, and an empty map is never a pass (mutation testing found the gap)."""
    m = parameter_map(CUBIC, "a", "b", bounds=((0.1, 0.5), (0.1, 0.5)), grid=(2, 2),
                      max_depth=1)
    assert m.cells.shape[0] == 0 and m.certificates.cells.shape[0] == 0
    assert m.unstable.shape[0] > 0
    for rigorous in (False, True):
        report = m.verify(rigorous=rigorous)
        assert not report and report.rigorous is rigorous


def test_verify_re_checks_in_the_arithmetic_asked_for(cubic_map, monkeypatch):
    """verify(rigorous=True) runs the engine's ball-arithmetic re-check and says so;
    verify() the floating-point one."""
    import robustyaw.region.parameter_map as mod

    seen = []
    real = mod.verify_cells

    def spy(oracle, cert, *, rigorous=False, jobs=1):
        seen.append(rigorous)
        return real(oracle, cert, rigorous=rigorous, jobs=jobs)

    monkeypatch.setattr(mod, "verify_cells", spy)
    assert cubic_map.verify(rigorous=True).rigorous is True
    assert cubic_map.verify().rigorous is False
    assert seen == [True, False]


def test_a_single_certified_cell_verifies():
    """One cell, wholly stable (a b >= 4 > 1): certified and verified, in both arithmetics."""
    m = parameter_map(CUBIC, "a", "b", bounds=((2.0, 3.0), (2.0, 3.0)), grid=(1, 1),
                      max_depth=0)
    assert m.cells.shape[0] == 1 and m.fraction == pytest.approx(1.0)
    assert m.verify() and m.verify(rigorous=True)

"""The published benchmark suite (robustyaw/data/suite): soundness and known verdicts.

Every delay-free example of the example set of Schauss, Peer and Buss's verified
parameter-space tool (IEEE TAC 2017) that robustyaw can express: Ackermann's crane
(Ackermann et al., Robust Control: The Parameter Space Approach, 2002), Ackermann's
city bus (1993; transfer functions of Husek 2008), Garloff and Graf 1999 example 1 and
Zettler and Garloff 1998 example 4 (13 parameters). Certified cells are checked
against the exact roots of members sampled in them; verdicts against the published
ones and against closed-form Hurwitz conditions.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from robustyaw.analyses.results import Verdict
from robustyaw.errors import ModelError
from robustyaw.family.parametric import MAX_DENSE, ParametricFamily
from robustyaw.region.certified import RefinementBudget
from robustyaw.region.exact import exact_routh
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.region.suite import Question, load_problem, problem_names

SUITE = ["citybus_box", "citybus_map", "crane_2d1", "crane_2d2", "crane_2d3", "crane_2d4",
         "crane_4d", "garloff1999ex1", "zettler1998ex4", "zettler1998ex4_1d"]


def _max_real_part(coeffs: np.ndarray) -> np.ndarray:
    """Largest real part of the roots of each row (highest power first), by eigenvalues."""
    return np.array([np.roots(c).real.max() for c in coeffs])


def _points_in(cells: np.ndarray, n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points per cell: its corners, centre and uniform draws."""
    a, b, c, d = (cells[:, i, None] for i in range(4))
    u = rng.random((cells.shape[0], n))
    v = rng.random((cells.shape[0], n))
    u[:, :5] = [0, 0, 1, 1, 0.5]
    v[:, :5] = [0, 1, 0, 1, 0.5]
    return (a + u * (b - a)).ravel(), (c + v * (d - c)).ravel()


def test_every_problem_loads_and_cites_its_source():
    assert problem_names() == SUITE
    for name in SUITE:
        p = load_problem(name)
        assert p.sources and all(len(s) > 20 for s in p.sources), name
        assert p.summary().startswith(name)
        assert p.to_dict()["question"] == p.question.value


def test_fixed_parameters_are_substituted_exactly():
    """crane_2d1 (ml = l = 0.1) equals the crane polynomial written out by hand:
    0.5 s^4 + (0.1 k_2 - 2) s^3 + (51.1 - k_3) s^2 + 10 k_2 s + 10 (Ackermann's crane,
    mc = 5, k1 = 1, k4 = 2, g = 10)."""
    p = load_problem("crane_2d1")
    assert p.family.n_params == 0 and p.fixed == {"ml": 0.1, "l": 0.1}
    gains = np.array([[3.0, -7.0], [0.0, 0.0], [50.0, 20.0]])
    got = p.family.coefficients(np.zeros((3, 0)), gains)
    k2, k3 = gains.T
    want = np.stack([0.5 + 0 * k2, 0.1 * k2 - 2, 51.1 - k3, 10 * k2, 10 + 0 * k2], axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-15, atol=1e-12)


def test_problem_file_errors_are_named(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[problem]\nquestion = "bode"\n[family]\np0 = ["1", "1"]\n')
    with pytest.raises(ModelError, match="`question`"):
        load_problem(bad)
    bad.write_text('[problem]\nquestion = "stability"\ncolour = 1\n[family]\np0 = ["1", "1"]\n')
    with pytest.raises(ModelError, match="unknown \\[problem\\] key 'colour'"):
        load_problem(bad)
    with pytest.raises(ModelError, match="unknown suite problem"):
        load_problem("no_such_problem")


@pytest.fixture(scope="module")
def garloff():
    p = load_problem("garloff1999ex1")
    return p, p.run()


def _garloff_stable_area() -> float:
    """Exact stable area of s^3 + v s^2 + (w - 5v - 13) s + w in the window, from the
    closed-form Hurwitz conditions v > 0, w > 0, w - 5v - 13 > 0, v (w - 5v - 13) > w,
    i.e. w > v (5v + 13) / (v - 1) for v > 1 (Garloff and Graf 1999, example 1)."""
    def height(v):
        w_min = max(39.9, v * (5 * v + 13) / (v - 1))
        return max(0.0, 50.2 - w_min)
    return quad(height, 1.9, 10.2, limit=200, points=[2.5, 3.5, 4.5])[0]


def test_garloff_region_is_inside_the_closed_form_region_and_tight(garloff):
    p, reg = garloff
    cells = reg.certified.cells
    v, w = _points_in(cells, 20, np.random.default_rng(1))
    # closed-form Hurwitz conditions (independent of the engine)
    assert np.all((v > 0) & (w > 0) & (w - 5 * v - 13 > 0) & (v * (w - 5 * v - 13) > w))
    exact = _garloff_stable_area()
    assert 0.97 * exact <= reg.certified.area <= exact
    assert reg.certified.verify_all().all()


def test_garloff_certificates_pass_the_ball_arithmetic_recheck(garloff):
    _, reg = garloff
    sub = reg.certified.certificates.select(np.arange(0, reg.certified.cells.shape[0], 40))
    from robustyaw.region.engine import verify_cells
    assert verify_cells(reg.certified.oracle, sub, rigorous=True).all()


@pytest.mark.parametrize("name", ["crane_2d1", "crane_2d4"])
def test_crane_certified_gains_are_stable_by_exact_roots(name):
    p = load_problem(name)
    reg = p.run(budget=RefinementBudget(max_depth=2))
    cells = reg.certified.cells
    assert cells.shape[0] > 50
    k2, k3 = _points_in(cells, 6, np.random.default_rng(2))
    coeffs = p.family.coefficients(np.zeros((k2.size, 0)), np.stack([k2, k3], 1))
    assert _max_real_part(coeffs).max() < 0
    # and the Routh test in exact rationals at the cells' corners
    for c in coeffs[:: max(1, coeffs.shape[0] // 40)]:
        from fractions import Fraction
        assert exact_routh([Fraction(float(x)) for x in c])


def test_crane_with_load_and_rope_intervals_is_sound_for_every_sampled_member():
    """crane_4d: ml in [0.1, 5], l in [0.1, 2]; every certified gain pair keeps the box's
    vertices, centre and random members stable (exact roots)."""
    p = load_problem("crane_4d")
    reg = p.run(budget=RefinementBudget(max_depth=1))
    cells = reg.certified.cells
    rng = np.random.default_rng(3)
    k2, k3 = _points_in(cells[rng.permutation(cells.shape[0])[:60]], 5, rng)
    q = np.array([[0.1, 0.1], [0.1, 2], [5, 0.1], [5, 2], [2.55, 1.05]])
    q = np.concatenate([q, p.family.lower + rng.random((5, 2)) * (p.family.upper
                                                                  - p.family.lower)])
    qq = np.repeat(q, k2.size, axis=0)
    gg = np.tile(np.stack([k2, k3], 1), (q.shape[0], 1))
    assert _max_real_part(p.family.coefficients(qq, gg)).max() < 0
    # the interval box never certifies more than its worst fixed member (crane_2d1)
    fixed = load_problem("crane_2d1").family
    assert _max_real_part(fixed.coefficients(np.zeros((k2.size, 0)),
                                             np.stack([k2, k3], 1))).max() < 0


def test_citybus_map_cells_are_stable_by_exact_roots():
    p = load_problem("citybus_map")
    assert p.question is Question.PARAMETER_MAP and p.axes == ("m", "v")
    m = p.run(grid=(8, 8), max_depth=1)
    assert m.cells.shape[0] > 20 and m.verify()
    rng = np.random.default_rng(4)
    x, y = _points_in(m.cells, 5, rng)
    assert _max_real_part(p.family.coefficients(np.stack([x, y], 1))).max() < 0
    # every cell holding a witness holds an unstable member
    assert np.all(_max_real_part(p.family.coefficients(m.witnesses)) >= 0)


def test_citybus_operating_domain_is_certified_as_published():
    """Ackermann's city bus controller is robustly stable for m in [9950, 32000] kg and
    v in [1, 20] m/s; the certificate is re-checked in ball arithmetic before it is
    returned, and sampled members agree."""
    p = load_problem("citybus_box")
    res = p.run()
    assert p.expected == "stable" and res.verdict is Verdict.CERTIFIED_STABLE
    rng = np.random.default_rng(5)
    q = p.family.lower + rng.random((300, 2)) * (p.family.upper - p.family.lower)
    assert _max_real_part(p.family.coefficients(q)).max() < 0


def test_zettler_13_parameters_not_stable_with_an_exact_witness():
    """Zettler and Garloff 1998, example 4 (13 parameters): not robustly stable. The
    witness has a root in the right half plane (eigenvalues) and fails the Routh test
    in exact rationals."""
    p = load_problem("zettler1998ex4")
    assert p.family.n_params == 13 and p.expected == "not stable"
    res = p.run()
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    w = res.witness
    c = p.family.coefficients({n: w[n] for n in p.family.names})[0]
    assert np.roots(c).real.max() > 0
    from fractions import Fraction
    assert not exact_routh([Fraction(float(x)) for x in c])
    # the witness lies in the box
    assert np.all((p.family.lower <= [w[n] for n in p.family.names])
                  & ([w[n] for n in p.family.names] <= p.family.upper))


def test_many_parameters_are_accepted_within_the_term_and_dense_limits():
    names = [f"q{i}" for i in range(24)]
    params = {n: (1.0, 2.0) for n in names}
    fam = ParametricFamily(["1", " + ".join(names), "1"], params=params)
    assert fam.n_params == 24
    # evaluated from its terms without a dense tensor
    assert fam.coefficients(np.ones((1, 24)))[0].tolist() == [1.0, 24.0, 1.0]
    lo, hi = fam.coefficient_bounds(fam.lower[None], fam.upper[None], np.zeros((1, 2)),
                                    np.zeros((1, 2)), powers=[1])
    assert (lo[0, 0], hi[0, 0]) == (24.0, 48.0)
    assert int(np.prod(fam.tensor_shape, dtype=float)) > MAX_DENSE
    with pytest.raises(ModelError, match="dense coefficient tensor") as info:
        BernsteinOracle(fam)
    assert "\n" not in str(info.value)
    with pytest.raises(ModelError, match="at most 32 parameters"):
        ParametricFamily(["1", "1"], params={f"q{i}": (0, 1) for i in range(33)})


def test_union_of_cells_equals_the_geos_union():
    """The rasterised union of quadtree cells (region/cells.py) is the same set as
    GEOS's union of the boxes, on random quadtrees with gaps."""
    import shapely

    from robustyaw.region.cells import cells_union, split4
    rng = np.random.default_rng(11)
    for _ in range(5):
        cells = np.array([[0.0, 1.0, -2.0, 3.0]])
        keep = []
        for _depth in range(5):
            kids = split4(cells)
            r = rng.random(kids.shape[0])
            keep.append(kids[r < 0.3])
            cells = kids[(r >= 0.3) & (r < 0.8)]
        cells = np.concatenate(keep)
        ours = cells_union(cells)
        geos = shapely.union_all(shapely.box(cells[:, 0], cells[:, 2], cells[:, 1],
                                             cells[:, 3]))
        assert ours.is_valid
        assert ours.symmetric_difference(geos).area <= 1e-12 * geos.area
        assert ours.area == pytest.approx(geos.area, rel=1e-12)

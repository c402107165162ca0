"""The time-delay examples of glob_stab's suite (tests/data/delay_suite.toml).

Each example cites its source paper in the data. Checked here (cheap versions; the side
by side with the peer is benchmarks/bench_peer_delays.py): every example builds, the
zero-delay member is the published undelayed polynomial, and coarse maps are sound
against the argument principle and a Chebyshev collocation at sampled points.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import tomllib

import robustyaw as ry
from robustyaw.analyses.quasipolynomial import spectral_abscissa, unstable_root_count
from robustyaw.family.delay import DelayFamily

SUITE = tomllib.loads((Path(__file__).parent / "data" / "delay_suite.toml").read_text())
EXAMPLES = {e["name"]: e for e in SUITE["example"]}


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_every_example_builds_and_cites_its_source(name):
    ex = EXAMPLES[name]
    fam = DelayFamily.from_dict(ex["family"])
    assert fam.delay_names and len(ex["source"]) > 20
    assert ex["kind"] in ("region", "map")


def test_crane_zero_delay_member_is_the_undelayed_crane():
    """Ackermann's crane, l s^4 mc + k2 l s^3 + ((ml + mc) g + k1 l - k3) s^2 - k4 s^3
    + k2 g s + k1 g at T = 0 (mc = 5, k1 = 1, k4 = 2, g = 10)."""
    fam = DelayFamily.from_dict(EXAMPLES["crane_td1_2d2"]["family"])
    zd = fam.zero_delay()
    l, ml, k2, k3 = 0.1, 5.0, 20.0, 30.0
    got = zd.coefficients({"l": l, "ml": ml}, [k2, k3])[0]
    want = [l * 5, k2 * l - 2, (ml + 5) * 10 + l - k3, k2 * 10, 10]
    assert np.allclose(got, want)


@pytest.mark.parametrize("name, grid", [
    pytest.param("haag2009ex5", (4, 4), marks=pytest.mark.slow),
    pytest.param("haag2009ex6", (4, 4), marks=pytest.mark.slow),
    # ex3's stable set is about 3 % of its plane: 4 x 4 cells at depth 2 certify none
    pytest.param("haag2009ex3", (8, 8), marks=pytest.mark.slow),
    ("lescher2011ex1", (4, 4))])
def test_coarse_maps_are_sound(name, grid):
    ex = EXAMPLES[name]
    fam = DelayFamily.from_dict(ex["family"])
    m = ry.parameter_map(fam, ex["x"], ex["y"], bounds=ex["bounds"], grid=grid,
                         max_depth=2)
    assert m.fraction > 0, "nothing certified: the soundness check below would be empty"
    assert m.verify()
    rng = np.random.default_rng(11)
    (x0, x1), (y0, y1) = ex["bounds"]
    p = np.stack([rng.uniform(x0, x1, 2000), rng.uniform(y0, y1, 2000)], axis=1)
    p = p[m.contains(p[:, 0], p[:, 1])][:300]
    ix, iy = fam.names.index(ex["x"]), fam.names.index(ex["y"])
    q = np.broadcast_to(fam.centre(), (p.shape[0], fam.n_params)).copy()
    q[:, ix], q[:, iy] = p[:, 0], p[:, 1]
    co, de = fam.term_coefficients(q, None)
    assert (unstable_root_count(co, de) == 0).all()
    for c, d in zip(co[:5], de[:5], strict=True):
        assert spectral_abscissa(c, d, nodes=40) < 0
    for w in m.witnesses[:5]:
        co, de = fam.term_coefficients(w[None], None)
        assert spectral_abscissa(co[0], de[0], nodes=60) > 0


def test_haag_ex5_delay_free_corner_is_stable_and_far_corner_not():
    """Haag et al. 2009, example 5: s + exp(-s T1) + 2 exp(-s T2) is stable at zero
    delay (s + 3) and unstable when both delays are large (by collocation)."""
    fam = DelayFamily.from_dict(EXAMPLES["haag2009ex5"]["family"])
    co, de = fam.term_coefficients({"T_d1": 0.0, "T_d2": 0.0}, None)
    assert spectral_abscissa(co[0], de[0]) == pytest.approx(-3.0)
    co, de = fam.term_coefficients({"T_d1": 4.0, "T_d2": 4.0}, None)
    assert spectral_abscissa(co[0], de[0], nodes=60) > 0


def _value(name, point, s):
    fam = DelayFamily.from_dict(EXAMPLES[name]["family"])
    co, de = fam.term_coefficients({k: point[k] for k in fam.names}, None)
    return sum(np.polyval(co[0, i], s) * np.exp(-s * de[0, i]) for i in range(co.shape[1]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_new_examples_match_the_published_characteristic_equations(seed):
    """haag2009ex2, ex3 and lescher2011ex2 against the characteristic equations as the
    papers (and the peer's chEq files) write them, in z = exp(-s T)."""
    rng = np.random.default_rng(seed)
    T = rng.uniform(0, 3)
    s = complex(rng.uniform(-1, 1), rng.uniform(0, 3))
    z = np.exp(-T * s)
    d1, d2, d3, d4 = rng.uniform(-1, 1, 4)
    # Haag et al. 2009, ex. 2 (epsilon = 0): (z + 2)(10 z + 9)/10 + (2 z + 2.9) s + s^2
    want = (z + 2) * (10 * z + 9) / 10 + (2 * z + 2.9) * s + s * s
    assert _value("haag2009ex2", {"T_d1": T, "unused": 0.5}, s) == pytest.approx(want)
    # ex. 3: 111 - 22.1 z - 185.1 z^2 + 119.4 z^3 + (45.5 - 116.8 z + 90.9 z^2) s
    #        + (6 + 0.9 z) s^2 + s^3
    want = (111 - 22.1 * z - 185.1 * z**2 + 119.4 * z**3
            + (45.5 - 116.8 * z + 90.9 * z**2) * s + (6 + 0.9 * z) * s**2 + s**3)
    assert _value("haag2009ex3", {"T_d1": T, "unused": 0.5}, s) == pytest.approx(want)
    # Lescher and Roos 2011, ex. 2
    want = ((16 * d1 - 10 * z + d3 * z - 20) * (d2 - 20 * z + 6 * d4 * z - 18) / 200
            + (2 * z - d2 / 20 - 8 * d1 / 5 - d3 * z / 10 - 3 * d4 * z / 10 + 2.9) * s + s * s)
    got = _value("lescher2011ex2", {"delta_1": d1, "delta_2": d2, "delta_3": d3,
                                    "delta_4": d4, "T_d1": T, "unused": 0.5}, s)
    assert got == pytest.approx(want)


def test_haag_ex1_is_marginal_at_pi():
    """Haag et al. 2009, example 1: s^2 + s + 1 + s exp(-s T) has the root s = j at
    T = pi (1 - 1 + j + j exp(-j pi) = 0), so no map cell containing T = pi is certified."""
    assert abs(_value("haag2009ex1", {"T_d1": np.pi, "unused": 0.5}, 1j)) < 1e-12


def test_haag_ex9_as_three_independent_delays():
    """Haag et al. 2009, example 9: s + 2 + 4 exp(-s a1 T) + 3 exp(-s a2 T) + exp(-s a3 T)
    with a_k in [0, 1] is the box of three independent delays T_k in [0, T] (a product of
    parameters is not a delay robustyaw can write). With equal delays, s + 2 + 8 exp(-sT)
    is marginal at T* = arccos(-1/4) / sqrt(60) = 0.2354 s; every T_k in [0, 0.23] is
    certified, and T = 0.25 has an unstable member."""
    def fam(t):
        return DelayFamily(["1", "2"], delayed=[{"delay": f"T{k}", "p0": [c]} for k, c in
                                                ((1, "4"), (2, "3"), (3, "1"))],
                           params={f"T{k}": (0.0, t) for k in (1, 2, 3)})

    assert ry.robust_stability(fam(0.23)).verdict.name == "CERTIFIED_STABLE"
    assert ry.robust_stability(fam(0.25)).verdict.name == "UNSTABLE_MEMBER"
    t_star = np.arccos(-0.25) / np.sqrt(60.0)
    co, de = fam(1.0).term_coefficients({"T1": t_star, "T2": t_star, "T3": t_star}, None)
    assert abs(spectral_abscissa(co[0], de[0], nodes=60)) < 1e-6

"""Design help: the recommended gains satisfy what they claim, checked independently."""

from types import SimpleNamespace

import numpy as np
import pytest
from shapely.geometry import Polygon

from robustyaw import RegionError, Scenario, robust_gain_region
from robustyaw.design.recommend import recommend_gains, worst_case_damping
from robustyaw.family.frozen import actuator_samples, closed_loop_matrix
from robustyaw.sim.integrate import simulate


@pytest.fixture(scope="module")
def design():
    sc = Scenario.paper()
    region = robust_gain_region(sc)
    return sc, region, recommend_gains(region, sc, n_mc=200)


def test_paper_gains_lightly_damped_at_t0_6():
    # Issue expectation: the paper's choice has closed-loop damping about 0.1 at t = 0.6 s
    # (paper actuator tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4); eigenvalues of the state
    # matrix, not the design module's polynomial roots.
    sc = Scenario.paper()
    A = closed_loop_matrix(0.001, 0.02, 0.4, sc.vehicle.a_psidelta(0.6), 1.33, 0.2)
    eig = np.linalg.eigvals(A)
    dom = eig[np.argmax(eig.real)]
    assert -dom.real / abs(dom) == pytest.approx(0.1, abs=0.01)


def test_recommended_gains_are_certified_and_keep_the_engine_limit(design):
    sc, region, d = design
    kp, kd = d.recommended
    assert region.certified.contains(kp, kd)
    # independent re-check of the engine limit: Radau runs at the 8 box corners
    for t1, t2, z in actuator_samples(sc.tau1, sc.tau2, sc.zeta, "vertices"):
        r = simulate(kp, kd, t1, t2, z, vehicle=sc.vehicle, n_out=701)
        assert np.abs(r.delta).max() <= sc.vehicle.delta_limit


def test_recommended_damping_rechecked_by_eigenvalues(design):
    sc, _, d = design
    kp, kd = d.recommended
    params = actuator_samples(sc.tau1, sc.tau2, sc.zeta, "grid", 3)
    a = np.linspace(*sc.a_range, 7)
    A = closed_loop_matrix(params[None, :, 0], params[None, :, 1], params[None, :, 2],
                           a[:, None], kp, kd)
    eig = np.linalg.eigvals(A)
    dom = np.take_along_axis(eig, np.argmax(eig.real, axis=-1)[..., None], -1)[..., 0]
    zeta_dom = (-dom.real / np.abs(dom)).min()
    assert zeta_dom >= 0.3 - 1e-9          # the design's min_damping
    assert eig.real.max() < 0


def test_recommendation_is_a_real_tradeoff_against_the_paper(design):
    sc, _, d = design
    paper, rec = d.table
    assert paper["kp"] == 1.33 and rec["kp"] == d.recommended[0]
    assert rec["worst_damping"] > 3 * paper["worst_damping"]
    # the paper's gains overshoot the 5 deg limit for some actuator in the box (zeta = 0.1)
    assert paper["delta_abs_max"] > sc.vehicle.delta_limit
    assert rec["within_engine_limit"]
    assert rec["fragility_radius"] > 0


def test_worst_case_damping_matches_eigenvalues_on_one_member():
    sc = Scenario(tau1=(0.001, 0.001), tau2=(0.02, 0.02), zeta=(0.4, 0.4), t=(0.6, 0.6))
    z, a = worst_case_damping(sc, 1.33, 0.2)
    eig = np.linalg.eigvals(closed_loop_matrix(0.001, 0.02, 0.4, sc.vehicle.a_psidelta(0.6),
                                               1.33, 0.2))
    assert float(a) == pytest.approx(eig.real.max(), rel=1e-6)


def test_empty_certified_region_raises_named_error():
    empty = SimpleNamespace(certified=SimpleNamespace(
        contains=lambda kp, kd: np.zeros(np.shape(kp), bool), geometry=Polygon()))
    with pytest.raises(RegionError, match="certified region"):
        recommend_gains(empty, Scenario.paper())

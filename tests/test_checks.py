"""Tests of robustyaw.region.checks on the paper's yaw family.

Sources:
- Source paper section 6 / MODEL.md section 4: the chosen design tau1 = 0.001 s,
  tau2 = 0.02 s, zeta = 0.4, Kp = 1.33, Kd = 0.2, "stable for the area at t = 0.6 s",
  simulated over t in [0, 0.7] s.
- MODEL.md section 2: a_psidelta(0.3) = -1.048 (published) and a_psidelta in about
  [-2.791, -1.003] on [0.3, 0.7] s.
- ANCHORS.md: over the box tau1 in [0.001, 0.01], tau2 in [0.01, 0.03], zeta in
  [0.1, 0.4] and t in [0.3, 0.7] s, the sampled robust region reaches Kp about 50.4 and
  Kd about 2.36 (so e.g. Kp = 55 has unstable members).
- Vertex lemma (Bhattacharyya, Chapellat & Keel 1995, ch. 2): for one actuator, the
  family is the segment in a with direction Kd s + Kp, so its endpoints suffice.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import Verdict
from robustyaw.errors import ModelError
from robustyaw.family.frozen import actuator_samples, characteristic_coefficients
from robustyaw.model.vehicle import Vehicle
from robustyaw.region.checks import (
    coefficient_intervals,
    edge_check,
    kharitonov_check,
    time_of_a,
    valueset_check,
    vertex_check,
    worst_member_search,
)

PAPER_ACTUATOR = (0.001, 0.02, 0.4)
BOX = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))
PAPER_GAINS = (1.33, 0.2)


def _member(kp, kd, t, tau1, tau2, zeta):
    a = Vehicle.paper().a_psidelta(t)
    p0, p1, p2 = characteristic_coefficients(tau1, tau2, zeta, a)
    return p0 + kp * p1 + kd * p2


def test_paper_design_single_actuator_certified_by_every_check():
    for check in (kharitonov_check, vertex_check, edge_check, valueset_check):
        res = check(*PAPER_GAINS, *PAPER_ACTUATOR)
        assert res.verdict is Verdict.CERTIFIED_STABLE, (check.__name__, res.summary())
    res = kharitonov_check(*PAPER_GAINS, *PAPER_ACTUATOR)
    # only c1 and c0 vary (through a); c5..c2 are the paper actuator's
    lo, up = res.details["lower"], res.details["upper"]
    np.testing.assert_array_equal(lo[:4], up[:4])
    np.testing.assert_allclose(lo[:4], [0.001 * 0.02**2, 2 * 0.4 * 0.001 * 0.02 + 0.02**2,
                                        0.001 + 2 * 0.4 * 0.02, 1.0])
    assert "vertex lemma" in vertex_check(*PAPER_GAINS, *PAPER_ACTUATOR).theorem


def test_paper_gains_over_whole_box_measured_verdicts():
    # Measured: Kharitonov over-bounds the correlated actuator coefficients and fails
    # (K2, K4 unstable) although no physical corner is unstable -> NOT_CERTIFIED.
    kh = kharitonov_check(*PAPER_GAINS, *BOX)
    assert kh.verdict is Verdict.NOT_CERTIFIED
    assert "over-bound" in kh.details["reason"]
    assert kh.details["overbound_witness"] is not None
    # Vertices alone prove nothing for the multilinear/quadratic family
    assert vertex_check(*PAPER_GAINS, *BOX).verdict is Verdict.NOT_CERTIFIED
    # the tighter multilinear over-bound, by two independent theorems, certifies
    assert edge_check(*PAPER_GAINS, *BOX, n_split=4).verdict is Verdict.CERTIFIED_STABLE
    assert valueset_check(*PAPER_GAINS, *BOX, n_split=4).verdict is Verdict.CERTIFIED_STABLE
    ws = worst_member_search(*PAPER_GAINS, *BOX, n_random=128)
    assert ws.verdict is Verdict.NOT_CERTIFIED and ws.worst_member["spectral_abscissa"] < 0


def test_gains_outside_sampled_region_are_unstable_with_physical_witness():
    # ANCHORS.md: Kp reaches about 50.4 in the sampled robust region; Kp = 55 is outside
    kp, kd = 55.0, 2.0
    for check in (kharitonov_check, edge_check, valueset_check, worst_member_search):
        res = check(kp, kd, *BOX)
        assert res.verdict is Verdict.UNSTABLE_MEMBER, check.__name__
        w = res.witness
        assert 0.3 <= w["t"] <= 0.7
        for name, (lo, hi) in zip(("tau1", "tau2", "zeta"), BOX, strict=True):
            assert lo <= w[name] <= hi
        assert not hurwitz_stable(_member(kp, kd, w["t"], w["tau1"], w["tau2"], w["zeta"]))


@settings(max_examples=25, deadline=None)
@given(kp=st.floats(0.0, 70.0), kd=st.floats(0.0, 3.0))
def test_checks_are_consistent_with_sampling(kp, kd):
    ws = worst_member_search(kp, kd, *BOX, n_random=32, n_times=9)
    kh = kharitonov_check(kp, kd, *BOX)
    ed = edge_check(kp, kd, *BOX, n_split=2)
    # an unstable sampled member forbids any certificate
    if ws.verdict is Verdict.UNSTABLE_MEMBER:
        assert not kh.robustly_stable and not ed.robustly_stable
    # the multilinear polytopes lie inside the Kharitonov box: Kharitonov => edge
    if kh.robustly_stable:
        assert ed.robustly_stable
    for res in (kh, ed):
        if res.verdict is Verdict.UNSTABLE_MEMBER:
            w = res.witness
            assert not hurwitz_stable(_member(kp, kd, w["t"], w["tau1"], w["tau2"], w["zeta"]))


@pytest.mark.parametrize("gains", [(1.33, 0.2), (10.0, 1.0), (30.0, 2.0), (45.0, 2.0)])
def test_edge_and_valueset_agree_on_the_same_over_bound(gains):
    # same over-bound (convex hulls of the multilinear boxes), two theorems
    e = edge_check(*gains, *BOX, n_split=4)
    v = valueset_check(*gains, *BOX, n_split=4)
    assert e.robustly_stable == v.robustly_stable


def test_coefficient_intervals_enclose_2000_random_members():
    lo, up = coefficient_intervals(*PAPER_GAINS, *BOX)
    prm = actuator_samples(*BOX, kind="random", n=2000, seed=5)
    t = np.random.default_rng(6).uniform(0.3, 0.7, 2000)
    p = _member(*PAPER_GAINS, t, prm[:, 0], prm[:, 1], prm[:, 2])
    assert np.all(p >= lo - 1e-15) and np.all(p <= up + 1e-15)
    # and the bounds are attained (exact): corners at the a extremes
    a_lo, a_hi = Vehicle.paper().coefficient_range("a_psidelta", (0.3, 0.7))
    assert np.isclose(up[5], -a_lo * 1.33) and np.isclose(lo[5], -a_hi * 1.33)
    assert np.isclose(lo[0], 0.001 * 0.01**2) and np.isclose(up[0], 0.01 * 0.03**2)


def test_time_of_a_inverts_a_psidelta():
    v = Vehicle.paper()
    # published a_psidelta(0.3) = -1.048; a is not monotone, so another instant may be
    # returned, but it must reproduce the value
    t = time_of_a(-1.048)
    assert 0.3 <= t <= 0.7 and abs(v.a_psidelta(t) + 1.048) < 1e-9
    assert abs(v.a_psidelta(0.3) + 1.048) < 5e-4
    lo, hi = v.coefficient_range("a_psidelta", (0.3, 0.7))
    for a in np.linspace(lo, hi, 11):
        t = time_of_a(a)
        assert 0.3 <= t <= 0.7 and abs(v.a_psidelta(t) - a) < 1e-9
    with pytest.raises(ModelError, match="`a`"):
        time_of_a(0.0)


def test_validation_names_the_parameter():
    with pytest.raises(ModelError, match="`tau1` is inverted"):
        kharitonov_check(1.0, 0.1, (0.01, 0.001), BOX[1], BOX[2])
    with pytest.raises(ModelError, match="`tau2`"):
        vertex_check(1.0, 0.1, BOX[0], (-0.01, 0.03), BOX[2])
    with pytest.raises(ModelError, match="`zeta`"):
        edge_check(1.0, 0.1, BOX[0], BOX[1], 0.0)
    with pytest.raises(ModelError, match="`kp`"):
        kharitonov_check(np.nan, 0.1, *BOX)
    with pytest.raises(ModelError, match="`kd`"):
        worst_member_search(1.0, np.inf, *BOX)
    with pytest.raises(ModelError, match="`window`"):
        kharitonov_check(1.0, 0.1, *BOX, window=(0.2, 0.7))
    with pytest.raises(ModelError, match="`window` is inverted"):
        kharitonov_check(1.0, 0.1, *BOX, window=(0.6, 0.4))


def test_worst_member_search_is_seeded_and_labelled():
    a = worst_member_search(*PAPER_GAINS, *BOX, n_random=64, seed=3)
    b = worst_member_search(*PAPER_GAINS, *BOX, n_random=64, seed=3)
    assert a.worst_member == b.worst_member
    assert "not proof" in a.theorem
    assert a.details["seed"] == 3


@settings(max_examples=15, deadline=None)
@given(kp=st.floats(0.5, 50.0), kd=st.floats(0.05, 2.5))
def test_finer_splits_never_lose_a_certificate(kp, kd):
    # nested sub-boxes give nested convex hulls (and u-intervals): refinement is monotone
    verdicts = [edge_check(kp, kd, *BOX, n_split=n).robustly_stable
                for n in ((1, 2, 1), (1, 4, 1), (2, 8, 2))]
    for coarse, fine in zip(verdicts[:-1], verdicts[1:], strict=True):
        assert fine or not coarse


def test_split_in_all_axes_certifies_where_tau2_splits_do_not():
    # measured at Kp = 30, Kd = 2: (1, 4, 1) pieces is inconclusive, (2, 16, 2) certifies;
    # both theorems (edge, value set) agree at each resolution
    for n, want in (((1, 4, 1), False), ((2, 16, 2), True)):
        assert edge_check(30.0, 2.0, *BOX, n_split=n).robustly_stable is want
        assert valueset_check(30.0, 2.0, *BOX, n_split=n).robustly_stable is want
    with pytest.raises(ModelError, match="`n_split`"):
        edge_check(30.0, 2.0, *BOX, n_split=(1, 0, 1))
    with pytest.raises(ModelError, match="`n_split`"):
        valueset_check(30.0, 2.0, *BOX, n_split=(1, 2))


def test_single_member_reproduces_the_anchor_dpartition_extent():
    # ANCHORS.md (single member t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4):
    # the stable area reaches Kp about 336.9 and Kd about 21.6. For one member every
    # coefficient interval is degenerate, so Kharitonov is the plain Hurwitz test.
    member = (0.001, 0.02, 0.4)
    kds = np.linspace(0.0, 25.0, 51)
    kps = np.linspace(0.0, 400.0, 101)

    def any_stable(kp_values, kd_values):
        return any(kharitonov_check(kp, kd, *member, window=(0.6, 0.6)).robustly_stable
                   for kp in kp_values for kd in kd_values)

    assert any_stable([336.0], np.linspace(10.0, 12.5, 51))
    assert not any_stable([338.0], kds)
    assert any_stable(kps, [21.4])
    assert not any_stable(kps, [21.9])

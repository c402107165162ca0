"""Time-varying guarantee of the burn (robustyaw.timevarying).

Reference data: the paper's design (MODEL.md section 4: tau1 = 0.001 s, tau2 = 0.02 s,
zeta = 0.4, Kp = 1.33, Kd = 0.2) and the scenario box of ANCHORS.md (tau1 in
[0.001, 0.01] s, tau2 in [0.01, 0.03] s, zeta in [0.1, 0.4], t in [0.3, 0.7] s).
Cross-checks are against frozen-time eigenvalues: a constant a is an admissible
variation, so a certified pair must have every frozen member stable, with spectral
abscissa <= -(certified decay rate) (Boyd et al. 1994, section 5.1.3), and a pair with
an unstable frozen member must never be certified.
"""

from __future__ import annotations

import itertools
import json
from types import SimpleNamespace

import numpy as np
import pytest

from robustyaw.analyses.certificate import SolverStatus
from robustyaw.analyses.lmi import pole_region, quadratic_stability
from robustyaw.analyses.results import Verdict
from robustyaw.errors import RegionError
from robustyaw.model.vehicle import Vehicle
from robustyaw.testing import assert_certified, assert_not_certified
from robustyaw.timevarying.certify import time_varying_certificate
from robustyaw.timevarying.embedding import YawEmbedding, cascade_matrix
from robustyaw.timevarying.ray_region import time_varying_region

PAPER_ACT = ((0.001, 0.001), (0.02, 0.02), (0.4, 0.4))
BOX = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))
VEH = Vehicle.paper()
A_RANGE = VEH.coefficient_range("a_psidelta", (0.3, 0.7))
A_RATE = VEH.coefficient_rate_bound("a_psidelta", (0.3, 0.7))


def frozen_abscissa(kp, kd, box, n=3, n_t=9):
    """Largest Re eig over a grid of frozen members (actuator grid x instants)."""
    a = VEH.a_psidelta(np.linspace(0.3, 0.7, n_t))
    axes = [np.linspace(lo, hi, n) for lo, hi in box]
    pts = np.array(list(itertools.product(*axes, a)))
    return float(np.linalg.eigvals(cascade_matrix(*pts.T, kp, kd)).real.max())


def test_paper_gains_not_certified_for_time_varying_burn():
    # Paper design (1.33, 0.2) with its actuator: every frozen member is stable ...
    assert frozen_abscissa(1.33, 0.2, PAPER_ACT) < 0
    res = time_varying_certificate(1.33, 0.2, *PAPER_ACT)
    # ... but neither a common quadratic P over the a range nor the rate-bounded PDLF
    # (|a'| <= 23.6 1/s^3) certifies it: measured, reported honestly.
    assert res.verdict is Verdict.NOT_CERTIFIED
    assert not res.certified
    assert res.obstructions == ((0.001, 0.02, 0.4),)
    assert_not_certified(res.sub_boxes[0].certificate)


def test_well_damped_pair_certified_with_paper_actuator_and_decay_rate():
    res = time_varying_certificate(5.0, 1.0, *PAPER_ACT)
    assert res.certified
    assert res.sub_boxes[0].test == "quadratic"  # any rate of a: the cheapest test passes
    cert = res.sub_boxes[0].certificate
    assert_certified(cert)
    # independent re-check of the stored P on the stored vertices
    P = cert.P[0]
    for A in cert.matrices:
        assert np.linalg.eigvalsh(A.T @ P + P @ A).max() < 0
    # largest certified decay rate (either test): positive, and bounded by every frozen
    # member's own decay rate (a constant a is an admissible variation)
    dec = time_varying_certificate(5.0, 1.0, *PAPER_ACT, decay_tol=0.005)
    assert 0 < dec.decay_rate <= -frozen_abscissa(5.0, 1.0, PAPER_ACT)
    dcert = dec.sub_boxes[0].certificate
    assert_certified(dcert)
    assert dcert.decay == pytest.approx(dec.decay_rate)


def test_whole_box_certified_by_rate_bounded_pdlf_for_kp2_kd1():
    res = time_varying_certificate(2.0, 1.0, *BOX)
    assert res.certified and res.certified_fraction == 1.0
    assert {s.test for s in res.sub_boxes} <= {"quadratic", "pdlf-rate"}
    for s in res.sub_boxes:
        assert_certified(s.certificate)
        assert s.certificate.method in ("quadratic", "pdlf-multiconvex")
        if s.test == "pdlf-rate":
            assert s.certificate.rate_box[3] == pytest.approx((-A_RATE, A_RATE))
    assert frozen_abscissa(2.0, 1.0, BOX) < 0


def test_whole_box_not_certified_for_kp5_kd1_with_obstructions():
    res = time_varying_certificate(5.0, 1.0, *BOX)
    assert res.verdict is Verdict.NOT_CERTIFIED
    # measured: the slow/lightly damped corners tau2 = 0.03, zeta = 0.4 fail both tests
    assert (0.001, 0.03, 0.4) in res.obstructions
    # their frozen members are nevertheless stable: the tests are sufficient only
    assert frozen_abscissa(5.0, 1.0, ((0.001, 0.001), (0.03, 0.03), (0.4, 0.4))) < 0
    assert res.uncovered


def test_unstable_frozen_member_never_certified():
    res = time_varying_certificate(100.0, 0.1, *BOX)
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    assert not res.certified
    w = res.witness
    ev = np.linalg.eigvals(cascade_matrix(w["tau1"], w["tau2"], w["zeta"], w["a"], 100.0, 0.1))
    assert ev.real.max() == pytest.approx(w["spectral_abscissa"]) and ev.real.max() > 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_certified_implies_frozen_stable_random_points(seed):
    rng = np.random.default_rng(seed)
    for _ in range(3):
        kp, kd = rng.uniform(0.0, 70.0), rng.uniform(0.0, 3.0)
        pt = tuple((x, x) for x in (rng.uniform(*BOX[0]), rng.uniform(*BOX[1]),
                                    rng.uniform(*BOX[2])))
        res = time_varying_certificate(kp, kd, *pt, use_pdlf=False, max_depth=0)
        if res.certified:
            assert frozen_abscissa(kp, kd, pt, n=1, n_t=21) < 0
        if frozen_abscissa(kp, kd, pt, n=1, n_t=21) > 0:
            assert not res.certified


def test_quadratic_decay_agrees_with_dual_pole_region():
    # Congruence with X = P^-1 turns A'P + PA + 2aP < 0 into AX + XA' + 2aX < 0, so
    # the primal quadratic test and the dual (Chilali-Gahinet) decay region must agree.
    emb = YawEmbedding(5.0, 1.0, *PAPER_ACT, A_RANGE, A_RATE)
    verts = emb.vertices()
    outcomes = []
    for alpha in (0.0, 0.001, 0.05):
        q = quadratic_stability(verts, decay=alpha, scaling=emb.scaling)
        d = pole_region(verts, decay=alpha, scaling=emb.scaling)
        if SolverStatus.INACCURATE in (q.status, d.status):
            continue
        assert q.certified == d.certified
        outcomes.append(q.certified)
    assert outcomes[0] is True and outcomes[-1] is False  # alpha = 0 and 0.05 compared


def test_region_rays_paper_actuator_against_frozen_region():
    class FrozenStable:
        """Frozen-time region by eigenvalues over the burn (a duck with contains())."""

        def contains(self, kp, kd):
            return frozen_abscissa(kp, kd, PAPER_ACT, n=1, n_t=21) < 0

    calls = []
    reg = time_varying_region(*PAPER_ACT, centre=(5.0, 1.0), n_rays=6, n_bisect=2,
                              frozen_region=FrozenStable(),
                              progress=lambda i, n, msg: calls.append(i))
    assert calls == list(range(1, 7))
    assert reg.endpoints.shape == (6, 2)
    certified = {tuple(p) for p in reg.certified_points}
    for e in reg.endpoints:
        assert tuple(e) in certified or tuple(e) == reg.centre
    assert reg.endpoints_in_frozen is not None and reg.endpoints_in_frozen.all()
    assert reg.estimated_area > 0
    assert "estimated" in reg.to_dict()["boundary_status"]
    # the paper's design point is outside the certified set
    assert not time_varying_certificate(1.33, 0.2, *PAPER_ACT).certified


def test_region_rejects_uncertified_centre():
    with pytest.raises(RegionError, match="`centre`"):
        time_varying_region(*PAPER_ACT, centre=(1.33, 0.2), n_rays=4, n_bisect=1)


def test_scenario_duck_typing_and_result_output():
    sc = SimpleNamespace(tau1=PAPER_ACT[0], tau2=PAPER_ACT[1], zeta=PAPER_ACT[2],
                         t=(0.3, 0.7), vehicle=VEH)
    res = time_varying_certificate(5.0, 1.0, scenario=sc)
    assert res.certified
    d = res.to_dict()
    assert d["verdict"] == "certified stable" and d["sub_boxes"][0]["test"] == "quadratic"
    assert "Kp=5" in res.summary()
    back = json.loads(json.dumps(d))  # plain JSON data
    assert back["sub_boxes"][0]["certificate"]["method"] == "quadratic"
    assert res.a_range == pytest.approx(A_RANGE)


def test_validation():
    with pytest.raises(RegionError, match="`kp`"):
        time_varying_certificate(float("nan"), 1.0)
    with pytest.raises(RegionError, match="`max_depth`"):
        time_varying_certificate(1.0, 1.0, max_depth=-1)


def test_plots_return_axes():
    import matplotlib

    matplotlib.use("Agg")
    res = time_varying_certificate(10.0, 2.0, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4),
                                   max_boxes=1, max_depth=0, check_points=False)
    ax = res.plot()
    assert len(ax.patches) == len(res.sub_boxes)
    reg = time_varying_region(*PAPER_ACT, centre=(5.0, 1.0), n_rays=3, n_bisect=0)
    assert reg.plot().get_xlabel() == "Kp"


def test_real_scenario_with_relative_error_widens_a():
    from robustyaw.model.scenario import Scenario

    sc = Scenario(tau1=PAPER_ACT[0], tau2=PAPER_ACT[1], zeta=PAPER_ACT[2], t=(0.3, 0.7),
                  a_rel_error=0.1)
    res = time_varying_certificate(5.0, 1.0, scenario=sc, use_pdlf=False)
    assert res.a_range == pytest.approx((A_RANGE[0] * 1.1, A_RANGE[1] * 0.9))
    assert res.a_rate == pytest.approx(A_RATE * 1.1)


def test_region_against_sampled_frozen_region_polygon():
    # the frozen-time region of the same actuator by D-partition (robustyaw.region.gain_region):
    # every time-varying-certified endpoint must lie in it (frozen members are
    # admissible constant variations), and the time-varying area is smaller.
    from robustyaw.model.scenario import Scenario
    from robustyaw.region.gain_region import RegionResolution, sampled_region

    frozen = sampled_region(Scenario(tau1=PAPER_ACT[0], tau2=PAPER_ACT[1], zeta=PAPER_ACT[2],
                                     t=(0.3, 0.7)), RegionResolution(n_actuator=2))
    reg = time_varying_region(*PAPER_ACT, centre=(5.0, 1.0), n_rays=4, n_bisect=1,
                              frozen_region=frozen)
    assert reg.endpoints_in_frozen.all()
    assert reg.area_ratio is not None and 0 < reg.area_ratio < 1


def test_time_limit_is_cpu_time_and_a_time_stop_is_said(monkeypatch):
    """The opt-in time limit counts this process's CPU time, not wall time (a run that
    once waited 32 s of wall time behind other jobs stopped after two boxes): wall time
    passing alone (here faked) stops nothing. A stop by it is recorded as
    machine-dependent."""
    from types import SimpleNamespace

    from robustyaw.timevarying import certify as mod

    # scripted clocks (the outcome must not depend on the machine's load): 100 s of wall
    # time and 1 ms of CPU time pass between any two readings
    clock = {"wall": 0.0, "cpu": 0.0}

    def tick(key, step):
        def read():
            clock[key] += step
            return clock[key]
        return read

    monkeypatch.setattr(mod, "time", SimpleNamespace(perf_counter=tick("wall", 100.0),
                                                     process_time=tick("cpu", 1e-3)))
    # (2, 1) is certified over the paper's box in one LMI: a few clock readings
    res = mod.time_varying_certificate(2.0, 1.0, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4),
                                       time_limit=20.0)
    assert res.certified and not res.budget_exhausted
    assert clock["wall"] > 20.0           # far more wall time than the limit passed
    # with no CPU budget at all the refinement stops at once and says so
    res = mod.time_varying_certificate(1.33, 0.2, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4),
                                       time_limit=0.0, check_points=False)
    assert not res.certified and res.budget_exhausted
    assert res.stopped_by == "stopped by time: machine-dependent"
    assert res.to_dict()["stopped_by"] == res.stopped_by

"""Design help: the trade-off front and the recommended gains, checked independently."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from robustyaw import ModelError, RegionError, Scenario, robust_gain_region
from robustyaw.design.margins import box_margins, loop_transfer_function
from robustyaw.design.pareto import nondominated
from robustyaw.design.performance import worst_case_performance
from robustyaw.design.recommend import recommend_gains, worst_case_damping
from robustyaw.design.spec import zeta_spec
from robustyaw.design.tradeoff import pareto_design
from robustyaw.family.frozen import actuator_samples, closed_loop_matrix
from robustyaw.sim.integrate import simulate, simulate_batch
from robustyaw.sim.montecarlo import box_draws, monte_carlo

LIMIT = np.radians(5.0)          # engine limit, 0.0873 rad (paper section 6)


@pytest.fixture(scope="module")
def paper(paper_region):
    return Scenario.paper(), paper_region


@pytest.fixture(scope="module")
def design(paper):
    sc, region = paper
    return recommend_gains(region, sc, paper_gains=(1.33, 0.2), n_grid=17, n_screen=3,
                           n_mc=300)


def dominant_damping(sc, kp, kd, n_a=7):
    """Worst dominant-mode damping by eigenvalues of the state matrix (3^3 grid, n_a values
    of a over its range): an independent path from the design's polynomial roots."""
    params = actuator_samples(sc.tau1, sc.tau2, sc.zeta, "grid", 3)
    a = np.linspace(*sc.a_range, n_a)
    A = closed_loop_matrix(params[None, :, 0], params[None, :, 1], params[None, :, 2],
                           a[:, None], kp, kd)
    eig = np.linalg.eigvals(A)
    dom = np.take_along_axis(eig, np.argmax(eig.real, axis=-1)[..., None], -1)[..., 0]
    return float((-dom.real / np.abs(dom)).min())


def test_paper_gains_lightly_damped_at_t0_6():
    # Issue expectation: the paper's choice has closed-loop damping about 0.1 at t = 0.6 s
    # (paper actuator tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4); eigenvalues of the state
    # matrix, not the design module's polynomial roots.
    sc = Scenario.paper()
    A = closed_loop_matrix(0.001, 0.02, 0.4, sc.vehicle.a_psidelta(0.6), 1.33, 0.2)
    eig = np.linalg.eigvals(A)
    dom = eig[np.argmax(eig.real)]
    assert -dom.real / abs(dom) == pytest.approx(0.1, abs=0.01)


def test_recommended_meets_the_requirements_on_the_burn_window(paper, design):
    # Issue 15: on the paper scenario, from the initial state at t0 = 0.3 s over [0.3, 0.7] s,
    # the recommended gains keep max |delta| within the limit for every member the search
    # finds and reach a worst phase margin of at least 30 deg. Re-checked here with the Monte
    # Carlo module (its own draws and storage) and the margins module on a finer sample.
    sc, region = paper
    kp, kd = design.recommended
    assert region.certified.contains(kp, kd)
    mc = monte_carlo(kp, kd, sc, n=1000, seed=12345)
    assert mc.t_span == (0.3, 0.7) and mc.delta_abs_max <= LIMIT
    search = design.searches[design.recommended]
    assert search.t_span == (0.3, 0.7) and search.value("peak_delta") <= LIMIT
    bm = box_margins(sc, kp, kd, n_grid=4, n_times=11)
    assert bm.worst("pm")[0] >= 30.0
    chk = design.requirements[design.recommended]
    assert chk.row("deflection").verdict.value == "met"
    assert chk.row("phase_margin").verdict.value == "met"
    # the paper's gains miss both: issue 15 (worst phase margin about 11 deg on the old
    # horizon; far over the limit on the burn window)
    paper_chk = design.requirements[(1.33, 0.2)]
    assert paper_chk.row("deflection").verdict.value == "not met"
    assert paper_chk.row("phase_margin").achieved < 30.0


def test_search_worst_is_at_least_every_monte_carlo_draw(paper, design):
    # the global search is seeded by the Monte Carlo and the corners: its worst can only be
    # larger (the Monte Carlo stores every 10th step: compare within the step difference)
    sc, _ = paper
    kp, kd = design.recommended
    mc = design.monte_carlo_runs[design.recommended]
    s = design.searches[design.recommended]
    assert s.value("peak_delta") >= mc.delta_abs_max_per_run.max() - 1e-5
    assert s.value("psi_t1") >= mc.psi_abs_final_per_run.max() - 1e-6
    assert s.value("peak_delta_rate") >= mc.delta_rate_abs_max_per_run.max() - 1e-3


def test_requirement_check_agrees_with_python_control_on_the_worst_member(paper, design):
    # The worst phase-margin member of the check, re-analysed by python-control's
    # stability_margins on its loop transfer function (an independent implementation).
    import control

    sc, _ = paper
    kp, kd = design.recommended
    row = design.requirements[design.recommended].row("phase_margin")
    m = row.worst_member
    L = loop_transfer_function(m["tau1"], m["tau2"], m["zeta"], m["a"], kp, kd)
    gm, pm, *_ = control.stability_margins(L)
    assert pm == pytest.approx(row.achieved, abs=0.05)
    assert (pm >= 30.0) == (row.verdict.value == "met")


@pytest.mark.slow
def test_recommended_corners_rechecked_with_radau(paper, design):
    sc, _ = paper
    kp, kd = design.recommended
    for t1, t2, z in actuator_samples(sc.tau1, sc.tau2, sc.zeta, "vertices"):
        r = simulate(kp, kd, t1, t2, z, vehicle=sc.vehicle, n_out=4001, t0=0.3, t_final=0.7)
        assert np.abs(r.delta).max() <= LIMIT


def test_recommended_damping_rechecked_by_eigenvalues(paper, design):
    sc, _ = paper
    eig = dominant_damping(sc, *design.recommended)
    assert eig >= 0.1 - 1e-6
    # the requirement is decided by the certified dominant damping, never above the
    # eigenvalues' worst dominant damping (an independent path), the sampled one beside it
    row = design.requirements[design.recommended].row("damping")
    assert row.evidence == "certified" and row.verdict.value == "met"
    assert 0.1 <= row.achieved <= eig + 1e-9 and "sampled worst dominant damping" in row.note
    rec = next(r for r in design.table if r["label"] == "recommended")
    assert rec["certified_dominant_damping"]["value"] == row.achieved
    # the certified decay rate: below the sampled one (worst spectral abscissa), close to it
    assert 0.95 * -rec["worst_abscissa"] < rec["certified_decay_rate"] <= -rec["worst_abscissa"]
    # the paper's gains: sampled 0.067 (README), so the floor 0.1 is not certified
    assert design.requirements[(1.33, 0.2)].row("damping").verdict.value == "not met"


def test_no_certified_pair_meeting_the_requirements_corrects_better(paper, design):
    # Independent search: 300 random certified pairs near the engine-limit line plus a local
    # grid around the recommendation, simulated by simulate_batch at the 8 corners over the
    # burn window, margins from box_margins and damping from eigenvalues; every one meeting
    # the limit - back-off, the 30 deg phase margin and the damping floor corrects no better
    # than the recommendation (tolerance 2e-3 for the search step).
    sc, region = paper
    rng = np.random.default_rng(7)
    kp = rng.uniform(0.0, 1.5, 3000)
    kd = rng.uniform(0.0, 1.2, 3000)
    near = np.abs((kp + kd) * 0.044 - 0.047) < 0.01
    kp, kd = kp[near][:300], kd[near][:300]
    r0, d0 = design.recommended
    g = np.arange(-3, 4) * 0.004
    KP, KD = np.meshgrid(r0 + g, d0 + g)
    kp, kd = np.concatenate([kp, KP.ravel()]), np.concatenate([kd, KD.ravel()])
    ok = region.certified.contains(kp, kd)
    kp, kd = kp[ok], kd[ok]
    c = box_draws(sc.tau1, sc.tau2, sc.zeta, 8)
    b = simulate_batch(np.repeat(kp, 8), np.repeat(kd, 8), np.tile(c[:, 0], kp.size),
                       np.tile(c[:, 1], kp.size), np.tile(c[:, 2], kp.size),
                       vehicle=sc.vehicle, dt=2e-4, store_every=1, t0=0.3, t_final=0.7)
    peak = np.abs(b.x[:, 4]).max(axis=1).reshape(-1, 8).max(axis=1)
    ratio = (np.abs(b.x[:, 2, -1]) / sc.vehicle.psi0).reshape(-1, 8).max(axis=1)
    bound = LIMIT - sc.requirements.backoff(LIMIT)
    feas = np.flatnonzero(peak <= bound)
    pm = np.array([box_margins(sc, kp[i], kd[i], n_grid=2, n_times=3).worst("pm")[0]
                   for i in feas])
    feas = feas[pm >= 30.0]
    damp = np.array([dominant_damping(sc, kp[i], kd[i], n_a=3) for i in feas])
    feas = feas[damp >= 0.1]
    assert feas.size > 10
    assert ratio[feas].min() >= design.tradeoff.mark("recommended").ratio - 2e-3


def test_paper_gains_tradeoff_and_zeta_spec(paper, design):
    sc, _ = paper
    paper_row, rec_row = design.table
    assert paper_row["kp"] == 1.33 and rec_row["kp"] == design.recommended[0]
    # the paper's gains correct better but overshoot the limit for zeta = 0.1 actuators
    assert paper_row["delta_abs_max"] > LIMIT
    assert paper_row["worst_psi_ratio"] < rec_row["worst_psi_ratio"]
    assert rec_row["within_engine_limit"] and rec_row["fragility_radius"] > 0
    assert rec_row["all_requirements_met"] is False   # the certified envelope is not yet in
    # classical margins of both pairs over the box (sampled): the damped recommendation
    # has more phase and delay margin than the paper's gains
    assert rec_row["worst_pm"] > paper_row["worst_pm"] > 0
    assert rec_row["worst_delay"] > paper_row["worst_delay"]
    bm = design.margins[design.recommended]
    assert bm.worst("pm")[0] == rec_row["worst_pm"]
    spec = design.zeta_spec
    # on the burn window (initial state at 0.3 s, where a_psidelta is smallest) the paper's
    # gains need a steering-machine damping of about 0.415, above the box's 0.4
    assert not spec.already_feasible and 0.4 < spec.zeta_min < 0.45
    assert spec.mc_peak <= LIMIT

    # re-check at the corners of the narrowed box (simulate_batch, every 0.1 ms step):
    # within the limit at zeta_min, over it 0.01 below (zeta above 0.4: a box of one zeta)
    def worst(zlo):
        c = actuator_samples(sc.tau1, sc.tau2, (zlo, max(zlo, 0.4)), "vertices")
        b = simulate_batch(1.33, 0.2, c[:, 0], c[:, 1], c[:, 2], dt=1e-4, store_every=1,
                           t0=0.3, t_final=0.7)
        return np.abs(b.x[:, 4]).max()
    assert worst(spec.zeta_min) <= LIMIT < worst(spec.zeta_min - 0.01)


@pytest.mark.slow
def test_zeta_spec_rechecked_with_radau(paper, design):
    sc, _ = paper
    spec = design.zeta_spec

    def worst(zlo):
        return max(np.abs(simulate(1.33, 0.2, t1, t2, z, n_out=7001, t0=0.3,
                                   t_final=0.7).delta).max()
                   for t1, t2, z in actuator_samples(sc.tau1, sc.tau2, (zlo, max(zlo, 0.4)),
                                                     "vertices"))
    assert worst(spec.zeta_min) <= LIMIT < worst(spec.zeta_min - 0.01)


def test_front_is_nondominated_and_serialises(design):
    t = design.tradeoff
    c = t.front.candidates
    f = t.front.front
    # brute force: no candidate strictly dominates a front point
    dom = ((c.peak[None, :] <= c.peak[f, None]) & (c.ratio[None, :] <= c.ratio[f, None])
           & ((c.peak[None, :] < c.peak[f, None]) | (c.ratio[None, :] < c.ratio[f, None])))
    assert not dom.any()
    d = json.loads(json.dumps(design.to_dict()))
    assert d["tradeoff"]["criterion"].startswith("minimise the worst |psi(0.7 s)|/|psi(0.3 s)|")
    assert d["tradeoff"]["t_span_s"] == [0.3, 0.7] and d["feasible"]
    costs = {c["requirement"]: c for c in d["tradeoff"]["costs"]}
    assert costs["deflection"]["cost"] >= 0 and costs["phase_margin"]["cost"] >= 0
    front = d["tradeoff"]["margin_front"]
    ratios = [r["best_ratio"] for r in front if r["best_ratio"] is not None]
    assert ratios == sorted(ratios)            # a higher margin floor never corrects better
    assert d["zeta_spec"]["zeta_min"] == pytest.approx(design.zeta_spec.zeta_min)
    assert "criterion" in d and "recommended" in t.summary()


def test_plots_return_axes(paper, design):
    import matplotlib

    matplotlib.use("Agg")
    ax = design.tradeoff.plot()
    assert "psi" in ax.get_ylabel()
    ax2 = design.plot(region=paper[1])
    assert ax2.get_xlabel() == "Kp"


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=40))
def test_nondominated_property(points):
    p = np.array(points)
    idx = nondominated(p[:, 0], p[:, 1])
    for i in range(len(p)):
        dominated = np.any((p[:, 0] <= p[i, 0]) & (p[:, 1] <= p[i, 1])
                           & ((p[:, 0] < p[i, 0]) | (p[:, 1] < p[i, 1])))
        if i in idx:
            assert not dominated
        else:   # dropped points are dominated or duplicate a kept one
            assert dominated or any((p[j] == p[i]).all() for j in idx)


@pytest.mark.slow
def test_non_paper_scenario_design():
    # Another actuator box and burn window: the criterion over that window itself.
    sc = Scenario(tau1=(0.002, 0.02), tau2=(0.01, 0.04), zeta=(0.2, 0.6), t=(0.35, 0.65))
    region = robust_gain_region(sc)
    t = pareto_design(region, sc, n_grid=13, levels=2, n_mc=200)
    assert t.front.t_span == (0.35, 0.65) and "psi(0.65 s)" in t.criterion
    rec = t.mark("recommended")
    assert rec.certified and rec.mc_peak <= LIMIT and rec.damping >= 0.1 - 1e-9
    mc = monte_carlo(rec.kp, rec.kd, sc, n=200, seed=1)
    assert mc.delta_abs_max <= LIMIT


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


def test_bad_inputs_are_named(paper):
    sc, region = paper
    with pytest.raises(ModelError, match="actuators"):
        worst_case_performance(1.0, 0.1, [0.01, 0.02], vehicle=sc.vehicle, t_span=(0.3, 0.7))
    with pytest.raises(TypeError, match="t_span"):          # no default span
        worst_case_performance(1.0, 0.1, [[0.01, 0.02, 0.4]], vehicle=sc.vehicle)
    with pytest.raises(ModelError, match="zeta_search_max"):
        zeta_spec(sc, zeta_search_max=0.2)


def test_zeta_spec_edge_cases():
    sc = Scenario.paper()
    small = zeta_spec(sc, (0.5, 0.3), resolution=1e-2, n_mc=8)
    assert small.already_feasible and small.zeta_min == sc.zeta[0]
    big = zeta_spec(sc, (6.0, 1.0), resolution=1e-2, n_mc=8)
    assert big.zeta_min is None and not big.already_feasible
    assert "no zeta lower bound" in big.summary()
    json.dumps(big.to_dict())

"""The scenario's [requirements] and simulation span, the requirement check, the constraints
of the design and the global worst-case search (issue 15)."""

import math

import numpy as np
import pytest

from robustyaw import Scenario, ScenarioError
from robustyaw.design.check import (
    EnvelopeBounds,
    Verdict,
    certified_envelope,
    check_requirements,
)
from robustyaw.design.constraints import Constraints, Screen
from robustyaw.design.margins import box_margins
from robustyaw.model.requirements import Requirements
from robustyaw.sim.integrate import simulate_extremes
from robustyaw.sim.montecarlo import box_draws, monte_carlo
from robustyaw.sim.worst import worst_case_search


def test_requirements_defaults_and_validation():
    r = Requirements()
    assert r.phase_margin_min_deg == 30.0 and r.damping_min == 0.1
    # the documented default back-off: 10 % of the limit
    assert r.limit(0.1) == 0.1 and r.backoff(0.1) == pytest.approx(0.01)
    assert r.gain_margin_min() == pytest.approx(10 ** (6 / 20))
    for bad, key in (({"phase_margin_min_deg": 200}, "phase_margin_min_deg"),
                     ({"delta_limit_rad": -1.0}, "delta_limit_rad"),
                     ({"damping_min": "0.1"}, "damping_min"),
                     ({"psi_ratio_max": float("nan")}, "psi_ratio_max"),
                     ({"delta_limit_rad": 0.1, "delta_backoff_rad": 0.2}, "delta_backoff_rad"),
                     ({"phase_margin": 30}, "requirements.phase_margin")):
        with pytest.raises(ScenarioError, match=key):
            Requirements.from_dict(bad)


def test_scenario_round_trips_requirements_and_span(tmp_path):
    d = Scenario.paper().to_dict()
    d["requirements"] = {"delta_rate_limit_rad_per_s": 5.0, "psi_ratio_max": 0.8,
                         "phase_margin_min_deg": 45.0}
    d["sim_span"] = [0.35, 0.7]
    sc = Scenario.from_dict(d)
    assert sc.simulation_span == (0.35, 0.7) and sc.requirements.psi_ratio_max == 0.8
    f = tmp_path / "s.toml"
    sc.to_toml(f)
    assert Scenario.from_toml(f) == sc
    assert Scenario.paper().simulation_span == (0.3, 0.7)      # the burn window by default


def test_span_outside_the_fit_window_is_refused():
    d = Scenario.paper().to_dict()
    d["sim_span"] = [0.0, 0.7]        # the paper's own horizon extrapolates before 0.3 s
    with pytest.raises(ScenarioError, match="sim_span.*fit window.*extrapolated"):
        Scenario.from_dict(d)
    single = Scenario(tau1=(0.001, 0.01), tau2=(0.01, 0.03), zeta=(0.1, 0.4), t=(0.5, 0.5))
    with pytest.raises(ScenarioError, match="sim_span"):
        _ = single.simulation_span
    # a backoff that leaves no room under the vehicle's limit is refused
    d = Scenario.paper().to_dict()
    d["requirements"] = {"delta_backoff_rad": 0.1}
    with pytest.raises(ScenarioError, match="delta_backoff_rad"):
        Scenario.from_dict(d)


def _screen(**kw):
    base = dict(kp=[1.0, 2.0, 3.0], kd=[0.1, 0.2, 0.3], peak=[0.05, 0.08, 0.2],
                rate=[1.0, 2.0, 3.0], ratio=[0.9, 0.7, 0.5], damping=[0.3, 0.2, 0.05],
                pm=[60.0, 25.0, 10.0], gm=[4.0, 3.0, 2.0], disk=[0.8, 0.5, 0.2])
    base.update(kw)
    return Screen(*(np.asarray(base[k], float) for k in
                    ("kp", "kd", "peak", "rate", "ratio", "damping", "pm", "gm", "disk")))


def test_constraints_feasibility_costs_and_least_violation():
    c = Constraints(limit=0.1, backoff=0.01, rate=None, pm=30.0, gm=None, disk=None,
                    damping=0.1, ratio=None)
    s = _screen()
    assert c.feasible(s).tolist() == [True, False, False]        # pair 2 misses pm by 5 deg
    costs = {r["requirement"]: r for r in c.costs(s)}
    # dropping the phase margin admits pair 2 (ratio 0.7): the 30 deg floor costs 0.2
    assert costs["phase_margin"]["cost"] == pytest.approx(0.2)
    assert costs["deflection"]["best_ratio_without"] == pytest.approx(0.9)
    front = c.margin_front(s, levels=[0, 20, 50, 70])
    assert [r["best_ratio"] for r in front] == [0.7, 0.7, 0.9, None]
    # nothing feasible: the least relative violation wins (pair 1: 10/70 of the pm floor,
    # against 45/70 for pair 2 and a deflection over the bound for pair 3)
    c2 = Constraints(0.1, 0.01, None, 70.0, None, None, 0.1, None)
    assert not c2.feasible(s).any() and c2.least_violating(s) == 0
    v = c2.violations(s)
    assert v["phase_margin"][0] == pytest.approx(10.0) and v["deflection"][0] < 0


def test_relaxation_names_the_fewest_requirements_to_drop():
    """Hand-worked on three pairs. Attitude target 0.3 (ratios 0.9, 0.7, 0.5): pair 0 meets
    everything but the target (relative miss 0.6/0.3 = 2.0); pair 1 also misses the 30 deg
    phase margin; pair 2 misses the deflection bound ((0.2 - 0.09)/0.09 = 1.22), the phase
    margin, the damping floor and the target. The smallest largest relative miss is pair
    2's 1.22, yet it breaks four requirements; relaxing the target alone admits pair 0."""
    c = Constraints(limit=0.1, backoff=0.01, rate=None, pm=30.0, gm=None, disk=None,
                    damping=0.1, ratio=0.3)
    s = _screen()
    assert c.least_violating(s) == 2
    assert c.relaxation(s) == (("attitude",), 0)
    # a 70 deg floor: relaxing the phase margin alone admits pairs 0 and 1 (misses 10 and
    # 45 deg); pair 0 misses it least. Relaxing the deflection admits nothing (pair 2 also
    # misses the damping floor).
    c2 = Constraints(0.1, 0.01, None, 70.0, None, None, 0.1, None)
    assert c2.relaxation(s) == (("phase_margin",), 0)
    # no single relaxation suffices with a 70 deg floor, a 0.25 damping floor and a 0.8
    # target: pair 0 misses pm (10/70) and the target (0.1/0.8), pair 1 pm (45/70) and the
    # damping floor (0.05/0.25); relaxing {pm, target} admits pair 0 with the smaller miss
    c3 = Constraints(0.1, 0.01, None, 70.0, None, None, 0.25, 0.8)
    assert not any(c3.feasible(s, (k,)).any() for k in c3.violations(s))
    assert c3.relaxation(s) == (("phase_margin", "attitude"), 0)
    # unknown (NaN) figures never meet a requirement on them
    s_nan = _screen(pm=[np.nan, 25.0, 10.0])
    assert c2.relaxation(s_nan) == (("phase_margin",), 1)


class _Search:
    """A stand-in WorstCaseSearch with given worst values."""

    def __init__(self, peak, rate, psi, span=(0.3, 0.7)):
        from robustyaw.sim.worst import WorstMember
        m = {"tau1": 0.001, "tau2": 0.03, "zeta": 0.1, "a_error_t0": 0.0, "a_error_t1": 0.0}
        self.t_span = span
        self.worst = {k: WorstMember(k, v, m, v, v, True) for k, v in
                      (("peak_delta", peak), ("peak_delta_rate", rate), ("psi_t1", psi))}


def test_check_requirements_pass_fail_margins():
    sc = Scenario.paper()
    bm = box_margins(sc, 0.5919, 0.4792, n_grid=2, n_times=3)
    lim = sc.delta_limit
    bound = lim - sc.requirements.backoff(lim)
    ok = check_requirements(sc, (0.5919, 0.4792), certified=True, fragility=0.4,
                            search=_Search(bound - 1e-4, 4.0, 0.05), margins=bm, damping=0.3)
    assert ok.row("deflection").verdict is Verdict.MET
    assert ok.row("deflection").margin == pytest.approx(1e-4)
    assert ok.row("deflection_rate").verdict is Verdict.NOT_STATED
    assert ok.row("finite_burn_envelope").verdict is Verdict.NOT_COMPUTED and not ok.all_met
    bad = check_requirements(sc, (0.5919, 0.4792), certified=True, fragility=0.4,
                             search=_Search(bound + 2e-3, 4.0, 0.05), margins=bm, damping=0.05)
    assert bad.row("deflection").verdict is Verdict.NOT_MET
    assert bad.row("deflection").margin == pytest.approx(-2e-3)
    assert bad.row("damping").verdict is Verdict.NOT_MET
    assert {"deflection", "damping"} <= {r.name for r in bad.failed}
    # the envelope row: a bound within the limit passes, one above fails, by how much
    env_ok = EnvelopeBounds(True, lim - 0.01, math.inf, math.inf, (0.3, 0.7),
                            "certified finite-burn envelope (robustyaw.timevarying.envelope)")
    fake = type("C", (), {"delta_peak_rad": lim - 0.01, "delta_rate_peak_rad_s": math.inf,
                          "psi_t1_rad": math.inf, "t_span_s": (0.3, 0.7), "certified": True,
                          "box": sc.actuator_box})()
    filled = ok.with_envelope(sc, fake)
    assert filled.envelope == env_ok and filled.row("finite_burn_envelope").verdict is Verdict.MET
    assert filled.all_met


def test_envelope_adapter_refuses_another_claim():
    # a certificate about another window (or box) does not prove the scenario's claim
    sc = Scenario.paper()
    fake = type("C", (), {"delta_peak_rad": 0.05, "delta_rate_peak_rad_s": 1.0,
                          "psi_t1_rad": 0.05, "t_span_s": (0.4, 0.7), "certified": True,
                          "box": sc.actuator_box})()
    env = certified_envelope(sc, fake)
    assert not env.certified and math.isinf(env.delta_peak_rad) and "0.4" in env.reason
    fake.t_span_s = (0.3, 0.7)
    fake.box = ((0.001, 0.005), sc.tau2, sc.zeta)
    assert not certified_envelope(sc, fake).certified


def test_search_is_deterministic_and_beats_its_seeds():
    sc = Scenario.paper()
    mc = monte_carlo(0.9428, 0.2253, sc, n=60, seed=3, dt=2e-4)
    a = worst_case_search(0.9428, 0.2253, sc, seeds=mc.samples, max_iter=12)
    b = worst_case_search(0.9428, 0.2253, sc, seeds=mc.samples, max_iter=12)
    assert a.to_dict() == b.to_dict()
    # issue 15: on the burn window from t0 = 0.3 s, (0.9428, 0.2253) reach 0.0920 rad at
    # tau1 = 0.001, tau2 = 0.03, zeta = 0.1 (over the 5 deg limit)
    assert a.value("peak_delta") == pytest.approx(0.0920, abs=2e-4)
    m = a.worst["peak_delta"].member
    assert (m["tau1"], m["tau2"], m["zeta"]) == (0.001, 0.03, 0.1)
    # worst found >= every seed and every corner (re-simulated here at the same step)
    c = box_draws(sc.tau1, sc.tau2, sc.zeta, 8)
    pool = np.vstack([c, mc.samples])
    e = simulate_extremes(0.9428, 0.2253, pool[:, 0], pool[:, 1], pool[:, 2],
                          vehicle=sc.vehicle, t0=0.3, t_final=0.7, dt=1e-4)
    assert a.value("peak_delta") >= e.delta_abs_max.max() - 1e-9
    assert a.value("peak_delta_rate") >= e.delta_rate_abs_max.max() - 1e-9
    assert a.value("psi_t1") >= np.abs(e.psi_final).max() - 1e-9


def test_search_finds_an_interior_worst_and_the_a_error_band():
    # a box with a relative error on a: the search moves e(t) to the band's edge when that
    # raises |psi(t1)| (less control effectiveness corrects less), and it beats every corner
    # of the actuator box with e = 0
    sc = Scenario(tau1=(0.002, 0.008), tau2=(0.015, 0.025), zeta=(0.2, 0.5), t=(0.3, 0.7),
                  a_rel_error=0.2)
    s = worst_case_search(0.6, 0.45, sc, max_iter=15)
    w = s.worst["psi_t1"]
    assert abs(w.member["a_error_t0"]) > 0 or abs(w.member["a_error_t1"]) > 0
    c = box_draws(sc.tau1, sc.tau2, sc.zeta, 8)
    e = simulate_extremes(0.6, 0.45, c[:, 0], c[:, 1], c[:, 2], vehicle=sc.vehicle,
                          t0=0.3, t_final=0.7, dt=1e-4)
    assert w.value > np.abs(e.psi_final).max()


def test_unmeetable_requirements_are_reported_with_the_binding_one():
    """Issue 15: a 0.4 s window cannot correct 2.5 deg within 5 deg of engine travel. Asked
    for |psi(t1)| <= 0.5 |psi(t0)|, the report says the attitude requirement binds, by how
    much, and never presents the target as met."""
    from robustyaw.report import render_report
    from robustyaw.study import run_study

    d = Scenario.paper().to_dict()
    d["name"] = "short window, attitude target"
    d["requirements"] = {"psi_ratio_max": 0.5}
    sc = Scenario.from_dict(d)
    study = run_study(sc, fast=True, strict=True,
                      skip=("paper", "witness", "time_varying_region", "time_varying",
                            "checks", "actuator_map", "finite_burn"))
    data = study.to_dict()
    # the fewest requirements to relax are named (in this coarse fast run the deflection
    # bound binds too; the full design: test_attitude_target_alone_binds), and the pair
    # shown meets every other one
    binding = data["design"]["binding"]
    assert data["design"]["feasible"] is False and "attitude" in binding
    rec = next(p for p in data["gain_pairs"] if p["label"] == "recommended")
    rows = {r["name"]: r for r in rec["requirements"]["rows"]}
    att = rows["attitude"]
    assert att["verdict"] == "not met" and att["required"] == 0.5
    assert all(r["verdict"] in ("met", "not stated", "not computed") for k, r in rows.items()
               if k not in binding and k != "finite_burn_envelope"), rows
    # by how much: the search's worst |psi(t1)|/|psi(t0)| minus the target
    assert att["margin"] == pytest.approx(0.5 - att["achieved"]) and att["achieved"] > 1.0
    html = render_report(study).to_html()
    assert "NO certified gain pair meets them all" in html
    assert "Best compromise, NOT every requirement met" in html   # the first screen says so
    assert "|psi(0.7 s)| / |psi(0.3 s)| &lt;= target" in html or \
        "|psi(0.7 s)| / |psi(0.3 s)| <= target" in html
    assert "NOT MET (by " in html             # the requirement table: by how much


def test_real_envelope_through_the_adapter_is_claim_checked():
    """The adapter reads robustyaw.timevarying.envelope's certificate: its bounds count for
    the claim it was computed for (these gains, this scenario), never for another."""
    from robustyaw.timevarying.envelope import burn_envelope

    sc = Scenario(tau1=(0.002, 0.003), tau2=(0.02, 0.022), zeta=(0.3, 0.35), t=(0.5, 0.6))
    env = burn_envelope(sc, (1.33, 0.2), max_boxes=4)
    b = certified_envelope(sc, env, (1.33, 0.2))
    assert b.certified and b.delta_peak_rad == env.delta_peak_rad
    assert b.psi_t1_rad == env.psi_t1_rad
    other = certified_envelope(sc, env, (1.0, 0.2))           # other gains: not this claim
    assert not other.certified and "another claim" in other.reason
    # a forged certificate (its status still says certified) with halved bounds: the
    # adapter's own re-check in balls refuses it, whatever the certificate says of itself
    import dataclasses

    forged = dataclasses.replace(env, bounds=env.bounds * 0.5)
    fb = certified_envelope(sc, forged, (1.33, 0.2))
    assert not fb.certified and "ball arithmetic" in fb.reason and math.isinf(fb.delta_peak_rad)
    wider = Scenario(tau1=(0.002, 0.004), tau2=(0.02, 0.022), zeta=(0.3, 0.35), t=(0.5, 0.6))
    assert not certified_envelope(wider, env, (1.33, 0.2)).certified
    # with several certificates each bound is the smallest certified one
    loose = type("C", (), {"delta_peak_rad": 10.0, "delta_rate_peak_rad_s": 0.1,
                           "psi_t1_rad": 10.0, "t_span_s": (0.5, 0.6), "certified": True})()
    both = certified_envelope(sc, [env, loose], (1.33, 0.2))
    assert both.delta_peak_rad == env.delta_peak_rad and both.delta_rate_peak_rad_s == 0.1


@pytest.mark.slow
def test_attitude_target_alone_binds():
    """Issue 15's example on the full design: 0.4 s of burn cannot halve the 2.5 deg yaw
    error within the engine travel. The attitude target is the one requirement to relax;
    the gains shown meet every other stated requirement (deflection with its back-off,
    30 deg phase margin, 6 dB gain margin, damping floor) over the box, and their
    correction is the best the design finds without the target (the same search)."""
    from robustyaw.study import run_study

    skip = ("paper", "witness", "time_varying_region", "time_varying", "checks",
            "actuator_map", "finite_burn", "simulation")
    d = Scenario.paper().to_dict()
    d["requirements"] = {"psi_ratio_max": 0.5}
    asked = run_study(Scenario.from_dict(d), strict=True, skip=skip).to_dict()
    plain = run_study(Scenario.paper(), strict=True, skip=skip).to_dict()
    assert asked["design"]["feasible"] is False and asked["design"]["binding"] == ["attitude"]
    assert plain["design"]["feasible"] is True
    rows = {r["name"]: r for r in next(p for p in asked["gain_pairs"]
                                       if p["label"] == "recommended")["requirements"]["rows"]}
    assert rows["attitude"]["verdict"] == "not met" and rows["attitude"]["achieved"] > 0.5
    assert all(r["verdict"] in ("met", "not stated") for k, r in rows.items()
               if k != "attitude"), rows
    assert asked["recommended"] == plain["recommended"]
    assert any("attitude target" in n and "cannot be met" in n for n in asked["design"]["notes"])

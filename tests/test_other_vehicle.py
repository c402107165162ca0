"""The whole pipeline on a vehicle that is not the paper's (examples/scenarios/other_vehicle.toml).

A user brings their own stage: another a_psidelta(t) (linear in t), a longer burn
(1-3 s), another actuator box and a 7 deg engine limit. Every stage must take its
members from that scenario; the answers are cross-checked against eigenvalues of the
closed-loop matrices (independent of the D-partition and of the value-set engine).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.model.scenario import Scenario
from robustyaw.report import render_report
from robustyaw.study import is_paper_scenario, run_study

FILE = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "other_vehicle.toml"


@pytest.fixture(scope="module")
def scenario():
    return Scenario.from_toml(FILE)


@pytest.fixture(scope="module")
def study(scenario):
    return run_study(scenario, fast=True, strict=True)


def test_the_file_is_the_vehicle_it_describes(scenario):
    v = scenario.vehicle
    # a_psidelta = -2.4 - 0.5 t: -2.9 at t = 1 s, -3.9 at t = 3 s (the file's comment)
    assert v.a_psidelta(1.0) == pytest.approx(-2.9) and v.a_psidelta(3.0) == pytest.approx(-3.9)
    assert scenario.a_range == pytest.approx((-3.9, -2.9))
    assert v.delta_limit == pytest.approx(math.radians(7.0), rel=1e-3)
    assert not is_paper_scenario(scenario)


def test_certified_cells_hold_only_stable_members_of_this_vehicle(study, scenario):
    rng = np.random.default_rng(7)
    cert = study.region.certified
    cells = cert.cells
    assert cells.shape[0] > 0
    idx = rng.integers(0, cells.shape[0], 300)
    c = cells[idx]
    kp = rng.uniform(c[:, 0], c[:, 1])
    kd = rng.uniform(c[:, 2], c[:, 3])
    t = rng.uniform(*scenario.t, 300)
    A = closed_loop_matrix(rng.uniform(*scenario.tau1, 300), rng.uniform(*scenario.tau2, 300),
                           rng.uniform(*scenario.zeta, 300), scenario.vehicle.a_psidelta(t),
                           kp, kd)
    assert np.linalg.eigvals(A).real.max() < 0


def test_gains_beyond_the_sampled_region_have_an_unstable_member(study, scenario):
    """Above the region's lower Kd boundary nothing is claimed; below it (Kd small for a
    large Kp) a box corner at the burn's end is unstable: eigenvalues say so."""
    samp = study.region.sampled
    kp = 20.0
    kd = 0.05
    assert not samp.contains(kp, kd)
    corners = [(a, b, z) for a in scenario.tau1 for b in scenario.tau2 for z in scenario.zeta]
    worst = max(np.linalg.eigvals(closed_loop_matrix(*c, scenario.vehicle.a_psidelta(t), kp,
                                                     kd)).real.max()
                for c in corners for t in scenario.t)
    assert worst > 0


def test_report_follows_this_vehicle(study, scenario):
    assert not study.is_paper
    d = study.to_dict()
    # the window cuts the region at Kd = 3 s: the report says so instead of presenting
    # the window's edge as the region's extent
    edges = {e["edge"] for e in d["region"]["sampled"]["window_edges_reached"]}
    assert "kd_max" in edges
    rec = d["recommended"]
    assert study.region.certified.contains(rec["kp"], rec["kd_s"])
    for run in d["simulations"]["runs"]:
        assert run["delta_limit_rad"] == pytest.approx(scenario.vehicle.delta_limit)
        a = run["actuator"]
        assert scenario.tau1[0] <= a["tau1_s"] <= scenario.tau1[1]
    html = render_report(study).to_html().lower()
    assert "paper" not in html and "gain window too small" in html
    assert "7 deg" in html or "7.00 deg" in html


def test_every_time_axis_and_criterion_is_on_this_burn(study, scenario):
    """Issue 15: on this vehicle every simulation, Monte Carlo, search and criterion runs on
    its 1-3 s burn from the vehicle's initial state at 1 s, and the limit lines say 7 deg."""
    import matplotlib

    matplotlib.use("Agg")
    d = study.to_dict()
    assert d["scenario"]["simulation_span_s"] == [1.0, 3.0]
    for run in d["simulations"]["runs"]:
        assert run["t_span_s"] == [1.0, 3.0]
    for pair in d["gain_pairs"]:
        assert pair["monte_carlo"]["t_span_s"] == [1.0, 3.0]
        assert pair["worst_case_search"]["t_span_s"] == [1.0, 3.0]
        assert pair["requirements"]["t_span_s"] == [1.0, 3.0]
    assert d["design"]["t_span_s"] == [1.0, 3.0]

    def spans(o, path=""):  # every key naming a time span, anywhere in results.json
        if isinstance(o, dict):
            for k, v in o.items():
                if "span" in k:
                    yield f"{path}/{k}", v
                yield from spans(v, f"{path}/{k}")
        elif isinstance(o, list):
            for i, v in enumerate(o):
                yield from spans(v, f"{path}[{i}]")

    found = dict(spans(d))
    assert found and all(v == [1.0, 3.0] for v in found.values()), found
    assert "|psi(3 s)|/|psi(1 s)|" in d["design"]["tradeoff"]["criterion"]
    sim = next(iter(study.simulations.values()))
    assert sim.t[0] == 1.0 and sim.t[-1] == 3.0
    assert sim.psi[0] == scenario.vehicle.psi0 and sim.psi_rate[0] == scenario.vehicle.psi_rate0
    labels = [t.get_text() for ax in sim.plot().axes if ax.get_legend()
              for t in ax.get_legend().get_texts()]
    assert "engine limit +-7 deg" in labels
    mc = study.monte_carlo["recommended"]
    assert mc.t_span == (1.0, 3.0)
    labels = [t.get_text() for ax in mc.plot().axes if ax.get_legend()
              for t in ax.get_legend().get_texts()]
    assert "engine limit +-7 deg" in labels
    ax = study.design.tradeoff.plot()
    assert ax.get_ylabel() == "worst |psi(3 s)| / |psi(1 s)|"
    assert any("7 deg" in t.get_text() for t in ax.get_legend().get_texts())


def test_front_pairs_carry_certified_peaks_above_their_sampled_ones(study):
    """Issue 15 item 5, on this vehicle: the phase-margin front shows a certified peak
    |delta| beside the sampled one. A certified bound over the whole box can never be below
    the peak of a simulated member (the design set's peak): sampled and certified
    cross-check. The pairs
    certified first are those meeting the scenario's 30 deg floor; the rest of the front
    says why it has none."""
    from robustyaw.study.tasks import front_pairs

    rows = study.to_dict()["design"]["tradeoff"]["margin_front"]
    budget = study.settings.front_envelopes
    chosen = front_pairs(study.design, budget)
    assert 0 < len(chosen) <= budget and len(set(chosen)) == len(chosen)
    floor = study.scenario.requirements.phase_margin_min_deg  # 30 deg by default
    meets = {(r["kp"], r["kd_s"]) for r in rows if r["kp"] is not None
             and r["pm_min_deg"] >= floor}
    assert set(chosen) <= meets or meets <= set(chosen)
    certified = 0
    for r in rows:
        b = r["certified_peak_delta_rad"]
        if b is not None:
            certified += 1
            assert (r["kp"], r["kd_s"]) in chosen and b >= r["peak_delta_rad"]
        else:
            assert r["certified_peak_note"]
    assert certified >= 1
    env = study.front_envelopes[chosen[0]]
    assert env.certified and env.t_span_s == tuple(study.scenario.simulation_span)

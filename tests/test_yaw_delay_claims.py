"""One claim with a loop delay: margins, requirement rows and results of the delayed loop.

With ``loop_delay = [lo, hi]`` in the scenario the sampled margins are of
``L(jw) exp(-jw hi)`` (cross-checked here against the undelayed margins: a pure delay keeps
``|L|``, so the gain crossovers stay and each phase margin drops by exactly ``w_c hi``,
and against the argument principle for stability), and what rests on proofs about the
loop without the delay (the finite-burn envelope, the LMI certificates, the dominant
damping) is never shown as certified for the delayed loop.
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from robustyaw.design.check import NOT_WITH_DELAY, Verdict, _envelope_row, certified_envelope
from robustyaw.design.margins import box_margins, screening_margins
from robustyaw.model.scenario import Scenario
from robustyaw.report.first_screen import recommendation_card
from robustyaw.sim.delayed import loop_delay_of
from robustyaw.study.results import WITHOUT_DELAY, _undelayed

PAPER = Scenario.paper()
OTHER_DELAY = Scenario.from_toml("examples/scenarios/other_vehicle_delay.toml")


@pytest.mark.parametrize("sc, gains, T", [(PAPER, (0.5806, 0.4322), 0.02),
                                          (OTHER_DELAY, (2.0, 0.5), 0.03)])
def test_delayed_margins_against_the_undelayed_ones(sc, gains, T):
    m0 = box_margins(sc, *gains, n_grid=2, n_times=3, loop_delay=0.0)
    m1 = box_margins(sc, *gains, n_grid=2, n_times=3, loop_delay=T)
    assert m1.loop_delay == T and m1.to_dict()["loop_delay_s"] == T
    ok = m0.stable & m1.stable
    assert ok.all()
    # the gain crossover is unchanged by a pure delay; the phase margin drops by w_c T
    assert np.allclose(m1.values["wgc"], m0.values["wgc"], rtol=1e-9)
    drop = m0.values["pm"] - m1.values["pm"]
    assert np.allclose(drop, np.degrees(m0.values["wgc"] * T), atol=1e-6)
    # so the remaining delay margin PM / w_c is the undelayed one minus T
    assert np.allclose(m0.values["delay"] - m1.values["delay"], T, atol=1e-9)
    # the loop of a member includes the delay factor
    w = np.array([1.0, 10.0])
    assert np.allclose(m1.loop(0, w), m0.loop(0, w) * np.exp(-1j * w * T))


def test_delayed_stability_flag_beyond_the_delay_margin():
    """The paper's gains: certified delay margin 0.111 s over the box (README); at a loop
    delay of 0.2 s the delayed loop of a sampled member is unstable (argument principle),
    and the screening margins are then 0."""
    m = box_margins(PAPER, 1.33, 0.2, n_grid=2, n_times=3, loop_delay=0.2)
    assert not m.stable.all()
    assert m.worst("pm")[0] == 0.0
    s = screening_margins(PAPER, [1.33], [0.2], loop_delay=0.2)
    assert s["pm"][0] == 0.0
    # the crossover test against the argument principle at sampled members and delays
    from robustyaw.analyses.quasipolynomial import unstable_root_count
    from robustyaw.family.frozen import characteristic_coefficients

    for T in (0.05, 0.1, 0.12, 0.3):
        bm = box_margins(PAPER, 1.33, 0.2, n_grid=2, n_times=3, loop_delay=T)
        t1, t2, z, _, a = bm.members.T
        p0, p1, p2 = characteristic_coefficients(t1, t2, z, a)
        co = np.stack([p0, 1.33 * p1 + 0.2 * p2], axis=1)
        ap = unstable_root_count(co, np.broadcast_to([0.0, T], (len(a), 2))) == 0
        assert np.array_equal(bm.stable, ap), T
    # default: the scenario's worst delay
    assert box_margins(OTHER_DELAY, 2.0, 0.5, n_grid=2, n_times=3).loop_delay == 0.03
    assert loop_delay_of(OTHER_DELAY) == 0.03


def _envelope(sc, certified=True):
    return SimpleNamespace(certified=certified, t_span_s=tuple(sc.simulation_span),
                           delta_peak_rad=0.05, delta_rate_peak_rad_s=1.0, psi_t1_rad=0.01,
                           box=sc.actuator_box, reason="", claim=None)


def test_envelope_row_not_certified_with_the_loop_delay():
    plain = dataclasses.replace(OTHER_DELAY, loop_delay=None)
    ok = certified_envelope(plain, _envelope(plain))
    assert ok.certified and ok.delta_peak_rad == 0.05
    env = certified_envelope(OTHER_DELAY, _envelope(OTHER_DELAY))
    assert not env.certified and math.isinf(env.delta_peak_rad)
    assert env.reason.startswith(NOT_WITH_DELAY) and "0.05" in env.reason
    row = _envelope_row(env, OTHER_DELAY.delta_limit)
    assert row.verdict is Verdict.NOT_COMPUTED and row.evidence == "not certified"
    assert NOT_WITH_DELAY in row.label and not row.to_dict()["passed"]


def test_results_and_first_screen_never_certify_the_delayed_loop():
    tv = {"verdict": "certified stable", "certified": True, "certified_fraction": 1.0,
          "decay_rate_per_s": 0.3}
    assert _undelayed(dict(tv), PAPER) == tv              # no delay: unchanged
    out = _undelayed(dict(tv), OTHER_DELAY, ("certified", "verdict", "certified_fraction",
                                            "decay_rate_per_s"))
    assert out["certified"] is False and out["verdict"] == "not certified"
    assert out["certified_without_delay"] is True and out["certified_fraction"] == 0.0
    assert out["loop_delay_note"] == WITHOUT_DELAY and "WITHOUT" in WITHOUT_DELAY
    pair = {"label": "recommended", "time_varying": out, "certified_frozen_time": True,
            "margins": {"phase_margin_deg": 40.0, "loop_delay_s": 0.03},
            "worst_damping": 0.3,
            "requirements": {"rows": [], "envelope": {
                "certified": False, "reason": f"{NOT_WITH_DELAY}: about the undelayed loop",
                "t_span_s": [1.0, 3.0], "delta_peak_rad": None}}}
    card = recommendation_card({"recommended": {"kp": 2.0, "kd_s": 0.5},
                                "gain_pairs": [pair], "scenario": {}})
    rows = {r["item"]: r for r in card["rows"]}
    tv_row = rows["for all time, any a(t) within the rate bound"]
    assert tv_row["tag"] == "NOT CERTIFIED" and "loop delay" in tv_row["value"]
    burn = [r for k, r in rows.items() if k.startswith("finite burn")]
    assert burn and burn[0]["tag"] == "NOT CERTIFIED" and NOT_WITH_DELAY in burn[0]["value"]
    assert all(r["tag"] != "CERTIFIED" for k, r in rows.items() if k != "frozen-time "
               "stability, whole box")
    assert any("0.03 s late" in k for k in rows)
    assert "worst dominant damping (loop without the delay)" in rows


def test_design_says_when_the_damping_floor_is_not_certified():
    from robustyaw.design.check import RequirementCheck, RequirementRow
    from robustyaw.design.recommend import _damping_notes

    def check(verdict, evidence, achieved, delay=0.0):
        row = RequirementRow("damping", "certified dominant damping >= floor", "-", 0.1,
                             achieved, verdict, None, evidence)
        return RequirementCheck(1.0, 0.2, (0.3, 0.7), (row,), None, delay)

    assert _damping_notes(PAPER, check(Verdict.MET, "certified", 0.27)) == []
    (note,) = _damping_notes(PAPER, check(Verdict.NOT_MET, "certified", 0.067))
    assert "not certified (certified 0.067" in note and "does not move on" in note
    (note,) = _damping_notes(PAPER, check(Verdict.NOT_MET, "not certified", None))
    assert "not certified (not certified;" in note
    (note,) = _damping_notes(OTHER_DELAY, check(Verdict.NOT_COMPUTED, "not certified", None,
                                                0.03))
    assert "without the delay" in note and NOT_WITH_DELAY in note


def test_gain_pair_data_keeps_undelayed_damping_proofs_aside():
    from robustyaw.study.results import gain_pair_data

    row = {"certified": True, "certified_dominant_damping": {"certified": True, "value": 0.3},
           "certified_decay_rate": 0.2, "worst_pm": 30.0, "margins_loop_delay_s": 0.03}
    plain = gain_pair_data("recommended", (2.0, 0.5), design_row=row, scenario=PAPER)
    assert plain["certified_dominant_damping"]["value"] == 0.3
    assert plain["certified_decay_rate_per_s"] == 0.2
    out = gain_pair_data("recommended", (2.0, 0.5), design_row=row, scenario=OTHER_DELAY)
    assert out["certified_dominant_damping"] is None and out["certified_decay_rate_per_s"] is None
    assert out["certified_dominant_damping_without_delay"]["value"] == 0.3
    assert out["certified_decay_rate_per_s_without_delay"] == 0.2
    assert out["margins"]["loop_delay_s"] == 0.03

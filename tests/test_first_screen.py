"""The first screen's outcome and recommendation card from results.json data (no study run).

The data are hand-made dicts in the shape of ``results.json``: what is checked is the
wording and the labels, so a sliver is zoomed and called one, nothing certified is said
plainly with its witness and advice, and no badge is given to an empty statement.
"""

from __future__ import annotations

import pytest

from robustyaw.report.answer import answer
from robustyaw.report.figures_answer import first_screen_figure, margin_zoom
from robustyaw.report.first_screen import outcome, outcome_kind, recommendation_card

WINDOW = ((0.0, 70.0), (0.0, 3.0))
BOX = {"tau1": [0.2, 1.0], "tau2": [0.01, 0.03], "zeta": [0.001, 0.4]}


def _data(cert: dict, sampled_area: float = 0.5, recommended=None, pairs=(), witness=None,
          tvr=None) -> dict:
    return {
        "scenario": {"kp_range": list(WINDOW[0]), "kd_range": list(WINDOW[1]), **BOX,
                     "vehicle": {"delta_limit": 0.0873}},
        "region": {"available": True, "certified_fraction": 0.4,
                   "certified": {"polygons": [], "n_cells": 0, **cert},
                   "sampled": {"area_s": sampled_area, "kp_extent": [0.0, 1.1],
                               "kd_extent_s": [0.0, 1.3], "polygons": [],
                               "window_edges_reached": []}},
        "recommended": recommended, "gain_pairs": list(pairs),
        "design": {"reason": "nothing is certified", "method": "m"},
        "witness": witness or {"available": False}, "unavailable": {},
        "time_varying_region": tvr,
    }


# the sliver: area ~0.0079 s, Kp [0.006, 0.109]
SLIVER = {"area_s": 0.0079, "kp_extent": [0.006, 0.109], "kd_extent_s": [0.05, 0.3]}
WITNESS = {"available": True, "kp": 8.8, "kd_s": 0.15, "abscissa_per_s": 1.24,
           "member": {"t_s": 0.7, "tau1_s": 0.6, "tau2_s": 0.03, "zeta": 0.4}}


def test_outcome_kinds():
    assert outcome_kind(_data(SLIVER)["region"], WINDOW) == "sliver"
    big = {"area_s": 60.0, "kp_extent": [0.8, 49.4], "kd_extent_s": [0.08, 2.35]}
    assert outcome_kind(_data(big)["region"], WINDOW) == "region"
    assert outcome_kind(_data({"area_s": 0.0})["region"], WINDOW) == "none"
    assert outcome_kind({"available": False}, WINDOW) == "unavailable"


def test_nothing_certified_is_said_plainly_with_the_witness_and_what_would_help():
    d = _data({"area_s": 0.0, "kp_extent": None, "kd_extent_s": None}, sampled_area=0.0,
              witness=WITNESS)
    d["scenario"]["kp_range"] = [2.0, 70.0]
    o = outcome(d)
    assert o["kind"] == "none" and o["evidence"] == "not certified"
    assert o["headline"].startswith("Nothing is certified")
    assert any("Kp = 8.8, Kd = 0.15 s is unstable" in x for x in o["details"])
    # the witness sits on the upper bound of tau2 and of zeta: the advice names them
    assert "upper bound of tau2" in o["advice"][0] and "upper bound of zeta" in o["advice"][0]
    assert "starts at Kp = 2" in o["advice"][1]
    a = answer(d)
    assert all(r["evidence"] != "certified" for r in a["ranges"])   # no badge on nothing
    assert a["card"]["available"] is False
    assert "computation failed" not in str(a)


def test_an_empty_time_varying_region_gets_no_certified_badge():
    tvr = {"available": True, "kind": "certified cells", "n_cells": 0, "area_s": 0.0,
           "frozen_area_s": 0.0079, "n_failed": 0, "budget_exhausted": False}
    rows = answer(_data(SLIVER, tvr=tvr))["ranges"]
    row = next(r for r in rows if r["item"].startswith("time-varying"))
    assert row["evidence"] == "not certified" and "0 s in 0 cells" not in row["value"]


def test_card_tolerates_absent_fields_and_shows_requirements_when_given():
    rec = {"kp": 0.05, "kd_s": 0.2}
    c = recommendation_card(_data(SLIVER, recommended=rec,
                                  pairs=[{"label": "recommended", "kp": 0.05, "kd_s": 0.2}]))
    assert c["available"] and c["rows"] == [] and c["requirements"] == []
    pair = {"label": "recommended", "kp": 0.05, "kd_s": 0.2, "certified_frozen_time": True,
            "fragility_radius": 0.0,
            "finite_burn": {"certified": True, "delta_bound_rad": 0.13, "window_s": [0.3, 0.7]},
            "requirements": [
                {"name": "phase margin", "required": ">= 30 deg", "achieved": "11.3 deg",
                 "passed": False, "worst_member": {"tau1": 0.001, "zeta": 0.1},
                 "evidence": "sampled evidence"},
                {"name": "deflection rate", "required": "<= 200 deg/s", "passed": None}]}
    c = recommendation_card(_data(SLIVER, recommended={**rec, "why": "the limit binds"},
                                  pairs=[pair]))
    assert c["why"] == "the limit binds"
    rows = {r["item"]: r for r in c["rows"]}
    # zero distance to the boundary is not a certified margin
    assert rows["distance to the certified boundary"]["evidence"] == "not certified"
    # a certified bound above the limit does not certify the limit
    fb = next(r for k, r in rows.items() if k.startswith("finite burn"))
    assert fb["evidence"] == "not certified" and "above" in fb["value"]
    assert [r["status"] for r in c["requirements"]] == ["fail", "not checked"]
    assert c["requirements"][0]["worst_member"] == "tau1 = 0.001, zeta = 0.1"


@pytest.mark.parametrize("kind", ["region", "sliver", "none"])
def test_first_screen_figure_shows_the_certified_extent(kind):
    poly = [[0.006, 0.05], [0.109, 0.05], [0.109, 0.3], [0.006, 0.3], [0.006, 0.05]]
    cert = dict(SLIVER, polygons=[poly] if kind != "none" else [])
    region = {"certified": cert, "sampled": {"polygons": []}}
    fig = first_screen_figure(kind, region, WINDOW, {"recommended": (0.05, 0.2)}
                              if kind != "none" else {}, margin=0.02, witness=WITNESS)
    top = fig.axes[0]
    if kind == "sliver":   # zoomed: the certified extent fills the upper panel
        x0, x1 = top.get_xlim()
        assert x0 <= 0.006 and x1 >= 0.109 and x1 - x0 < 0.2
    elif kind == "region":
        assert top.get_xlim() == WINDOW[0]
        (zx, zy) = fig.axes[1].get_xlim(), fig.axes[1].get_ylim()
        assert zx[1] - zx[0] < 0.2 and zy[1] - zy[0] < 0.2   # the zoom shows the margin
    else:
        assert any("witness" in t.get_text() for t in fig.legends[0].get_texts()) if \
            fig.legends else any("witness" in h for h in
                                 fig.axes[1].get_legend_handles_labels()[1] +
                                 [t.get_text() for t in fig.axes[1].get_legend().get_texts()])


def test_margin_zoom_keeps_the_circle_whole_and_inside_the_window():
    (x0, x1), (y0, y1) = margin_zoom((1.0, 0.2), 0.1, WINDOW)
    assert x0 <= 0.9 and x1 >= 1.1 and y0 <= 0.1 and y1 >= 0.3 and y0 >= 0.0


def test_simulation_figure_reads_the_simulation_state_rows():
    from robustyaw.report.figures_loop import _STATE_ROWS
    from robustyaw.sim.integrate import STATES

    assert all(STATES[i] == name for name, i in _STATE_ROWS.items())

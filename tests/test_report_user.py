"""Tests of the report (robustyaw.report) over a real study of a user's box (fast mode):
a box that excludes the paper's actuator (tau1 = 0.001 s, zeta = 0.4), named with HTML
markup (every test here also sees the name shown literally, never interpreted). The study
runs once per module, in parallel with test_report.py's study of the paper's scenario.
"""

from __future__ import annotations

import dataclasses
import json
import re

import jsonschema
import markupsafe
import pytest
from report_checks import (
    check_finite_burn_bound_is_never_below_the_monte_carlo_max,
    check_results_json_against_the_schema,
    check_status_words_follow_the_recommended_gains,
    check_witness_is_outside_the_certified_region_and_really_unstable,
    pdf_text,
)

from robustyaw.model.scenario import Scenario
from robustyaw.report import render_report, results_schema
from robustyaw.study import TASKS, StudySettings, run_study

#: Markup in the scenario's name: the documents must show it as text.
NAME = '<script>alert("x")</script> & <b>bold</b>'
#: A user's box excluding the paper's actuator (tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4).
USER = Scenario(tau1=(0.002, 0.02), tau2=(0.01, 0.03), zeta=(0.45, 0.6), t=(0.35, 0.65),
                kp_range=(0.0, 40.0), kd_range=(0.0, 2.5), name=NAME)


@pytest.fixture(scope="module")
def user_study():
    return run_study(USER, fast=True, strict=True)


@pytest.fixture(scope="module")
def user_report(user_study):
    return render_report(user_study)


@pytest.fixture(scope="module")
def user_pdf(user_report):
    return user_report.to_pdf()


def test_results_json_validates_against_the_shipped_schema(user_report):
    check_results_json_against_the_schema(user_report)


def test_user_box_without_the_paper_actuator_never_mentions_the_paper(user_report, user_pdf):
    html = user_report.to_html().lower()
    pdf = " ".join(pdf_text(user_pdf)).lower()
    for text in (html, pdf):
        assert "paper" not in text and "default box" not in text
        assert not re.search(r"(?<!docs/)model\.md|anchors|shared/", text)
        # the paper's actuator values and gains (as the report writes them: "kp = 1.33");
        # a bare "1.33" can be part of a measured figure of the user's run (CI once matched one)
        assert not re.search(r"tau1 = 0\.001 s|zeta = 0\.4\b|kp = 1\.33\b|\(1\.33, 0\.2", text)
    data = json.loads(user_report.to_json())
    assert data["paper_reproduction"] is None and data["scenario"]["is_paper"] is False
    assert [p["label"] for p in data["gain_pairs"]] == ["recommended"]
    # the simulations use actuators of the user's box
    for run in data["simulations"]["runs"]:
        a = run["actuator"]
        assert USER.tau1[0] <= a["tau1_s"] <= USER.tau1[1]
        assert USER.zeta[0] <= a["zeta"] <= USER.zeta[1]


def test_status_words_follow_the_recommended_gains(user_report):
    check_status_words_follow_the_recommended_gains(user_report)


def test_witness_is_outside_the_certified_region_and_really_unstable(user_study):
    check_witness_is_outside_the_certified_region_and_really_unstable(user_study)


def test_user_text_is_escaped_in_html_and_pdf(user_report, user_pdf):
    assert user_report.data["scenario"]["name"] == NAME
    html = user_report.to_html()
    assert "<script>" not in html and "<b>bold" not in html
    assert str(markupsafe.escape(NAME)) in html
    text = " ".join(pdf_text(user_pdf)[0].split())
    assert '<script>alert("x")</script>' in text     # shown literally, not interpreted


def test_finite_burn_bound_is_never_below_the_monte_carlo_max(user_report):
    check_finite_burn_bound_is_never_below_the_monte_carlo_max(user_report)


def test_failed_task_makes_its_section_unavailable_and_skips_its_dependents(monkeypatch):
    import robustyaw.study as study

    def boom(scenario, settings):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(study, "task_region", boom)
    res = study.run_study(USER, fast=True, skip=("witness",))
    assert res.region is None and "solver exploded" in res.reason("region")
    assert res.reason("design").startswith("needs region")
    rep = render_report(res)
    jsonschema.validate(json.loads(rep.to_json()), results_schema())
    html = rep.to_html()
    assert "Not available:</strong> computation failed: RuntimeError: solver exploded" in html
    assert rep.display["region_figure"] is None and html.count("data:image/png") == 0
    with pytest.raises(RuntimeError, match="solver exploded"):
        study.run_study(USER, fast=True, strict=True)


def test_run_study_rejects_bad_options():
    with pytest.raises(ValueError, match="`jobs`"):
        run_study(Scenario.paper(), jobs=0)
    with pytest.raises(ValueError, match="`skip`"):
        run_study(Scenario.paper(), skip=("nonsense",))
    with pytest.raises(ValueError, match="`settings`"):
        run_study(Scenario.paper(), settings={"fast": True})
    with pytest.raises(ValueError, match="`settings` already states"):
        run_study(Scenario.paper(), settings=StudySettings.make(), fast=True)
    for name, bad in (("front_envelopes", -1), ("tv_region_solves", 2.5),
                      ("envelope_max_boxes", True), ("sim_rtol", 0.0), ("tv_max_boxes", 0)):
        with pytest.raises(ValueError, match=f"StudySettings.{name} must be"):
            dataclasses.replace(StudySettings.make(), **{name: bad})


def test_run_study_uses_the_settings_it_is_given():
    """Documented budgets are reachable from the API: the settings passed are the ones run
    and recorded in the manifest."""
    from robustyaw.report.manifest import build_manifest

    st = dataclasses.replace(StudySettings.make(fast=True, seed=7), front_envelopes=0,
                             tv_region_solves=3)
    study = run_study(Scenario.paper(), settings=st,
                      skip=tuple(t for t in TASKS if t != "region"))
    assert study.settings is st and study.region is not None
    rec = build_manifest(study)["settings"]
    assert (rec["seed"], rec["front_envelopes"], rec["fast"]) == (7, 0, True)
    assert rec["time_varying"]["region_max_solves"] == 3


def test_report_package_renders_without_importlib_or_analyses():
    from pathlib import Path

    import robustyaw.report as rep

    for f in Path(rep.__file__).parent.glob("*.py"):
        src = f.read_text()
        assert "import_module" not in src, f
        for stage in ("region.", "design.", "timevarying.", "sim.", "analyses."):
            assert f"from robustyaw.{stage}" not in src, (f, stage)

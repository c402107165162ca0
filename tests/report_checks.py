"""Checks of a rendered report shared by test_report.py (the paper's scenario) and
test_report_user.py (a user's box): each file runs its own study once, so the two studies
run in parallel on two test workers."""

from __future__ import annotations

import io
import json
import math

import jsonschema
import numpy as np
import pytest
from pypdf import PdfReader

from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.report import results_schema


def pdf_text(pdf: bytes) -> list[str]:
    """The text of every page of ``pdf``."""
    return [p.extract_text() for p in PdfReader(io.BytesIO(pdf)).pages]


def check_results_json_against_the_schema(rep) -> None:
    data = json.loads(rep.to_json())
    jsonschema.Draft202012Validator.check_schema(results_schema())
    jsonschema.validate(data, results_schema())
    assert data["schema_version"] == "1.2"
    assert len(rep.to_json().encode()) < 300_000
    # the scenario once: the manifest only names it
    assert "scenario" not in data["manifest"] and "scenario" not in data["region"]


def check_status_words_follow_the_recommended_gains(rep) -> None:
    data = json.loads(rep.to_json())
    rec = next(p for p in data["gain_pairs"] if p["label"] == "recommended")
    secs = {s["key"]: s for s in rep.display["sections"]}
    proved = any(c["verdict"] == "certified stable" for c in rec["checks"])
    assert (secs["certificates"]["evidence"] == "certified") == proved
    assert (secs["time_varying"]["evidence"] == "certified") == rec["time_varying"]["certified"]
    tv_row = next(r for r in rep.display["answer"]["recommended"]
                  if r["item"].startswith("time-varying"))
    assert (tv_row["evidence"] == "certified") == rec["time_varying"]["certified"]
    for s in secs.values():   # a badge never says certified for an unavailable section
        assert s["available"] or s["evidence"] == "not available"


def check_witness_is_outside_the_certified_region_and_really_unstable(study) -> None:
    w = study.witness
    m = w.member
    assert w.inside_certified is False
    # independent check of the member: eigenvalues of the closed-loop state matrix
    A = closed_loop_matrix(m["tau1"], m["tau2"], m["zeta"], m["a_psidelta"], m["kp"], m["kd"])
    assert np.linalg.eigvals(A).real.max() == pytest.approx(m["abscissa"], rel=1e-6)
    assert w.psi_growth > 10.0      # the frozen simulation diverges


def check_finite_burn_bound_is_never_below_the_monte_carlo_max(rep) -> None:
    # a certified peak bound holds for every actuator of the box, so it bounds every run
    pair = next(p for p in rep.data["gain_pairs"] if p["label"] == "recommended")
    fb, mc = pair["finite_burn"], pair["monte_carlo"]
    env = pair["requirements"]["envelope"]
    assert mc is not None and env is not None
    if env["certified"]:  # the envelope bounds every run; the ellipsoid is not run
        assert env["delta_peak_rad"] >= mc["delta_abs_max_rad"]
        assert fb is None and "finite_burn" in rep.data["unavailable"]
    else:  # the envelope is not certified: the ellipsoid bound is tried
        assert fb is not None
        if fb["certified"]:
            assert fb["delta_bound_rad"] >= mc["delta_abs_max_rad"]
            assert abs(fb["delta_bound_deg"] - math.degrees(fb["delta_bound_rad"])) < 1e-9
            assert fb["gamma"] > 0
        else:
            assert fb["reason"] and fb["delta_bound_rad"] is None
    html = rep.to_html()
    assert "finite burn" in html.lower()

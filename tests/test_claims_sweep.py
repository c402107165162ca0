"""``robustyaw report --sweep DIR``: the sweep must be about the report's scenario, and a
partial sweep is labelled partial, never certified (issue 16)."""

from __future__ import annotations

import dataclasses

import pytest

from robustyaw.cli import main
from robustyaw.model.scenario import Scenario
from robustyaw.report.data import Evidence
from robustyaw.report.sweep_section import sweep_section
from robustyaw.sweep import Study, run_sweep

OTHER = {"tau1": [0.002, 0.006], "tau2": [0.015, 0.025], "zeta": [0.2, 0.5],
         "t": [0.5, 0.7], "name": "vendor B, late burn"}


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    study = Study.from_dict({"kind": "monte_carlo", "scenario": OTHER, "monte_carlo": {
        "gains": [[1.33, 0.2]], "n": 10, "draws_per_task": 10, "dt": 1e-3}})
    out = tmp_path_factory.mktemp("sweep") / "mc"
    res = run_sweep(study, out, scheduler="none", quiet=True)
    assert res.complete
    return out, res


def test_a_sweep_of_another_scenario_is_refused_before_computing(sweep_dir, tmp_path, capsys):
    out, _ = sweep_dir
    rc = main(["report", "--sweep", str(out), "--out", str(tmp_path / "r"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "digest" in err and "vendor B" in err
    assert not (tmp_path / "r" / "results.json").exists()


def test_the_same_scenario_passes_the_digest_check(sweep_dir, tmp_path):
    out, res = sweep_dir
    assert res.study.scenario.digest() == Scenario.from_dict(OTHER).digest()


def test_a_partial_sweep_is_labelled_partial_never_certified(sweep_dir):
    _, res = sweep_dir
    whole = sweep_section(res)
    assert "PARTIAL" not in whole.title
    partial = dataclasses.replace(res, n_finished=res.n_tasks - 1)
    assert not partial.complete
    sec = sweep_section(partial)
    assert "PARTIAL" in sec.title and sec.evidence is not Evidence.CERTIFIED
    assert "unfinished" in sec.paragraphs[0]
    assert partial.to_dict()["complete"] is False

"""Tests of the command line (robustyaw.cli.main), through ``main(argv) -> int``.

Bad scenario files must give exit status 2, one stderr line naming the key, and no
output written; ``--quiet`` prints nothing on success.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

import robustyaw.reproduction.paper
from robustyaw.cli import main
from robustyaw.model.scenario import Scenario
from robustyaw.report import OUTPUT_FILES

GOOD = """tau1 = [0.001, 0.01]
tau2 = [0.01, 0.03]
zeta = [0.1, 0.4]
t = [0.3, 0.7]
"""

BAD = {
    "inverted interval": (GOOD.replace("[0.001, 0.01]", "[0.01, 0.001]"), "`tau1`"),
    "unknown key": (GOOD + "gain_margin = 3\n", "`gain_margin`"),
    "wrong type": (GOOD.replace("zeta = [0.1, 0.4]", 'zeta = "0.3"'), "`zeta`"),
    "wrong element type": (GOOD.replace("t = [0.3, 0.7]", 't = [0.3, "late"]'), "`t[1]`"),
    "missing key": (GOOD.replace("zeta = [0.1, 0.4]\n", ""), "`zeta`"),
    "unknown vehicle key": (GOOD + "[vehicle]\nmass = 3\n", "`vehicle.mass`"),
    "not TOML": ("tau1 = [0.001,\n", "not valid TOML"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_exit_2_one_line_naming_the_key_and_no_files(case, tmp_path, capsys):
    text, key = BAD[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "out"
    assert main(["report", "--scenario", str(f), "--out", str(out)]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and lines[0].startswith("robustyaw: error:")
    assert cap.out == ""
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_missing_scenario_file_exit_2(tmp_path, capsys):
    assert main(["report", "--scenario", str(tmp_path / "nope.toml"),
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "`--scenario`" in err[0] and "no such file" in err[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv", [["report", "--jobs", "0"], ["report", "--bogus"], ["frobnicate"]])
def test_usage_errors_exit_2(argv, capsys):
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err


def test_scenario_write_round_trips_and_refuses_to_overwrite(tmp_path, capsys):
    f = tmp_path / "s.toml"
    assert main(["scenario", "--write", str(f)]) == 0
    assert Scenario.from_toml(f) == Scenario.paper()
    assert f.read_text().startswith("# robustyaw scenario")
    assert "tau1 = [0.001, 0.01]" in f.read_text()
    assert main(["scenario", "--write", str(f)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["scenario", "--write", str(f), "--force"]) == 0


def test_paper_subcommand_calls_reproduce(tmp_path, monkeypatch, capsys):
    calls = []

    def fake(out_dir, **kw):
        calls.append(out_dir)
        return {"figures": ["fig14.png"]}

    monkeypatch.setattr(robustyaw.reproduction.paper, "reproduce", fake)
    assert main(["paper", "--out", str(tmp_path / "p")]) == 0
    assert calls == [tmp_path / "p"]
    assert "fig14.png" in capsys.readouterr().out
    assert main(["paper", "--out", str(tmp_path / "p"), "--quiet"]) == 0
    assert capsys.readouterr().out == ""


def _build_report_skipping(real, heavy):
    def build(scenario, **kw):
        return real(scenario, **{**kw, "skip": heavy})

    return build


def test_report_quiet_prints_nothing_and_writes_the_three_files(tmp_path, capfd, monkeypatch):
    # the real region and Monte Carlo steps (both report progress) run; the slowest
    # sections are skipped here and covered by the slow test below
    import robustyaw.report as rep

    heavy = ("stability_areas", "design", "certificates", "time_varying", "simulation",
             "witness")
    monkeypatch.setattr(rep, "build_report", _build_report_skipping(rep.build_report, heavy))
    f = tmp_path / "s.toml"
    f.write_text(GOOD + 'name = "cli test"\n')
    out = tmp_path / "out"
    rc = main(["report", "--scenario", str(f), "--out", str(out), "--fast", "--quiet"])
    assert rc == 0
    assert capfd.readouterr() == ("", "")            # no progress bars, no summary
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)
    saved = json.loads((out / "results.json").read_text())
    assert saved["scenario"]["name"] == "cli test"
    for key in ("region", "recommended_gains", "paper_gains", "monte_carlo"):
        assert key in saved
    assert saved["region"]["certified"].keys() >= {"area", "polygons"}
    assert saved["region"]["sampled"].keys() >= {"area"}
    assert "delta_abs_max" in saved["monte_carlo"]
    assert saved["manifest"]["settings"] == {"fast": True, "jobs": 1, "seed": 0}


def _cheap_build_report(real):
    heavy = ("actuator", "stability_areas", "region", "design", "certificates",
             "time_varying", "simulation", "monte_carlo", "witness")
    return _build_report_skipping(real, heavy)


def test_report_json_prints_exactly_results_json(tmp_path, capfd, monkeypatch):
    import robustyaw.report as rep

    monkeypatch.setattr(rep, "build_report", _cheap_build_report(rep.build_report))
    out = tmp_path / "out"
    assert main(["report", "--out", str(out), "--quiet", "--json", "--jobs", "2"]) == 0
    cap = capfd.readouterr()
    assert cap.err == ""
    assert json.loads(cap.out) == json.loads((out / "results.json").read_text())
    assert json.loads(cap.out)["manifest"]["settings"]["jobs"] == 2


def test_report_without_quiet_prints_summary_and_paths(tmp_path, capfd, monkeypatch):
    import robustyaw.report as rep

    monkeypatch.setattr(rep, "build_report", _cheap_build_report(rep.build_report))
    out = tmp_path / "out"
    assert main(["report", "--out", str(out)]) == 0
    lines = capfd.readouterr().out.splitlines()
    assert lines[0].startswith("robustyaw robustness report")
    assert {f"wrote {out / n}" for n in OUTPUT_FILES} <= set(lines)


@pytest.mark.slow
def test_fast_report_runs_every_section_quietly(tmp_path, capfd):
    out = tmp_path / "out"
    assert main(["report", "--out", str(out), "--fast", "--quiet", "--jobs", "2"]) == 0
    assert capfd.readouterr() == ("", "")
    res = json.loads((out / "results.json").read_text())
    assert [s["key"] for s in res["sections"] if not s["available"]] == []
    assert res["recommended_gains"]["kp"] > 0


@pytest.mark.slow
def test_full_report_with_no_arguments_under_two_minutes(tmp_path):
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "robustyaw.cli", "report", "--quiet"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""
    out = tmp_path / "robustyaw-report"
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)
    res = json.loads((out / "results.json").read_text())
    assert res["manifest"]["settings"]["fast"] is False
    # target: under 2 minutes on this 2-core machine; CPU time does not depend on the
    # load other jobs put on the machine, wall time does (generous bound)
    assert res["manifest"]["cpu_time_s"] < 120.0
    assert elapsed < 300.0

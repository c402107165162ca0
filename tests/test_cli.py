"""Tests of the command line (robustyaw.cli.main), through ``main(argv) -> int``.

Bad input (scenario files, output paths) must give exit status 2, one stderr line
naming the parameter, no traceback and no output written, before any analysis runs;
``--quiet`` prints nothing on success; progress is plain lines when stderr is not a
terminal, and the interrupt message stands on its own line.
"""

from __future__ import annotations

import errno
import io
import json
import os
import subprocess
import sys

import jsonschema
import pytest

import robustyaw.reproduction.paper
import robustyaw.study
from robustyaw.cli import main
from robustyaw.model.scenario import Scenario
from robustyaw.report import OUTPUT_FILES, results_schema
from robustyaw.report.progress import TerminalProgress
from robustyaw.study import TASKS
from robustyaw.study.runner import TaskOutcome

GOOD = """tau1 = [0.002, 0.02]
tau2 = [0.01, 0.03]
zeta = [0.45, 0.6]
t = [0.35, 0.65]
"""

BAD = {
    "inverted interval": (GOOD.replace("[0.002, 0.02]", "[0.02, 0.002]"), "`tau1`"),
    "unknown key": (GOOD + "gain_margin = 3\n", "`gain_margin`"),
    "wrong type": (GOOD.replace("zeta = [0.45, 0.6]", 'zeta = "0.3"'), "`zeta`"),
    "wrong element type": (GOOD.replace("t = [0.35, 0.65]", 't = [0.3, "late"]'), "`t[1]`"),
    "missing key": (GOOD.replace("zeta = [0.45, 0.6]\n", ""), "`zeta`"),
    "unknown vehicle key": (GOOD + "[vehicle]\nmass = 3\n", "`vehicle.mass`"),
    "not TOML": ("tau1 = [0.001,\n", "not valid TOML"),
}

#: Tasks skipped to keep the CLI tests cheap: only the region is computed (the CLI's own
#: behaviour does not depend on the analyses; the study and every section of its report are
#: tested in test_report.py, the whole default report through the CLI in the slow run).
CHEAP = tuple(t for t in TASKS if t != "region")


def _one_error_line(err: str, *needles: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("robustyaw: error:") and "Traceback" not in err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


@pytest.fixture
def cheap_study(monkeypatch):
    """run_study with the expensive tasks skipped; records its calls."""
    real = robustyaw.study.run_study
    calls = []

    def run(scenario, **kw):
        calls.append(kw)
        return real(scenario, **{**kw, "skip": CHEAP})

    monkeypatch.setattr(robustyaw.study, "run_study", run)
    return calls


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_exit_2_one_line_naming_the_key_and_no_files(case, tmp_path, capsys):
    text, key = BAD[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "out"
    assert main(["report", "--scenario", str(f), "--out", str(out)]) == 2
    cap = capsys.readouterr()
    _one_error_line(cap.err, key)
    assert cap.out == "" and not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_missing_scenario_file_exit_2(tmp_path, capsys):
    assert main(["report", "--scenario", str(tmp_path / "nope.toml"),
                 "--out", str(tmp_path / "o")]) == 2
    _one_error_line(capsys.readouterr().err, "`--scenario`", "no such file")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv", [["report", "--jobs", "0"], ["report", "--bogus"], ["frobnicate"]])
def test_usage_errors_exit_2(argv, capsys):
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err


def test_unwritable_out_fails_in_a_subprocess_before_any_analysis_with_one_line():
    # the progress display starts with the first analysis and writes to stderr: a stderr
    # of exactly the error line means the output was checked before anything was computed
    # (no wall-clock assertion: the time depends on the machine's load)
    proc = subprocess.run([sys.executable, "-m", "robustyaw", "report", "--out", "/proc/x"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2 and proc.stdout == ""
    _one_error_line(proc.stderr, "`--out`", "/proc/x")


def _no_analysis(monkeypatch):
    def fail(*a, **k):
        raise AssertionError("an analysis ran before the output was checked")

    monkeypatch.setattr(robustyaw.study, "run_study", fail)


def test_out_under_a_file_exit_2_before_any_analysis(tmp_path, capsys, monkeypatch):
    _no_analysis(monkeypatch)
    f = tmp_path / "afile"
    f.write_text("x")
    assert main(["report", "--out", str(f / "sub")]) == 2
    _one_error_line(capsys.readouterr().err, "`--out`", "is a file, not a directory")
    assert main(["report", "--out", str(f)]) == 2
    _one_error_line(capsys.readouterr().err, "exists and is not a directory")


def test_read_only_out_exit_2_before_any_analysis(tmp_path, capsys, monkeypatch):
    _no_analysis(monkeypatch)
    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() != 0:    # permission bits bind only non-root users
        ro.chmod(0o555)
    else:                    # as root: the write probe meets a read-only file system
        import tempfile

        def erofs(*a, **k):
            raise OSError(errno.EROFS, os.strerror(errno.EROFS))

        monkeypatch.setattr(tempfile, "mkdtemp", erofs)
    try:
        assert main(["report", "--out", str(ro / "rep")]) == 2
        _one_error_line(capsys.readouterr().err, "`--out`", str(ro / "rep"))
    finally:
        ro.chmod(0o755)


def test_write_failure_after_the_analysis_is_one_line_exit_2(tmp_path, capsys, monkeypatch,
                                                             cheap_study):
    import robustyaw.report as rep

    def enospc(self, out):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(rep.Report, "write", enospc)
    assert main(["report", "--out", str(tmp_path / "o"), "--fast", "--quiet"]) == 2
    _one_error_line(capsys.readouterr().err, "`--out`", "No space left on device")


def test_scenario_write_round_trips_atomically_and_refuses_to_overwrite(tmp_path, capsys):
    f = tmp_path / "s.toml"
    assert main(["scenario", "--write", str(f)]) == 0
    assert Scenario.from_toml(f) == Scenario.paper()
    assert f.read_text().startswith("# robustyaw scenario")
    assert "tau1 = [0.001, 0.01]" in f.read_text()
    # the requirements are written, with a comment for every key
    text = f.read_text()
    assert "[requirements]" in text and "phase_margin_min_deg = 30.0" in text
    for key in ("delta_backoff_rad", "delta_rate_limit_rad_per_s", "psi_ratio_max", "sim_span"):
        assert f"#     {key}" in text or f"#   {key}" in text
    assert main(["scenario", "--write", str(f)]) == 2
    _one_error_line(capsys.readouterr().err, "--force")
    assert main(["scenario", "--write", str(f), "--force"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]    # no temporary left


@pytest.mark.parametrize("target", ["/proc/robustyaw.toml", "/sys/robustyaw.toml"])
def test_scenario_write_onto_an_unwritable_file_system_exit_2(target, capsys):
    assert main(["scenario", "--write", target]) == 2
    _one_error_line(capsys.readouterr().err, "`--write`", target)


def test_scenario_write_failure_keeps_the_old_file(tmp_path, capsys, monkeypatch):
    f = tmp_path / "s.toml"
    f.write_text("old")

    def erofs(src, dst):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(os, "replace", erofs)
    assert main(["scenario", "--write", str(f), "--force"]) == 2
    _one_error_line(capsys.readouterr().err, "Read-only file system")
    assert f.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_paper_subcommand_checks_out_and_calls_reproduce(tmp_path, monkeypatch, capsys):
    calls = []

    def fake(out_dir, **kw):
        calls.append(out_dir)
        return {"figures": ["fig14.png"]}

    monkeypatch.setattr(robustyaw.reproduction.paper, "reproduce", fake)
    assert main(["paper", "--out", str(tmp_path / "p")]) == 0
    assert calls == [tmp_path / "p"] and "fig14.png" in capsys.readouterr().out
    assert main(["paper", "--out", str(tmp_path / "p"), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    assert main(["paper", "--out", "/proc/x"]) == 2 and calls == [tmp_path / "p"] * 2


def test_report_quiet_prints_nothing_and_writes_the_three_files(tmp_path, capfd, cheap_study):
    f = tmp_path / "s.toml"
    f.write_text(GOOD + 'name = "cli test"\n')
    out = tmp_path / "out"
    assert main(["report", "--scenario", str(f), "--out", str(out), "--fast", "--quiet"]) == 0
    assert capfd.readouterr() == ("", "")            # no progress, no summary
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)
    saved = json.loads((out / "results.json").read_text())
    jsonschema.validate(saved, results_schema())
    assert saved["scenario"]["name"] == "cli test"
    assert saved["manifest"]["settings"]["fast"] is True
    assert cheap_study[0]["jobs"] == 1


def test_report_json_prints_exactly_results_json(tmp_path, capfd, cheap_study):
    out = tmp_path / "out"
    assert main(["report", "--out", str(out), "--fast", "--quiet", "--json", "--jobs", "2"]) == 0
    cap = capfd.readouterr()
    assert cap.err == ""
    assert json.loads(cap.out) == json.loads((out / "results.json").read_text())
    assert json.loads(cap.out)["manifest"]["settings"]["jobs"] == 2


def test_progress_is_plain_lines_when_stderr_is_not_a_terminal(tmp_path, capfd, cheap_study):
    out = tmp_path / "out"
    assert main(["report", "--out", str(out), "--fast"]) == 0
    cap = capfd.readouterr()
    lines = cap.err.splitlines()
    assert lines and all(x.startswith("robustyaw: ") for x in lines)
    assert "\r" not in cap.err and "\x1b" not in cap.err
    assert any(x.startswith("robustyaw: region done in ") for x in lines)
    assert any("skipped on request" in x for x in lines)
    outl = cap.out.splitlines()
    assert outl[0].startswith("robustyaw robustness report")
    assert {f"wrote {out / n}" for n in OUTPUT_FILES} <= set(outl)


def test_terminal_bar_is_weighted_and_the_interrupt_starts_a_new_line():
    buf = io.StringIO()
    bar = TerminalProgress(stream=buf, tty=True)
    bar.started("region")
    bar.finished(TaskOutcome("region", result=1, wall_s=3.0))
    bar.started("design")
    text = buf.getvalue()
    assert "\r" in text and "design" in text.split("\r")[-1]
    assert "remaining" not in text and "ETA" not in text     # elapsed time only
    share = float(text.split("\r")[-1].split("]")[1].split("%")[0])
    assert 0 < share < 20          # the region is a small share of the measured run
    bar.interrupted()
    assert buf.getvalue().endswith("\n")
    bar.close()


def test_interrupt_message_on_its_own_line(tmp_path, capfd, monkeypatch):
    def interrupted(scenario, progress=None, **kw):
        progress.started("region")
        raise KeyboardInterrupt

    monkeypatch.setattr(robustyaw.study, "run_study", interrupted)
    assert main(["report", "--out", str(tmp_path / "o")]) == 130
    err = capfd.readouterr().err
    assert err.splitlines()[-1] == "robustyaw: error: interrupted"
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_default_report_is_complete_and_under_300_kb(tmp_path):
    """The README's main command, as a user runs it: every output, a valid results.json
    under 300 KB. Its CPU time (the 60 s target) is a performance figure, measured by
    ``benchmarks/bench_report_jobs.py`` and quoted in the README, not asserted here."""
    proc = subprocess.run([sys.executable, "-m", "robustyaw", "report", "--quiet"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""
    out = tmp_path / "robustyaw-report"
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)
    res = json.loads((out / "results.json").read_text())
    jsonschema.validate(res, results_schema())
    assert res["manifest"]["settings"]["fast"] is False
    assert (out / "results.json").stat().st_size < 300_000


def test_report_with_a_missing_sweep_folder_fails_before_computing(tmp_path, capsys,
                                                                  monkeypatch):
    _no_analysis(monkeypatch)
    rc = main(["report", "--sweep", str(tmp_path / "nothing"), "--out", str(tmp_path / "o"),
               "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "`--sweep`" in err[0]

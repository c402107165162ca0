"""Two identical ``robustyaw report`` runs give identical results (issue 16).

Every budget that decides what is certified counts work (LMI solves, sub-boxes, cells,
boxes), not seconds, so the machine's load must not change a certified figure. Two
``robustyaw report --fast`` runs on a small non-paper scenario, the second with the
machine loaded by a parallel CPU-bound process, must write the same results.json apart
from times, timestamps and the command line. (Earlier, four identical report runs
certified 9, 10, 11 and 11 time-varying cells: the budget was CPU seconds.)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from robustyaw.model.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
#: keys of results.json that hold times, timestamps or the command line
VOLATILE = {"cpu_s", "cpu_time_s", "elapsed_s", "recheck_s", "run_time_s", "step_cpu_times_s",
            "step_times_s", "timings_s", "time_s", "seconds", "finished_utc", "command"}


def _strip(x):
    if isinstance(x, dict):
        return {k: _strip(v) for k, v in x.items() if k not in VOLATILE}
    if isinstance(x, list):
        return [_strip(v) for v in x]
    return x


def _differences(a, b, path=""):
    """Every path where ``a`` and ``b`` differ (depth first)."""
    if type(a) is not type(b):
        yield f"{path}: {a!r} != {b!r}"
    elif isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                yield f"{path}/{k}: present in one run only"
            else:
                yield from _differences(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, list):
        if len(a) != len(b):
            yield f"{path}: lengths {len(a)} != {len(b)}"
        else:
            for i, (u, v) in enumerate(zip(a, b, strict=True)):
                yield from _differences(u, v, f"{path}[{i}]")
    elif a != b:
        yield f"{path}: {a!r} != {b!r}"


def _report(tmp: Path, name: str, scenario: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = tmp / name
    proc = subprocess.run([sys.executable, "-m", "robustyaw", "report", "--fast", "--quiet",
                           "--scenario", str(scenario), "--out", str(out)],
                          capture_output=True, text=True, env=env, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads((out / "results.json").read_text())


@pytest.mark.slow
def test_two_identical_report_runs_give_identical_results_under_load(tmp_path):
    sc = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4), t=(0.55, 0.6),
                  kp_range=(0.0, 4.0), kd_range=(0.0, 2.0), name="small box")
    path = tmp_path / "small.toml"
    sc.to_toml(path)
    first = _report(tmp_path, "quiet", path)
    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        second = _report(tmp_path, "loaded", path)
    finally:
        spinner.kill()
        spinner.wait()
    a, b = _strip(first), _strip(second)
    assert a == b, "; ".join(list(_differences(a, b))[:20])
    # the runs certified something time-varying, so the comparison covers it
    assert first["time_varying_region"]["n_cells"] >= 1
    assert first["time_varying_region"]["budget_solves"] == 6


def test_volatile_keys_are_only_times():
    """The keys dropped from the comparison are times, stamps and the command line."""
    assert all(k.endswith(("_s", "_utc")) or k in ("command", "seconds") for k in VOLATILE)

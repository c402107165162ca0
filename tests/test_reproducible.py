"""Two identical ``robustyaw report`` runs give identical results (issue 16).

Every budget that decides what is certified counts work (LMI solves, sub-boxes, cells,
boxes), not seconds, so the machine's load must not change a certified figure. Two
``robustyaw report --fast`` runs on a small non-paper scenario, the second with the
machine loaded by a parallel CPU-bound process, must write the same results.json apart
from its manifest, which alone holds times, timestamps and the command line. (Earlier,
four identical report runs certified 9, 10, 11 and 11 time-varying cells: the budget was
CPU seconds.)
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
#: the run's own record (times, timestamp, command line): the only part of results.json
#: that may differ between two runs
VOLATILE = {"manifest"}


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
    assert not list(_time_keys(a)), list(_time_keys(a))   # every run time is in the manifest
    assert first["manifest"]["section_times_s"]
    # the runs certified something time-varying, so the comparison covers it
    assert first["time_varying_region"]["n_cells"] >= 1
    assert first["time_varying_region"]["budget_solves"] == 6


#: keys that hold run times, stamps or the command line (never outside the manifest)
TIMES = {"cpu_s", "elapsed_s", "recheck_s", "timings_s", "seconds", "time_s", "run_time_s",
         "cpu_time_s", "step_times_s", "step_cpu_times_s", "finished_utc", "command"}


def _time_keys(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items():
            if k in TIMES:
                yield f"{path}/{k}"
            yield from _time_keys(v, f"{path}/{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _time_keys(v, f"{path}[{i}]")


def test_run_times_live_in_the_manifest_only():
    """Each section's run time is moved into the manifest, by its path."""
    from robustyaw.study.results import pop_section_times

    data = {"region": {"certified": {"area_s": 2.0, "recheck_s": 0.5}, "timings_s": {"a": 1}},
            "time_varying_region": {"cpu_s": 3.0, "elapsed_s": 3.1, "n_cells": 2},
            "actuator_map": {"seconds": 0.2, "cells": []},
            "gain_pairs": [{"label": "recommended", "time_varying": {"elapsed_s": 1.5},
                            "finite_burn": None}]}
    times = pop_section_times(data)
    assert times == {"region/certified/recheck_s": 0.5, "region/timings_s": {"a": 1},
                     "time_varying_region/cpu_s": 3.0, "time_varying_region/elapsed_s": 3.1,
                     "actuator_map/seconds": 0.2,
                     "gain_pairs/recommended/time_varying/elapsed_s": 1.5}
    assert not list(_time_keys(data))
    assert data["region"]["certified"] == {"area_s": 2.0}

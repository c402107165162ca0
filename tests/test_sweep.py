"""Tests of robustyaw.sweep: study files, tolerance bisection, engine adapter, storage,
serial vs Dask (a worker killed mid-run), --resume after SIGINT, figures and summaries.

The serial runs used as references are computed once per module.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.cli import main
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.family.yaw import YawFamily
from robustyaw.model.scenario import Scenario
from robustyaw.region.engine import certify_cells as _engine_certify
from robustyaw.region.gain_region import RegionResolution, sampled_region
from robustyaw.region.yaw_oracle import YawOracle
from robustyaw.sweep import (
    MonteCarloSweep,
    ScenarioSweep,
    Study,
    StudyError,
    SweepError,
    ToleranceMap,
    load_study,
    load_sweep,
    run_sweep,
)
from robustyaw.sweep.engine import cell_certified, scale_limit, scaled_box
from robustyaw.sweep.tasks import tolerance_bisection

ROOT = Path(__file__).resolve().parents[1]

#: A non-paper scenario: another actuator box and a late burn window.
OTHER = {"tau1": [0.002, 0.006], "tau2": [0.015, 0.025], "zeta": [0.2, 0.5],
         "t": [0.5, 0.7], "name": "vendor B, late burn"}

TOL_STUDY = """kind = "tolerance_map"
name = "small map"
[tolerance_map]
grid = [8, 8]
kp_range = [0.5, 40.0]
kd_range = [0.05, 2.5]
tol = 0.05
cells_per_task = 8
"""


def bit_identical(a, b) -> bool:
    """Same columns, types and bits (NaN included: pyarrow's equals() has NaN != NaN)."""
    if a.schema != b.schema or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x, y = a.column(name), b.column(name)
        if x.type in (pa.float64(), pa.float32()):
            xa, ya = x.to_numpy(), y.to_numpy()
            if not np.array_equal(xa.view(np.uint64 if xa.itemsize == 8 else np.uint32),
                                  ya.view(np.uint64 if ya.itemsize == 8 else np.uint32)):
                return False
        elif x.to_pylist() != y.to_pylist():
            return False
    return True


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def tol_study(tmp_path_factory) -> Study:
    return load_study(_write(tmp_path_factory.mktemp("s") / "tol.toml", TOL_STUDY))


@pytest.fixture(scope="module")
def serial_dir(tol_study, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial") / "out"
    run_sweep(tol_study, out, scheduler="none", quiet=True)
    return out


@pytest.fixture(scope="module")
def serial_map(serial_dir) -> ToleranceMap:
    return load_sweep(serial_dir)


# ------------------------------------------------------------------ study files
GOOD = TOL_STUDY
BAD = {
    "unknown top key": ("colour = 3\n" + GOOD, "`colour`"),
    "bad kind": (GOOD.replace('"tolerance_map"\n', '"heatmap"\n', 1), "`kind`"),
    "missing kind": (GOOD.replace('kind = "tolerance_map"\n', ""), "`kind`"),
    "unknown spec key": (GOOD + "s_min = 0.1\n", "`tolerance_map.s_min`"),
    "grid not ints": (GOOD.replace("grid = [8, 8]", "grid = [8, 2.5]"),
                      "`tolerance_map.grid[1]`"),
    "grid zero": (GOOD.replace("grid = [8, 8]", "grid = [0, 8]"), "`tolerance_map.grid[0]`"),
    "inverted window": (GOOD.replace("[0.5, 40.0]", "[40.0, 0.5]"), "`tolerance_map.kp_range`"),
    "negative tol": (GOOD.replace("tol = 0.05", "tol = -0.1"), "`tolerance_map.tol`"),
    "string s_max": (GOOD + 's_max = "2"\n', "`tolerance_map.s_max`"),
    "bool chunk": (GOOD.replace("cells_per_task = 8", "cells_per_task = true"),
                   "`tolerance_map.cells_per_task`"),
    "other kind's table": (GOOD + "[monte_carlo]\nn = 10\n", "`monte_carlo`"),
    "bad inline scenario": (GOOD.replace("[tolerance_map]", "[scenario]\ntau1 = [0.01, 0.001]\n"
                                         "tau2 = [0.01, 0.03]\nzeta = [0.1, 0.4]\n"
                                         "t = [0.3, 0.7]\n[tolerance_map]"), "`tau1`"),
    "missing scenario file": (GOOD.replace("[tolerance_map]", 'scenario = "nope.toml"\n'
                                           "[tolerance_map]"), "`scenario`"),
    "scenarios both": ('kind = "scenarios"\n[scenarios]\nlist = [{t = [0.3, 0.4]}]\n'
                       "grid = {t = [[0.3, 0.4]]}\n", "`scenarios`"),
    "scenarios bad entry": ('kind = "scenarios"\n[scenarios]\nlist = [{t = [0.3, 0.4]}, '
                            "{zeta = [0.4, 0.1]}]\n", "entry 1"),
    "scenarios bad resolution": ('kind = "scenarios"\n[scenarios]\nlist = [{t = [0.3, 0.4]}]\n'
                                 "resolution = {cells = 3}\n", "`scenarios.resolution.cells`"),
    "mc too few draws": ('kind = "monte_carlo"\n[monte_carlo]\nn = 3\n', "`monte_carlo.n`"),
    "mc bad gains": ('kind = "monte_carlo"\n[monte_carlo]\ngains = [[1.33]]\n',
                     "`monte_carlo.gains[0]`"),
    "marks not pairs": (GOOD.replace("[tolerance_map]", 'marks = {mine = 3}\n[tolerance_map]'),
                        "`marks"),
    "not TOML": ("kind = [\n", "not valid TOML"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_study_one_line_error_naming_the_key(case, tmp_path):
    text, key = BAD[case]
    with pytest.raises(StudyError) as err:
        load_study(_write(tmp_path / "bad.toml", text))
    msg = str(err.value)
    assert key in msg and "\n" not in msg


@pytest.mark.parametrize("case", ["unknown spec key", "grid zero", "not TOML"])
def test_bad_study_cli_exit_2_one_stderr_line_no_output(case, tmp_path, capsys):
    text, key = BAD[case]
    f = _write(tmp_path / "bad.toml", text)
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--scheduler", "none"]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("robustyaw: error:") and key in lines[0]
    assert cap.out == "" and not out.exists()


_JSONISH = st.recursive(st.none() | st.booleans() | st.integers(-5, 50) | st.floats()
                        | st.text(max_size=5),
                        lambda kids: st.lists(kids, max_size=3)
                        | st.dictionaries(st.text(max_size=5), kids, max_size=3), max_leaves=8)
_KEYS = {"tolerance_map": ["grid", "kp_range", "kd_range", "s_max", "tol", "cells_per_task"],
         "scenarios": ["list", "grid", "resolution"],
         "monte_carlo": ["gains", "n", "draws_per_task", "seed", "dt", "t_span"]}


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(sorted(_KEYS)), st.data())
def test_any_malformed_study_is_a_one_line_study_error(kind, data):
    """Random values under the real keys: a valid Study or one StudyError line, never
    another exception."""
    keys = data.draw(st.lists(st.sampled_from(_KEYS[kind]), max_size=3, unique=True))
    spec = {k: data.draw(_JSONISH) for k in keys}
    try:
        study = Study.from_dict({"kind": kind, kind: spec})
    except StudyError as exc:
        assert "\n" not in str(exc) and "`" in str(exc)
    else:
        assert Study.from_dict(study.to_dict()).digest() == study.digest()


def test_study_round_trip_digest_and_marks_not_in_digest(tol_study):
    again = Study.from_dict(tol_study.to_dict())
    assert again == tol_study and again.digest() == tol_study.digest()
    data = tol_study.to_dict()
    data["marks"] = {"recommended": [3.0, 0.4]}
    assert Study.from_dict(data).digest() == tol_study.digest()
    data["tolerance_map"]["tol"] = 0.02
    assert Study.from_dict(data).digest() != tol_study.digest()


def test_scenario_grid_expands_to_every_combination():
    s = Study.from_dict({"kind": "scenarios", "scenarios": {"grid": {
        "t": [[0.3, 0.5], [0.5, 0.7]], "zeta": [[0.1, 0.4], [0.2, 0.4], [0.3, 0.4]]}}})
    scs = s.spec.scenarios(s.scenario)
    assert len(scs) == 6
    assert {(sc.t, sc.zeta) for sc in scs} == {(t, z) for t in ((0.3, 0.5), (0.5, 0.7))
                                               for z in ((0.1, 0.4), (0.2, 0.4), (0.3, 0.4))}
    assert all(sc.tau1 == Scenario.paper().tau1 for sc in scs)


def test_scenario_file_resolved_relative_to_study(tmp_path):
    Scenario.from_dict(OTHER).to_toml(tmp_path / "vendor.toml")
    f = _write(tmp_path / "study.toml", 'kind = "tolerance_map"\nscenario = "vendor.toml"\n')
    assert load_study(f).scenario == Scenario.from_dict(OTHER)


# ------------------------------------------------------------------ bisection
@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-0.5, 2.0), min_size=1, max_size=20), st.floats(0.3, 1.8),
       st.sampled_from([0.1, 0.01, 1e-3]))
def test_bisection_brackets_a_known_threshold(thresholds, s_cap, tol):
    """Exact oracle ``s <= t_i``: s_pass <= t_i < s_fail, bracket within tol."""
    t = np.array(thresholds)
    s_pass, s_fail, at_box, calls = tolerance_bisection(lambda i, s: s <= t[i], t.size,
                                                        s_cap, tol)
    never = t < 0
    assert np.all(np.isnan(s_pass[never]))
    ok = ~never
    assert np.all(s_pass[ok] <= t[ok])
    capped = ok & (t >= s_cap)
    assert np.all(s_pass[capped] == s_cap) and np.all(np.isnan(s_fail[capped]))
    mid = ok & ~capped
    assert np.all(t[mid] < s_fail[mid]) and np.all(s_fail[mid] - s_pass[mid] <= tol)
    assert np.array_equal(at_box, (t >= 1.0) & (s_cap >= 1.0))
    assert calls.max() <= 2 + int(np.ceil(np.log2(max(s_cap, 1.0) / tol))) + 1


# ------------------------------------------------------------------ engine adapter
def test_scale_limit_and_scaled_box_keep_bounds_positive():
    sc = Scenario.paper()
    # tau1 in [0.001, 0.01]: centre 0.0055, half-width 0.0045, limit 0.0055 / 0.0045
    assert scale_limit(sc) == pytest.approx(0.0055 / 0.0045, rel=1e-5)
    b = scaled_box(sc, [0.0, 1.0, scale_limit(sc)])
    assert np.allclose(b[1], [sc.tau1, sc.tau2, sc.zeta])
    assert np.all(b[0, :, 0] == b[0, :, 1]) and np.all(b[:, :, 0] > 0)
    with pytest.raises(ValueError, match="scale"):
        scaled_box(sc, [1.3])


def _box_certified(cells, tau1, tau2, zeta, b):
    """The engine on one actuator box (independent of the sweep adapter's per-cell boxes)."""
    return _engine_certify(YawOracle(YawFamily(tau1, tau2, zeta, b)), cells)[0]


def _scenario_certified(cells, sc):
    return _box_certified(cells, sc.tau1, sc.tau2, sc.zeta, sc.b_range)


@pytest.mark.parametrize("data", [None, OTHER], ids=["paper", "vendor B"])
def test_per_cell_scales_match_one_box_per_scale(data):
    """The adapter's per-cell boxes against certify_cells on hand-built boxes."""
    sc = Scenario.paper() if data is None else Scenario.from_dict(data)
    rng = np.random.default_rng(3)
    kp = rng.uniform(0.5, 40, 24)
    kd = rng.uniform(0.05, 2.4, 24)
    cells = np.stack([kp, kp + 1.0, kd, kd + 0.08], 1)
    scales = rng.choice([0.0, 0.5, 1.0, 1.2], 24)
    got = cell_certified(sc, cells, scales)
    for s in np.unique(scales):
        sel = scales == s
        box = [((lo + hi) / 2 - s * (hi - lo) / 2, (lo + hi) / 2 + s * (hi - lo) / 2)
               for lo, hi in (sc.tau1, sc.tau2, sc.zeta)]
        assert np.array_equal(got[sel], _box_certified(cells[sel], *box, sc.b_range))
    assert np.array_equal(cell_certified(sc, cells, 1.0), _scenario_certified(cells, sc))


# ------------------------------------------------------------------ tolerance map
def test_tolerance_map_sound_on_sampled_members(serial_map):
    """Every certified cell at its s: sampled members (gains, actuator, t) are Hurwitz."""
    sc = serial_map.study.scenario
    t = serial_map.results
    rng = np.random.default_rng(7)
    s = t.column("s_certified").to_numpy()
    ok = np.isfinite(s)
    assert ok.sum() > 10
    cells = np.stack([t.column(k).to_numpy() for k in ("kp_lo", "kp_hi", "kd_lo", "kd_hi")], 1)
    boxes = scaled_box(sc, s[ok])
    m = 64
    u = rng.random((ok.sum(), m, 6))
    kp = cells[ok, 0, None] + u[..., 0] * (cells[ok, 1] - cells[ok, 0])[:, None]
    kd = cells[ok, 2, None] + u[..., 1] * (cells[ok, 3] - cells[ok, 2])[:, None]
    act = [boxes[:, j, 0, None] + u[..., 2 + j] * (boxes[:, j, 1] - boxes[:, j, 0])[:, None]
           for j in range(3)]
    # corners of the scaled box too (the worst members sit there)
    act = [np.where(u[..., 5, None][..., 0] < 0.3, np.where(u[..., 2 + j] < 0.5,
                                                            boxes[:, j, 0, None],
                                                            boxes[:, j, 1, None]), a)
           for j, a in enumerate(act)]
    tt = sc.t[0] + u[..., 5] * (sc.t[1] - sc.t[0])
    p0, p1, p2 = characteristic_coefficients(*act, sc.vehicle.a_psidelta(tt))
    poly = p0 + kp[..., None] * p1 + kd[..., None] * p2
    assert hurwitz_stable(poly).all()


def test_tolerance_map_consistent_with_sampled_region_and_box(serial_map):
    """Cells certified at s = 1 lie in the D-partition (sampled) region; they are the
    cells certify_cells passes for the scenario's box."""
    sc = serial_map.study.scenario
    at_box = serial_map.certified_at_box.ravel()
    t = serial_map.results
    cells = np.stack([t.column(k).to_numpy() for k in ("kp_lo", "kp_hi", "kd_lo", "kd_hi")], 1)
    assert np.array_equal(t.column("certified_at_box").to_numpy(),
                          _scenario_certified(cells, sc))
    samp = sampled_region(sc, RegionResolution(n_actuator=3, n_times=5))
    c = cells[at_box]
    assert c.shape[0] > 5
    centre = np.stack([c[:, :2].mean(1), c[:, 2:].mean(1)], 1)
    for corner in ((0, 2), (1, 3), (0, 3), (1, 2)):
        pts = c[:, corner] + 1e-9 * (centre - c[:, corner])  # just inside the closed cell
        assert samp.contains(pts[:, 0], pts[:, 1]).all()
    s = serial_map.s_certified
    assert np.all(s[serial_map.certified_at_box] >= 1.0)
    assert np.all(np.nan_to_num(s[~serial_map.certified_at_box], nan=0.0) < 1.0)


def test_tolerance_map_result_api(serial_map):
    d = serial_map.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["complete"] and d["grid"] == [8, 8] and len(d["s_certified"]) == 8
    assert "proof" in d["provenance"] and d["outline"]
    assert serial_map.area(1.0) == pytest.approx(
        sum((r[1] - r[0]) * (r[3] - r[2]) for r, ok in zip(
            np.stack([serial_map.col(k) for k in ("kp_lo", "kp_hi", "kd_lo", "kd_hi")], 1),
            serial_map.col("certified_at_box"), strict=True) if ok))
    assert "Tolerance map" in serial_map.summary() and "paper" in serial_map.summary()
    import matplotlib

    matplotlib.use("Agg")
    ax = serial_map.plot(marks=[("recommended", 3.0, 0.5)])
    assert ax.get_xlabel() == "Kp"
    assert [t.get_text() for t in ax.get_legend().get_texts()][-1] == "recommended"


def test_non_paper_tolerance_map_smaller_box_tolerates_more(tmp_path):
    """Vendor B's box sits inside the paper's: scaled to the same physical box,
    the cells certified for the paper's box are certified for vendor B's too."""
    study = Study.from_dict({"kind": "tolerance_map", "scenario": OTHER,
                             "tolerance_map": {"grid": [5, 5], "kp_range": [1.0, 30.0],
                                               "kd_range": [0.1, 2.0], "cells_per_task": 25,
                                               "tol": 0.05}})
    res = run_sweep(study, tmp_path / "b", scheduler="none", quiet=True)
    paper = _scenario_certified(np.stack([res.col(k) for k in ("kp_lo", "kp_hi", "kd_lo",
                                                                "kd_hi")], 1),
                                Scenario.from_dict({**OTHER, "tau1": [0.001, 0.01],
                                                    "tau2": [0.01, 0.03], "zeta": [0.1, 0.4]}))
    assert paper.any()
    assert np.all(res.col("certified_at_box")[paper])


# ------------------------------------------------------------------ storage, resume
def test_existing_output_needs_resume_and_same_study(serial_map, serial_dir, tol_study,
                                                     tmp_path):
    out = tmp_path / "o"
    shutil.copytree(serial_dir, out)
    with pytest.raises(SweepError, match="--resume"):
        run_sweep(tol_study, out, scheduler="none", quiet=True)
    other = Study.from_dict({**tol_study.to_dict(), "name": "renamed"})
    with pytest.raises(SweepError, match="different study"):
        run_sweep(other, out, scheduler="none", quiet=True, resume=True)
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "tasks").iterdir()}
    again = run_sweep(tol_study, out, scheduler="none", quiet=True, resume=True)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "tasks").iterdir()} == mtimes
    assert bit_identical(again.results, serial_map.results)
    with pytest.raises(SweepError, match="scheduler"):
        run_sweep(tol_study, tmp_path / "x", scheduler="yarn")
    import dask
    import distributed  # noqa: F401  (its config defaults must exist before config.set)

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}), \
            pytest.raises(SweepError, match="cannot connect"):
        run_sweep(tol_study, tmp_path / "x", scheduler="tcp://127.0.0.1:9", quiet=True)
    assert not (tmp_path / "x").exists()


def _as_in_a_terminal() -> None:
    """In the child before exec: SIGINT at its default, as for a terminal's foreground
    job. A process started in the background by a non-interactive shell inherits SIGINT
    ignored (POSIX), and Python then never raises KeyboardInterrupt: without this the
    test would depend on how pytest itself was started."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("scheduler", ["none", pytest.param("local", marks=pytest.mark.slow)])
def test_resume_after_sigint_does_not_recompute_finished_tasks(serial_map, tmp_path,
                                                                 scheduler):
    study = _write(tmp_path / "tol.toml", TOL_STUDY)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "robustyaw", "sweep", str(study), "--out", str(out),
           "--scheduler", scheduler]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=_as_in_a_terminal)
    tasks = out / "tasks"
    # driven by the sweep's own progress: SIGINT once it reports its second finished task
    # (each line is written after its task's file), however long that takes
    seen = []
    for line in proc.stderr:
        seen.append(line)
        if re.match(r"sweep: 2/8 ", line):
            proc.send_signal(signal.SIGINT)
            break
    else:
        pytest.fail(f"the sweep ended before its second task: {''.join(seen)}")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.splitlines()[-1] == "robustyaw: error: interrupted"
    first = {p.name: (p.stat().st_mtime_ns, pq.read_table(p).column("run_id")[0].as_py())
             for p in tasks.glob("*.parquet")}
    assert 2 <= len(first) < 8
    assert not list(tasks.glob(".*.tmp"))
    assert main(["sweep", str(study), "--out", str(out), "--scheduler", scheduler,
                 "--resume", "--quiet"]) == 0
    after = {p.name: (p.stat().st_mtime_ns, pq.read_table(p).column("run_id")[0].as_py())
             for p in tasks.glob("*.parquet")}
    assert len(after) == 8
    assert all(after[k] == v for k, v in first.items())  # untouched: not recomputed
    new_runs = {after[k][1] for k in after if k not in first}
    assert len(new_runs) == 1 and not new_runs & {v[1] for v in first.values()}
    res = load_sweep(out)
    assert res.complete and bit_identical(res.results, serial_map.results)
    assert (out / "sweep.png").is_file() and json.loads((out / "summary.json").read_text())


# ------------------------------------------------------------------ Dask
def test_local_cluster_worker_killed_mid_run_same_table(serial_map, tol_study, tmp_path):
    """A real LocalCluster (2 worker processes); one worker is SIGKILLed while it holds
    a task; every task still completes and the table equals the serial run's."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        killed: dict[str, object] = {}

        def kill_busy(task):
            if killed:
                return
            busy = [(w, keys) for w, keys in client.processing().items() if keys]
            if busy:  # else: try again after the next task
                killed["pid"] = pids[busy[0][0]]
                killed["keys"] = list(busy[0][1])
                os.kill(killed["pid"], signal.SIGKILL)

        res = run_sweep(tol_study, tmp_path / "dask", scheduler=cluster.scheduler_address,
                        quiet=True, on_task=kill_busy)
        wrk = client.run(lambda: __import__("robustyaw").__file__)
    assert killed, "no worker was busy when the first task finished"
    assert res.complete
    assert bit_identical(res.results, serial_map.results)
    lost = [k.split("-", 2)[2] for k in killed["keys"]]  # dask key: sweep-<run>-<task>
    rows = res.table.to_pylist()
    assert lost and all(r["worker"] != f"{r['worker'].split(':')[0]}:{killed['pid']}"
                        for r in rows if r["task"] in lost)
    assert all(f.startswith(str(ROOT)) for f in wrk.values())


def test_dask_results_awaited_on_the_sweeps_own_client_loop(monkeypatch):
    # Regression: as_completed() without a loop takes the *default* client's loop, which
    # is the caller's when run_sweep runs inside `with Client(...)` (as in the test above);
    # a future then awaited on two loops fails when it is not yet done (intermittently).
    import distributed

    from robustyaw.sweep import execute

    seen = {}

    def fake_as_completed(futures, loop=None, **kw):
        seen["loop"] = loop
        return iter(())

    class Fut:
        def __init__(self, key):
            self.key = key

    class Stub:
        loop = object()

        def submit(self, fn, *args, key, **kw):
            return Fut(key)

        def cancel(self, futures):
            seen["cancelled"] = len(futures)

    monkeypatch.setattr(distributed, "as_completed", fake_as_completed)
    task = type("T", (), {"key": "k0"})()
    execute._dask(Stub(), {}, [task], None, None, "r" * 32, 0)
    assert seen == {"loop": Stub.loop, "cancelled": 1}


@pytest.mark.slow
def test_cli_default_local_cluster(serial_map, tmp_path):
    f = _write(tmp_path / "tol.toml", TOL_STUDY)
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    assert bit_identical(load_sweep(tmp_path / "o").results, serial_map.results)


# ------------------------------------------------------------------ other kinds
def test_scenario_sweep_smaller_box_has_larger_region(tmp_path):
    study = Study.from_dict({"kind": "scenarios", "scenario": OTHER, "scenarios": {
        "list": [{"name": "vendor B"}, {"name": "vendor B, tight zeta", "zeta": [0.4, 0.5]}],
        "resolution": {"n_actuator": 2, "n_times": 3, "grid": [8, 8], "max_depth": 1}}})
    res = run_sweep(study, tmp_path / "s", scheduler="none", quiet=True)
    assert isinstance(res, ScenarioSweep) and res.complete
    full, tight = res.rows()
    assert 0 < full["certified_area"] <= full["sampled_area"]
    assert tight["sampled_area"] >= full["sampled_area"] * (1 - 1e-6)
    assert tight["certified_area"] >= full["certified_area"]
    assert isinstance(full["paper_gains_certified"], bool)
    json.dumps(res.to_dict(), allow_nan=False)
    assert "vendor B" in res.summary()
    import matplotlib

    matplotlib.use("Agg")
    assert res.plot().get_xlabel() == "Kp"
    assert len(res.plot_multiples().axes) >= 2


def test_monte_carlo_chunks_include_the_corners_once(tmp_path):
    from robustyaw.sim.montecarlo import monte_carlo

    sc = Scenario.from_dict(OTHER)
    study = Study.from_dict({"kind": "monte_carlo", "scenario": OTHER, "monte_carlo": {
        "gains": [[1.33, 0.2], [2.0, 0.3]], "n": 20, "draws_per_task": 8, "dt": 5e-4}})
    res = run_sweep(study, tmp_path / "m", scheduler="none", quiet=True)
    assert isinstance(res, MonteCarloSweep) and res.n_tasks == 6 and res.complete
    g = res.per_gain()
    assert [r["n_runs"] for r in g] == [20, 20]
    first = res.table.filter(res.table.column("start").to_numpy() == 0)
    corners = monte_carlo(1.33, 0.2, sc, n=8, dt=5e-4)
    assert np.allclose(first.column("delta_abs_max_per_run")[0].as_py(),
                       corners.delta_abs_max_per_run, rtol=1e-12)
    all_runs = np.concatenate(res.table.column("delta_abs_max_per_run").to_pylist()[:3])
    assert g[0]["delta_abs_max"] == pytest.approx(all_runs.max())
    json.dumps(res.to_dict(), allow_nan=False)
    assert "sampled evidence" in res.summary()


@pytest.mark.parametrize("path", sorted((ROOT / "examples" / "studies").glob("*.toml")),
                         ids=lambda p: p.stem)
def test_example_studies_parse(path):
    study = load_study(path)
    assert study.digest() == Study.from_dict(study.to_dict()).digest()


def test_default_marks_follow_the_scenario(tmp_path):
    """The paper's gains are marked on a study of the paper's scenario only."""
    paper = Study.from_dict({"kind": "tolerance_map", "tolerance_map": {"grid": [4, 4]}})
    assert [m[0] for m in paper.marks] == ["paper (1.33, 0.2)"]
    other = Study.from_dict({"kind": "tolerance_map", "tolerance_map": {"grid": [4, 4]},
                             "scenario": {"tau1": [0.002, 0.02], "tau2": [0.01, 0.03],
                                          "zeta": [0.45, 0.6], "t": [0.35, 0.65]}})
    assert other.marks == ()
    mine = Study.from_dict({"kind": "tolerance_map", "tolerance_map": {"grid": [4, 4]},
                            "marks": {"mine": [2.0, 0.5]}})
    assert mine.marks == (("mine", 2.0, 0.5),)


def test_shipped_tolerance_map_gives_its_own_mark_a_value():
    """examples/studies/tolerance_map.toml: the cell of each mark does not touch Kp = 0 (the
    loop's pole at the origin, never certified) and is certified at the scenario's box."""
    study = load_study(ROOT / "examples" / "studies" / "tolerance_map.toml")
    spec = study.to_dict()["tolerance_map"]
    (k0, k1), (d0, d1) = spec["kp_range"], spec["kd_range"]
    nk, nd = spec["grid"]
    sc = Scenario.from_dict(study.to_dict()["scenario"])
    for _, kp, kd in study.marks:
        i, j = int((kp - k0) // ((k1 - k0) / nk)), int((kd - d0) // ((d1 - d0) / nd))
        cell = [k0 + i * (k1 - k0) / nk, k0 + (i + 1) * (k1 - k0) / nk,
                d0 + j * (d1 - d0) / nd, d0 + (j + 1) * (d1 - d0) / nd]
        assert cell[0] > 0 and cell[0] <= kp <= cell[1] and cell[2] <= kd <= cell[3]
        assert cell_certified(sc, [cell], 1.0)[0]

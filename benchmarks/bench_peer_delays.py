"""Side by side on the time-delay examples of glob_stab's suite: time, memory, certified share.

Runs every example of ``tests/data/delay_suite.toml`` with robustyaw (``robust_region``
for the crane, at the example's ``region_max_boxes`` work budget, default the engine's;
``parameter_map`` for the planes: 16 x 16 cells and 3 refinements unless the example
states ``map_grid`` / ``map_depth``) and, when available (and not ``--no-peer``), with
glob_stab (Schauss, Peer, Buss, IEEE TAC 2017) on the same machine, each in its own
process (wall time, peak resident memory). The peer is not part of robustyaw: set

    GLOB_STAB=/path/to/bin/glob_stab
    GLOB_STAB_EXAMPLES=/path/to/glob_stab/examples

(without them only robustyaw runs). Agreement: points drawn in each tool's certified
set are checked by the argument principle (sampled evidence,
:func:`robustyaw.analyses.quasipolynomial.unstable_root_count`); a point certified by
either tool and unstable there is a disagreement.

    PYTHONPATH=. python benchmarks/bench_peer_delays.py [--only NAME ...] [--timeout 300]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import tomllib

ROOT = Path(__file__).resolve().parents[1]
SUITE = ROOT / "tests" / "data" / "delay_suite.toml"

RUN_RY = r"""
import json, resource, sys, time, tomllib
import numpy as np
import robustyaw as ry
from robustyaw.family.delay import DelayFamily
ex = [e for e in tomllib.load(open(sys.argv[1], "rb"))["example"] if e["name"] == sys.argv[2]][0]
fam = DelayFamily.from_dict(ex["family"])
t = time.perf_counter()
extra = {}
if ex["kind"] == "region":
    from robustyaw.region.certified import MAX_BOXES, RefinementBudget
    budget = RefinementBudget(max_boxes=ex.get("region_max_boxes", MAX_BOXES))
    r = ry.robust_region(fam, ex["window"], budget=budget)
    cells, area = r.certified.cells, r.certified.area
    extra = {"boxes": r.certified.certificates.n_boxes, "max_boxes": budget.max_boxes,
             "tightness": r.certified.tightness.value}
    (x0, x1), (y0, y1) = ex["window"]
else:
    m = ry.parameter_map(fam, ex["x"], ex["y"], bounds=ex["bounds"],
                         grid=tuple(ex.get("map_grid", (16, 16))),
                         max_depth=ex.get("map_depth", 3), max_boxes=50_000_000)
    cells, area = m.cells, m.area
    (x0, x1), (y0, y1) = ex["bounds"]
dt = time.perf_counter() - t
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"time_s": dt, "rss_mb": rss, "area": area, **extra,
                  "share": area / ((x1 - x0) * (y1 - y0)), "cells": cells.tolist()}))
"""

RUN_PEER = r"""
import resource, subprocess, sys, time, json
t = time.perf_counter()
r = subprocess.run(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   timeout=float(sys.argv[1]))
print(json.dumps({"time_s": time.perf_counter() - t, "rc": r.returncode,
                  "rss_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024}))
"""


def peer_boxes(path: Path, kind: str = "constraint_satisfied") -> np.ndarray:
    """Boxes ``(x_lo, x_hi, y_lo, y_hi)`` of one kind from the peer's matlab output."""
    vals: dict = {}
    pat = re.compile(rf"{kind}\((\d+), (\d+), (\d+)\) = (\S+);")
    for line in path.read_text().splitlines():
        m = pat.match(line)
        if m:
            vals[(int(m.group(1)), int(m.group(2)), int(m.group(3)))] = float(m.group(4))
    n = max((i for i, _, _ in vals), default=0)
    return np.array([[vals[(i, 1, 1)], vals[(i, 1, 2)], vals[(i, 2, 1)], vals[(i, 2, 2)]]
                     for i in range(1, n + 1)]).reshape(-1, 4)


def unstable_at(ex, fam, pts: np.ndarray, n_members: int = 2) -> np.ndarray:
    """Per point of the plane: some sampled member is unstable (argument principle)."""
    from robustyaw.analyses.quasipolynomial import unstable_root_count
    from robustyaw.region.robust import sample_members

    bad = np.zeros(pts.shape[0], dtype=bool)
    if ex["kind"] == "region":
        for q in sample_members(fam, n_members):
            co, de = fam.term_coefficients(np.broadcast_to(q, (pts.shape[0], fam.n_params)),
                                           pts)
            bad |= unstable_root_count(co, de) > 0
        return bad
    ix, iy = fam.names.index(ex["x"]), fam.names.index(ex["y"])
    for q in sample_members(fam, n_members):
        qq = np.broadcast_to(q, (pts.shape[0], fam.n_params)).copy()
        qq[:, ix], qq[:, iy] = pts[:, 0], pts[:, 1]
        co, de = fam.term_coefficients(qq, None)
        bad |= unstable_root_count(co, de) > 0
    return bad


def draw(cells: np.ndarray, n: int, rng) -> np.ndarray:
    if not cells.shape[0]:
        return np.zeros((0, 2))
    w = (cells[:, 1] - cells[:, 0]) * (cells[:, 3] - cells[:, 2])
    i = rng.choice(cells.shape[0], size=n, p=w / w.sum())
    u = rng.random((n, 2))
    return np.stack([cells[i, 0] + u[:, 0] * (cells[i, 1] - cells[i, 0]),
                     cells[i, 2] + u[:, 1] * (cells[i, 3] - cells[i, 2])], axis=1)


def main(argv=None) -> int:
    from robustyaw.family.delay import DelayFamily

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--points", type=int, default=400)
    ap.add_argument("--no-peer", action="store_true", help="robustyaw only")
    args = ap.parse_args(argv)
    peer = os.environ.get("GLOB_STAB")
    peer_ex = os.environ.get("GLOB_STAB_EXAMPLES")
    if not (peer and peer_ex and Path(peer).exists() and Path(peer_ex).is_dir()):
        print("glob_stab not found (set GLOB_STAB and GLOB_STAB_EXAMPLES): robustyaw only")
        peer = None
    if args.no_peer:
        peer = None
    suite = tomllib.loads(SUITE.read_text())["example"]
    rng = np.random.default_rng(0)
    rows = []
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for ex in suite:
        if args.only and ex["name"] not in args.only:
            continue
        fam = DelayFamily.from_dict(ex["family"])
        bounds = ex["window"] if ex["kind"] == "region" else ex["bounds"]
        plane = (bounds[0][1] - bounds[0][0]) * (bounds[1][1] - bounds[1][0])
        out = subprocess.run([sys.executable, "-c", RUN_RY, str(SUITE), ex["name"]],
                             capture_output=True, text=True, env=env, check=True)
        ry_res = json.loads(out.stdout.strip().splitlines()[-1])
        ry_cells = np.array(ry_res.pop("cells")).reshape(-1, 4)
        row = {"example": ex["name"], "ry_time_s": ry_res["time_s"],
               "ry_rss_mb": ry_res["rss_mb"], "ry_share": ry_res["share"],
               **{k: ry_res[k] for k in ("boxes", "max_boxes", "tightness") if k in ry_res}}
        print(json.dumps({"robustyaw": row}), flush=True)
        bad_ry = unstable_at(ex, fam, draw(ry_cells, args.points, rng))
        row["ry_points_unstable"] = int(bad_ry.sum())
        if peer and "peer_chEq" in ex:      # examples the peer states otherwise: ours only
            with tempfile.TemporaryDirectory() as tmp:
                o = Path(tmp) / "out.m"
                opts = ["-j", "-f"] + ([] if ex["name"].startswith("crane")
                                       else ["--tm_order=3"])
                cmd = [peer, "-t", str(args.threads), "-c",
                       str(Path(peer_ex) / ex["peer_chEq"]), "-p",
                       str(Path(peer_ex) / ex["peer_p"]), *opts, "-o", str(o)]
                try:
                    res = subprocess.run([sys.executable, "-c", RUN_PEER,
                                          str(args.timeout), *cmd], capture_output=True,
                                         text=True, timeout=args.timeout + 30)
                    pr = json.loads(res.stdout.strip().splitlines()[-1])
                except (subprocess.TimeoutExpired, json.JSONDecodeError, IndexError):
                    pr = {"time_s": float("nan"), "rc": "timeout", "rss_mb": float("nan")}
                row.update({"peer_time_s": pr["time_s"], "peer_rss_mb": pr["rss_mb"],
                            "peer_rc": pr["rc"]})
                if o.exists():
                    # the peer lists violated, boundary and marginal boxes; the rest of
                    # the plane is what it certifies
                    listed = np.concatenate([peer_boxes(o, k) for k in (
                        "constraint_violated", "constraint_boundary",
                        "constraint_marginal", "constraint_satisfied")[:3]])
                    area = float(np.sum((listed[:, 1] - listed[:, 0])
                                        * (listed[:, 3] - listed[:, 2])))
                    row["peer_share"] = 1.0 - area / plane
                    u = rng.random((20 * args.points, 2))
                    p = np.stack([bounds[0][0] + u[:, 0] * (bounds[0][1] - bounds[0][0]),
                                  bounds[1][0] + u[:, 1] * (bounds[1][1] - bounds[1][0])], 1)
                    inside = np.zeros(p.shape[0], bool)
                    for c0 in range(0, listed.shape[0], 2000):
                        b = listed[c0:c0 + 2000]
                        inside |= ((p[:, None, 0] >= b[None, :, 0])
                                   & (p[:, None, 0] <= b[None, :, 1])
                                   & (p[:, None, 1] >= b[None, :, 2])
                                   & (p[:, None, 1] <= b[None, :, 3])).any(axis=1)
                    bad = unstable_at(ex, fam, p[~inside][:args.points])
                    row["peer_points_unstable"] = int(bad.sum())
                    viol = peer_boxes(o, "constraint_violated")
                    q = draw(ry_cells, args.points, rng)
                    hit = np.zeros(q.shape[0], bool)
                    for c0 in range(0, viol.shape[0], 2000):
                        b = viol[c0:c0 + 2000]
                        hit |= ((q[:, None, 0] > b[None, :, 0]) & (q[:, None, 0] < b[None, :, 1])
                                & (q[:, None, 1] > b[None, :, 2])
                                & (q[:, None, 1] < b[None, :, 3])).any(axis=1)
                    row["ry_points_in_peer_violated"] = int(hit.sum())
        rows.append(row)
        print(json.dumps(row), flush=True)
    print("\n| example | robustyaw | glob_stab | certified share ry / peer | disagreements |")
    print("|---|---|---|---|---|")
    for r in rows:
        peer_t = (f"{r['peer_time_s']:.1f} s, {r['peer_rss_mb']:.0f} MB"
                  if "peer_time_s" in r else "not run")
        ps = f"{100 * r['peer_share']:.1f} %" if "peer_share" in r else "-"
        dis = r["ry_points_unstable"] + r.get("peer_points_unstable", 0) + \
            r.get("ry_points_in_peer_violated", 0)
        print(f"| {r['example']} | {r['ry_time_s']:.1f} s, {r['ry_rss_mb']:.0f} MB | {peer_t} "
              f"| {100 * r['ry_share']:.1f} % / {ps} | {dis} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark: the published suite side by side with the verified C++ peer glob_stab.

Runs every problem of ``robustyaw/data/suite`` (the delay-free examples of the example
set of Schauss, Peer and Buss's tool glob_stab, IEEE TAC 2017) through robustyaw and,
in the same run on the same machine, through a glob_stab binary: wall time, peak
memory (maximum resident set size of each run's own process) and the certified share
(the certified area of the plane for gain regions and parameter maps; the verdict for
robust-stability problems).

glob_stab's input is written here from robustyaw's problem data (its ``.chEq`` and
``.p`` text formats: coefficients of ascending powers of s, mapped axes at the
problem's ``peer_resolution``), and its Matlab output is read by this script: the
plane less the listed ``constraint_violated``, ``constraint_boundary`` and
``constraint_marginal`` boxes is what it certifies stable. A box problem's verdict is
read from its log (a box whose value set "includes zero" makes it not stable).

Usage::

    GLOB_STAB=/path/to/glob_stab python benchmarks/bench_peer_suite.py
    python benchmarks/bench_peer_suite.py --only crane_2d1 garloff1999ex1 --repeat 3
    python benchmarks/bench_peer_suite.py --before /path/to/an/older/checkout

Without ``GLOB_STAB`` (or when the file is missing) only robustyaw runs, with a
message. robustyaw's wall time is the call itself (imports excluded; the problem is
loaded before the clock starts); its memory is the peak resident set of the process
that ran it, interpreter and imports included. Absolute times drift with the load of
the machine: compare the two tools within one run.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

CHILD = r"""
import json, sys, time
from robustyaw.region.suite import load_problem, Question
import flint, scipy.linalg, shapely  # imports before the clock
import robustyaw.region.parameter_map, robustyaw.region.robust  # noqa: F401
t, c = time.perf_counter(), time.process_time()
try:
    p = load_problem(sys.argv[1])
    kw = {}
    if len(sys.argv) > 2 and p.question is Question.GAIN_REGION:
        from robustyaw.region.certified import RefinementBudget
        kw["budget"] = RefinementBudget(target=float(sys.argv[2]))
    t, c = time.perf_counter(), time.process_time()
    r = p.run(**kw)
except Exception as exc:  # the run is reported, not hidden
    print(json.dumps({"error": f"{type(exc).__name__}: {exc}",
                      "wall": time.perf_counter() - t}))
    raise SystemExit(0)
wall = time.perf_counter() - t
out = {"wall": wall, "cpu": time.process_time() - c}
if p.question is Question.GAIN_REGION:
    out.update(area=r.certified.area, sampled=r.sampled_area,
               stop=r.certified.tightness.value)
elif p.question is Question.PARAMETER_MAP:
    out.update(area=r.area, fraction=r.fraction)
else:
    out.update(verdict=r.verdict.name)
print(json.dumps(out))
"""


def _decimal(c: Fraction) -> str:
    """Exact decimal text of a rational with a terminating expansion (else a float)."""
    num, den = c.numerator, c.denominator
    k = 0
    while den % 2 == 0 or den % 5 == 0:
        if den % 10 == 0:
            den //= 10
        elif den % 2 == 0:
            den //= 2
            num *= 5
        else:
            den //= 5
            num *= 2
        k += 1
    if den != 1:
        return repr(float(c))
    sign = "-" if num < 0 else ""
    digits = str(abs(num)).rjust(k + 1, "0")
    return sign + (digits[:-k] + "." + digits[-k:] if k else digits)


def _term_text(c: Fraction, names, e) -> str:
    factors = [n for n, k in zip(names, e, strict=True) for _ in range(k)]
    mag = _decimal(abs(c))
    body = "*".join(([] if mag == "1" and factors else [mag]) + factors)
    return body


def _poly_text(terms: list[tuple[Fraction, tuple[str, ...], tuple[int, ...]]]) -> str:
    parts = []
    for c, names, e in terms:
        if c == 0:
            continue
        t = _term_text(c, names, e)
        parts.append(("- " if c < 0 else "+ ") + t)
    if not parts:
        return "0"
    text = " ".join(parts)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


def peer_input(problem) -> tuple[str, str]:
    """glob_stab's ``.chEq`` and ``.p`` text for a suite problem."""
    fam = problem.family
    n = fam.degree
    polys = fam.polynomials()
    gain_names = fam.gain_names
    lines = []
    for k in range(n + 1):                    # chEq[k]: coefficient of s^k
        terms = []
        for g, x in enumerate(polys):
            p = x[n - k]
            extra = () if g == 0 else (gain_names[g - 1],)
            for e, c in sorted(p.terms.items()):
                terms.append((Fraction(c), tuple(p.names) + extra, tuple(e) + (1,) * len(extra)))
        lines.append(f"chEq[{k}] = {_poly_text(terms)};")
    res = problem.peer_resolution or 0.01
    plines = []
    if problem.question.value == "gain_region":
        for name, (lo, hi) in zip(gain_names, problem.window, strict=True):
            plines.append(f"{name}({lo!r},{hi!r},{res!r});")
    mapped = problem.axes or ()
    for i, name in enumerate(fam.names):
        lo, hi = fam.box[i]
        if name in mapped:
            wlo, whi = problem.window[mapped.index(name)]
            plines.append(f"{name}({wlo!r},{whi!r},{res!r});")
        else:
            plines.append(f"{name}({lo!r},{hi!r});")
    return "\n".join(lines) + "\n", "\n".join(plines) + "\n"


TIME = "/usr/bin/time"


def _run_with_rss(cmd, env=None, cwd=None):
    """``(stdout, stderr, wall s, peak RSS in MB, CPU s)`` of one program.

    The peak is the program's own (GNU time's ``%M`` when ``/usr/bin/time`` exists;
    otherwise ``os.wait4``, which also counts the forked interpreter before exec).
    """
    use_time = Path(TIME).is_file()
    with tempfile.NamedTemporaryFile("r", suffix=".rss") as rss_file:
        full = [TIME, "-f", "%M %U %S", "-o", rss_file.name, *cmd] if use_time else list(cmd)
        t = time.perf_counter()
        with tempfile.TemporaryFile("w+") as fo, tempfile.TemporaryFile("w+") as fe:
            proc = subprocess.Popen(full, stdout=fo, stderr=fe, env=env, cwd=cwd, text=True)
            _, _, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - t
            fo.seek(0)
            fe.seek(0)
            out, err = fo.read(), fe.read()
        rss = usage.ru_maxrss / 1024.0
        cpu = usage.ru_utime + usage.ru_stime
        if use_time:
            text = Path(rss_file.name).read_text().split()
            if len(text) >= 3 and text[-3].isdigit():
                rss = int(text[-3]) / 1024.0
                cpu = float(text[-2]) + float(text[-1])
    return out, err, wall, rss, cpu


def parse_peer_output(path: Path) -> dict:
    """Areas of glob_stab's listed boxes per kind, and the mapped plane's ranges."""
    text = path.read_text()
    ranges = {(int(a), int(b)): float(v) for a, b, v in
              re.findall(r"ranges\((\d+), (\d+)\) = (\S+);", text)}
    boxes: dict[str, dict[int, dict[tuple[int, int], float]]] = {}
    for kind, i, dim, end, v in re.findall(
            r"(constraint_\w+)\((\d+), (\d+), (\d+)\) = (\S+);", text):
        boxes.setdefault(kind, {}).setdefault(int(i), {})[(int(dim), int(end))] = float(v)
    areas = {}
    for kind, by_box in boxes.items():
        areas[kind] = sum((b[(1, 2)] - b[(1, 1)]) * (b[(2, 2)] - b[(2, 1)])
                          for b in by_box.values())
    plane = (ranges[(1, 2)] - ranges[(1, 1)]) * (ranges[(2, 2)] - ranges[(2, 1)])
    unstable = sum(areas.get(k, 0.0) for k in ("constraint_violated", "constraint_boundary",
                                               "constraint_marginal"))
    return {"plane": plane, "areas": areas, "stable": plane - unstable,
            "n_boxes": {k: len(v) for k, v in boxes.items()}}


def run_peer(binary: str, problem, threads: int) -> dict:
    ch, pp = peer_input(problem)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "p.chEq").write_text(ch)
        (d / "p.p").write_text(pp)
        out, err, wall, rss, cpu = _run_with_rss([binary, "-t", str(threads), "-c", "p.chEq",
                                                  "-p", "p.p", "-f", "-o", "out.m"], cwd=tmp)
        res = {"wall": wall, "rss_mb": rss, "cpu": cpu}
        if (d / "out.m").exists():
            res.update(parse_peer_output(d / "out.m"))
        else:
            res["verdict"] = "not stable" if "includes zero" in out else "stable"
        if "Total time" not in out:
            res["error"] = (err or out)[-300:]
    return res


def run_robustyaw(name: str, path: str | None, target: float | None = None) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = path or str(HERE)
    # run outside any checkout: `python -c` puts the working directory first on the path
    extra = [] if target is None else [repr(float(target))]
    out, err, wall, rss, _ = _run_with_rss([sys.executable, "-c", CHILD, name, *extra],
                                           env=env, cwd=tempfile.gettempdir())
    try:
        res = json.loads(out.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        res = {"error": err[-300:]}
    res["rss_mb"] = rss
    res["process_wall"] = wall
    return res


def _median(results: list[dict]) -> dict | None:
    """The run with the median wall time, with the median CPU time and the largest
    memory of all runs (None without runs)."""
    if not results:
        return None
    ok = [r for r in results if "wall" in r] or results
    ok.sort(key=lambda r: r.get("wall", 0.0))
    out = dict(ok[len(ok) // 2])
    cpus = sorted(r["cpu"] for r in ok if "cpu" in r)
    if cpus:
        out["cpu"] = cpus[len(cpus) // 2]
    out["rss_mb"] = max(r.get("rss_mb", 0.0) for r in results)
    out["runs"] = len(results)
    return out


def _share(r: dict, key: str) -> str:
    if "error" in r:
        return "error: " + r["error"][:60]
    if "verdict" in r:
        return str(r["verdict"]).lower().replace("_", " ")
    return f"{r[key]:.6g}"


def main(argv=None) -> int:
    from robustyaw.region.suite import load_problem, problem_names

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="problem names")
    ap.add_argument("--threads", type=int, default=2, help="glob_stab threads (-t)")
    ap.add_argument("--robustyaw-path", default=None,
                    help="PYTHONPATH of the robustyaw to measure (default: this checkout)")
    ap.add_argument("--before", default=None,
                    help="PYTHONPATH of a second robustyaw (e.g. an older commit) measured "
                         "in the same run, in extra columns")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs of each tool per problem, interleaved; the median wall and "
                         "CPU time and the largest memory are reported")
    ap.add_argument("--target", type=float, default=None,
                    help="also run each gain region at this undecided-share target (an "
                         "extra row; the default is the package's 1 %%)")
    ap.add_argument("--json", default=None, help="write the results here")
    args = ap.parse_args(argv)
    binary = os.environ.get("GLOB_STAB")
    if not binary or not Path(binary).is_file():
        print(f"GLOB_STAB not set or not a file ({binary!r}): running robustyaw only")
        binary = None
    names = args.only or problem_names()
    rows = []
    print("wall seconds (CPU seconds in brackets; glob_stab's CPU adds its threads)")
    head = ("| example | glob_stab wall | glob_stab memory | glob_stab certified | "
            "robustyaw wall | robustyaw memory | robustyaw certified |")
    if args.before:
        head += " before: wall | before: memory | before: certified |"
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    for name in names:
        prob = load_problem(name)
        runs: dict[str, list] = {"peer": [], "ours": [], "old": []}
        for _ in range(max(1, args.repeat)):
            if binary:
                runs["peer"].append(run_peer(binary, prob, args.threads))
            runs["ours"].append(run_robustyaw(name, args.robustyaw_path))
            if args.before:
                runs["old"].append(run_robustyaw(name, args.before))
        extra = args.target is not None and prob.question.value == "gain_region"
        for _ in range(max(1, args.repeat) if extra else 0):
            runs.setdefault("target", []).append(run_robustyaw(name, args.robustyaw_path,
                                                               args.target))
        peer, ours, old = (_median(runs[k]) for k in ("peer", "ours", "old"))
        rows.append({"name": name, "glob_stab": peer, "robustyaw": ours, "before": old})
        _print_row(name, peer, ours, old)
        if extra:
            tgt = _median(runs["target"])
            rows.append({"name": f"{name} (target {args.target:g})", "glob_stab": peer,
                         "robustyaw": tgt})
            _print_row(f"{name}, {100 * args.target:g} % target", peer, tgt, None,
                       blank_before=bool(args.before))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


def _print_row(name, peer, ours, old, blank_before=False):
    """One markdown row."""
    if peer is None:
        pcol = "| - | - | - "
    else:
        pcol = (f"| {peer['wall']:.2f} s ({peer['cpu']:.2f}) | {peer['rss_mb']:.0f} MB | "
                f"{_share(peer, 'stable')} ")
    ocol = (f"| {ours.get('wall', float('nan')):.2f} s ({ours.get('cpu', float('nan')):.2f})"
            f" | {ours['rss_mb']:.0f} MB | {_share(ours, 'area')} |")
    if old is not None:
        ocol += (f" {old.get('wall', float('nan')):.2f} s ({old.get('cpu', float('nan')):.2f})"
                 f" | {old['rss_mb']:.0f} MB | {_share(old, 'area')} |")
    elif blank_before:
        ocol += " - | - | - |"
    print(f"| {name} " + pcol + ocol, flush=True)


if __name__ == "__main__":
    raise SystemExit(main())

"""Command line: ``robustyaw report | paper | scenario | sweep``.

One function per subcommand over the public API; :func:`main` parses the arguments
and returns the exit status (0 success, 2 bad input, 1 an analysis error), printing a
one-line reason on stderr for any failure. File-system problems (an ``--out`` that
cannot be created or written, a read-only target of ``scenario --write``) are bad
input: exit status 2, checked before any analysis runs.

Examples
--------
>>> main(["--version"])  # doctest: +SKIP
robustyaw 0.1.0
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main", "build_parser", "cmd_report", "cmd_paper", "cmd_scenario", "cmd_sweep",
           "check_output_dir", "option_message", "single_threaded_blas"]

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2


class _UsageError(Exception):
    """Bad command-line input (exit status 2); the message is printed as one line."""


def _error(msg: str) -> None:
    print(f"robustyaw: error: {' '.join(str(msg).split())}", file=sys.stderr)


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {n}")
    return n


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (subcommands ``report``, ``paper``, ``scenario``)."""
    from robustyaw import __version__

    parser = argparse.ArgumentParser(
        prog="robustyaw",
        description="Robust-control analysis of a launch-vehicle yaw PD loop with an "
                    "uncertain steering machine.")
    parser.add_argument("--version", action="version", version=f"robustyaw {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    rep = sub.add_parser("report", help="compute everything and write report.html, "
                                        "report.pdf and results.json")
    rep.add_argument("--scenario", metavar="FILE.toml", type=Path,
                     help="scenario file (default: the paper's scenario; see "
                          "'robustyaw scenario --write')")
    rep.add_argument("--out", metavar="DIR", type=Path, default=Path("robustyaw-report"),
                     help="output directory (default: ./robustyaw-report)")
    rep.add_argument("--quiet", action="store_true", help="no progress, no summary")
    rep.add_argument("--jobs", metavar="N", type=_positive_int, default=1,
                     help="worker processes for the independent analyses (default 1)")
    rep.add_argument("--json", action="store_true",
                     help="print results.json on stdout (instead of the summary)")
    rep.add_argument("--full", action="store_true",
                     help="put the bulky data (single-member polygons, sub-box certificates, "
                          "raw results) into results.json too")
    rep.add_argument("--seed", metavar="N", type=int, default=0,
                     help="seed of the Monte Carlo draws (default 0)")
    rep.add_argument("--sweep", metavar="DIR", type=Path, default=None,
                     help="add a finished design study (a `robustyaw sweep` folder)")
    rep.add_argument("--fast", action="store_true",
                     help="coarse resolutions and few Monte Carlo runs (smoke test; the "
                          "report says so)")
    rep.set_defaults(func=cmd_report)

    pap = sub.add_parser("paper", help="reproduce the paper's figures and numbers")
    pap.add_argument("--out", metavar="DIR", type=Path, default=Path("robustyaw-paper"),
                     help="output directory (default: ./robustyaw-paper)")
    pap.add_argument("--quiet", action="store_true", help="print nothing on success")
    pap.set_defaults(func=cmd_paper)

    sce = sub.add_parser("scenario", help="write the default scenario as a TOML template")
    sce.add_argument("--write", metavar="FILE", type=Path, required=True,
                     help="where to write the TOML file")
    sce.add_argument("--force", action="store_true", help="overwrite an existing file")
    sce.set_defaults(func=cmd_scenario)

    swp = sub.add_parser("sweep", help="run a study (tolerance map, scenario sweep, Monte "
                                       "Carlo) on Dask or serially, results in Parquet")
    swp.add_argument("study", metavar="STUDY.toml", type=Path, help="study file")
    swp.add_argument("--out", metavar="DIR", type=Path, default=Path("robustyaw-sweep"),
                     help="sweep directory (default: ./robustyaw-sweep)")
    swp.add_argument("--scheduler", metavar="ADDR", default="local",
                     help="'local' (default: a LocalCluster of processes), 'none' (serial, "
                          "bit-identical) or an existing cluster's tcp://HOST:PORT")
    swp.add_argument("--workers", metavar="N", type=_positive_int, default=2,
                     help="LocalCluster worker processes (default 2)")
    swp.add_argument("--threads", metavar="N", type=_positive_int, default=1,
                     help="threads per LocalCluster worker (default 1)")
    swp.add_argument("--resume", action="store_true",
                     help="continue the sweep in --out, skipping finished tasks")
    swp.add_argument("--no-dashboard", action="store_true",
                     help="start the LocalCluster without its Dask dashboard")
    swp.add_argument("--quiet", action="store_true", help="no progress, no summary")
    swp.set_defaults(func=cmd_sweep)
    return parser


def option_message(message: str, flag: str, path: Path, api: str = "path") -> str:
    """An API error about ``path`` reworded for the command line: it names the user's
    option (``--scenario``) instead of the function's argument (``path``), and the file once.

    Examples
    --------
    >>> option_message("`path` 'a.toml' is not valid TOML: x", "`--scenario`", Path("a.toml"))
    "`--scenario` 'a.toml' is not valid TOML: x"
    >>> option_message("`tau1` must be an interval", "`--scenario`", Path("a.toml"))
    "`--scenario` 'a.toml': `tau1` must be an interval"
    >>> option_message("`out` 'd' holds a different study", "`--out`", Path("d"), api="out")
    "`--out` 'd' holds a different study"
    """
    import re

    text = " ".join(str(message).split())
    m = re.match(rf"`{api}` ('(?:[^'\\]|\\.)*'|\"(?:[^\"\\]|\\.)*\")", text)
    if m is not None:
        return f"{flag} {str(path)!r}{text[m.end():]}"
    return f"{flag} {str(path)!r}: {text.replace(f'`{api}`', flag)}"


def _load_scenario(path: Path | None):
    from robustyaw.errors import ScenarioError
    from robustyaw.model.scenario import Scenario

    if path is None:
        return Scenario.paper()
    if path.is_dir():
        raise _UsageError(f"`--scenario` {str(path)!r} is a directory, not a scenario file "
                          "(give the path of a .toml file)")
    if not path.is_file():
        raise _UsageError(f"`--scenario` {str(path)!r}: no such file")
    try:
        return Scenario.from_toml(path)
    except ScenarioError as exc:
        raise _UsageError(option_message(str(exc), "`--scenario`", path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise _UsageError(f"`--scenario` {str(path)!r}: cannot read: {exc}") from None


def _fs_error(flag: str, path: Path, exc: OSError, what: str) -> _UsageError:
    reason = exc.strerror or type(exc).__name__
    return _UsageError(f"{flag} {str(path)!r}: {what}: {reason}")


def check_output_dir(path: Path, flag: str = "`--out`") -> None:
    """Fail early (before any analysis) unless ``path`` is, or can be made, a writable directory.

    Raises
    ------
    _UsageError
        With a one-line reason: a file in the way, a missing permission, a read-only or
        pseudo file system.
    """
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        if probe == path:
            raise _UsageError(f"{flag} {str(path)!r} exists and is not a directory")
        raise _UsageError(f"{flag} {str(path)!r}: {str(probe)!r} is a file, not a directory")
    try:  # a real write test: permission bits do not tell read-only mounts (or root) apart
        tmp = tempfile.mkdtemp(prefix=".robustyaw-probe-", dir=probe)
        os.rmdir(tmp)
    except OSError as exc:
        what = "cannot write there" if probe == path else f"cannot create it in {str(probe)!r}"
        raise _fs_error(flag, path, exc, what) from None


def _progress(quiet: bool):
    if quiet:
        return None
    from robustyaw.report.progress import TerminalProgress

    return TerminalProgress()


#: Environment variables that cap the thread pools of the BLAS/OpenMP libraries.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                         "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


def single_threaded_blas() -> None:
    """One BLAS thread in this process and in the worker processes it starts.

    The report's linear algebra is on small matrices (orders 3 to 30): a multi-threaded
    BLAS only spins its threads there (on 2 cores it about doubled the CPU time of the
    finite-burn envelope, for the same numbers). The environment variables are set for
    the workers that ``--jobs`` starts (unless the user set them); the pools already
    loaded in this process are capped with threadpoolctl. Results do not depend on it.
    """
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a dependency; without it only the workers
        return
    try:
        n = max(1, int(os.environ["OPENBLAS_NUM_THREADS"]))
    except ValueError:
        n = 1
    threadpool_limits(limits=n, user_api="blas")


def cmd_report(args: argparse.Namespace) -> int:
    """``robustyaw report``: check the output, compute, then write all three files together."""
    single_threaded_blas()
    scenario = _load_scenario(args.scenario)
    check_output_dir(args.out)
    sweep = None
    if args.sweep is not None:
        from robustyaw.sweep import SweepError
        from robustyaw.sweep.results import load_sweep

        if not args.sweep.is_dir():
            raise _UsageError(f"`--sweep` {str(args.sweep)!r}: "
                              + ("is a file, not a sweep directory" if args.sweep.exists()
                                 else "no such directory"))
        try:
            sweep = load_sweep(args.sweep)
        except (SweepError, OSError, ValueError) as exc:
            raise _UsageError(option_message(str(exc), "`--sweep`", args.sweep, api="out")) \
                from None
        mine, theirs = scenario.digest(), sweep.study.scenario.digest()
        if mine != theirs:
            raise _UsageError(
                f"`--sweep` {str(args.sweep)!r} is a study of scenario "
                f"{sweep.study.scenario.name!r} (digest {theirs[:12]}), not of the report's "
                f"scenario {scenario.name!r} (digest {mine[:12]}): a figure shown with the "
                "report must be about the same scenario")
    from robustyaw.report import render_report  # heavy imports only once the input is good
    from robustyaw.study import run_study

    progress = _progress(args.quiet)
    try:
        study = run_study(scenario, jobs=args.jobs, fast=args.fast, seed=args.seed,
                          progress=progress)
        if progress is not None:
            progress.phase("rendering report.html, report.pdf and results.json")
        report = render_report(study, full=args.full, command=["robustyaw", *args.argv],
                               sweep=sweep)
        try:
            paths = report.write(args.out)
        except OSError as exc:
            raise _fs_error("`--out`", args.out, exc, "cannot write the report") from None
    except KeyboardInterrupt:
        if progress is not None:
            progress.interrupted()
        raise
    finally:
        if progress is not None:
            progress.close()
    if args.json:
        print(report.to_json())
    elif not args.quiet:
        print(report.summary())
        for p in paths.values():
            print(f"wrote {p}")
    return EXIT_OK


def cmd_paper(args: argparse.Namespace) -> int:
    """``robustyaw paper``: the paper's figures (PNG, SVG) and paper.json."""
    import robustyaw.reproduction.paper as paper

    check_output_dir(args.out)
    try:
        out = paper.reproduce(args.out)
    except OSError as exc:
        raise _fs_error("`--out`", args.out, exc, "cannot write") from None
    if not args.quiet:
        for name in out.get("figures", []):
            print(f"wrote {args.out / name}")
        print(f"wrote {args.out / 'paper.json'}")
    return EXIT_OK


_TEMPLATE_HEADER = """\
# robustyaw scenario (TOML). Edit and run: robustyaw report --scenario THIS_FILE
# Units: seconds, radians. Intervals are [lo, hi] with lo <= hi.
#   tau1, tau2   steering-machine time constants (s), > 0          (paper eq. 11)
#   zeta         steering-machine damping ratio, > 0
#   t            burn window (s), inside vehicle.fit_window
#   kp_range, kd_range   gain window to map (positive width)
#   a_rel_error  relative error on a_psidelta, in [0, 1)
#   sim_span     optional [t0, t1] (s) of every simulation and design criterion; default
#                the burn window t; must lie inside vehicle.fit_window
#   [requirements]  what the gains must meet over the box (docs/scenario.md):
#     delta_limit_rad             peak |delta| limit (default: vehicle.delta_limit)
#     delta_backoff_rad           margin kept from it (default 10 % of the limit)
#     delta_rate_limit_rad_per_s  peak |delta'| limit (default: none)
#     phase_margin_min_deg        worst phase margin (default 30; 0 removes it)
#     gain_margin_min_db          worst upper gain margin (default 6 dB; 0 removes it)
#     disk_margin_min             worst balanced disk margin alpha (default: none)
#     damping_min                 worst dominant yaw-mode damping (default 0.1)
#     psi_ratio_max               attitude target |psi(t1)|/|psi(t0)| (default: none)
#   [vehicle]    yaw-plane coefficients (docs/model.md), ascending powers of t
"""


def _inline_arrays(text: str) -> str:
    """Put tomli-w's one-number-per-line arrays on one line (``[0.001, 0.01]``)."""
    import re

    def join(m: re.Match) -> str:
        items = [x.strip().rstrip(",") for x in m.group(1).strip().splitlines()]
        return "[" + ", ".join(items) + "]"

    return re.sub(r"\[\n((?:[ \t]+[-+0-9.eE]+,\n)+)\]", join, text)


def cmd_scenario(args: argparse.Namespace) -> int:
    """``robustyaw scenario --write FILE``: the default scenario as a commented template."""
    import tomli_w

    from robustyaw.model.scenario import Scenario

    path: Path = args.write
    if path.is_dir():
        raise _UsageError(f"`--write` {str(path)!r} is a directory")
    if path.exists() and not args.force:
        raise _UsageError(f"`--write` {str(path)!r} exists; use --force to overwrite")
    parent = path.parent
    if not parent.is_dir():
        raise _UsageError(f"`--write` {str(path)!r}: directory {str(parent)!r} "
                          "does not exist")
    text = _TEMPLATE_HEADER + _inline_arrays(tomli_w.dumps(Scenario.paper().to_dict()))
    tmp = None
    try:  # atomic: a complete file or none
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}-", dir=parent)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise _fs_error("`--write`", path, exc, "cannot write") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return EXIT_OK


def cmd_sweep(args: argparse.Namespace) -> int:
    """``robustyaw sweep STUDY.toml``: run or resume a study; write its figure and summary."""
    from robustyaw.sweep import StudyError, SweepError, load_study, run_sweep
    from robustyaw.sweep.results import save_outputs

    if args.study.is_dir():
        raise _UsageError(f"study file {str(args.study)!r} is a directory, not a study file")
    if not args.study.is_file():
        raise _UsageError(f"study file {str(args.study)!r}: no such file")
    try:
        study = load_study(args.study)
    except StudyError as exc:
        raise _UsageError(option_message(str(exc), "study file", args.study)) from None
    try:
        result = run_sweep(study, args.out, scheduler=args.scheduler, n_workers=args.workers,
                           threads_per_worker=args.threads, resume=args.resume,
                           quiet=args.quiet, dashboard=not args.no_dashboard)
    except SweepError as exc:
        text = " ".join(str(exc).split())
        if text.startswith("`out` "):
            text = option_message(text, "`--out`", args.out, api="out")
        raise _UsageError(text.replace("`scheduler`", "`--scheduler`")
                          .replace("`n_workers`", "`--workers`")
                          .replace("`threads_per_worker`", "`--threads`")) from None
    paths = save_outputs(result, args.out)
    if not args.quiet:
        print(result.summary())
        for p in paths:
            print(f"wrote {p}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status instead of exiting.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).
    """
    from robustyaw.errors import RobustYawError

    parser = build_parser()
    try:
        args = parser.parse_args(None if argv is None else list(argv))
    except SystemExit as exc:  # argparse: --help/--version (0) or a usage error (2)
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return args.func(args)
    except _UsageError as exc:
        _error(str(exc))
        return EXIT_USAGE
    except OSError as exc:  # any other file-system error: one line, no traceback
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        _error(f"file system error{where}: {exc.strerror or exc}")
        return EXIT_USAGE
    except RobustYawError as exc:
        _error(str(exc))
        return EXIT_FAILURE
    except KeyboardInterrupt:
        _error("interrupted")
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

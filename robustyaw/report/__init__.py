"""The robustness report: one data dictionary rendered to HTML, PDF and JSON.

:func:`build_report` runs every analysis for a scenario and returns a :class:`Report`
(data + rendered figures); :meth:`Report.write` writes ``report.html``, ``report.pdf``
and ``results.json`` together, only after everything was computed and rendered, so a
failed run leaves no partial report behind.

Examples
--------
>>> from robustyaw.report import Evidence
>>> Evidence.CERTIFIED.value, Evidence.SAMPLED.value
('certified', 'sampled evidence')
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robustyaw.report.data import Evidence, Section, Table, Unavailable, dumps, jsonable
from robustyaw.report.figures import FigureAsset
from robustyaw.report.manifest import RunClock, build_manifest
from robustyaw.report.robustness import (
    REGION_REQUIRED,
    certificates_section,
    design_section,
    region_figure,
    region_section,
    time_varying_section,
)
from robustyaw.report.sections import (
    PAPER_GAINS,
    Context,
    actuator_section,
    run_section,
    scenario_section,
    stability_areas_section,
)
from robustyaw.report.summary import key_findings
from robustyaw.report.timedomain import monte_carlo_section, simulation_section, witness_section

__all__ = ["Report", "build_report", "Evidence", "Section", "Table", "FigureAsset",
           "OUTPUT_FILES", "REPORT_TITLE"]

#: Files written by :meth:`Report.write`.
OUTPUT_FILES = ("report.html", "report.pdf", "results.json")
REPORT_TITLE = "robustyaw robustness report"

# (key, title, function, keys its results always carry), in reading order
_PLAN: tuple[tuple[str, str, Callable[[Context], Section], dict[str, Any] | None], ...] = (
    ("scenario", "Scenario and assumptions", scenario_section, None),
    ("actuator", "Steering-machine models", actuator_section, None),
    ("stability_areas", "Stability areas of single members (paper Figs. 12-14)",
     stability_areas_section, None),
    ("region", "Robust gain region", region_section, REGION_REQUIRED),
    ("design", "Recommended gains", design_section, None),
    ("certificates", "Certificates for the gain pairs", certificates_section, None),
    ("time_varying", "Time-varying guarantee", time_varying_section, None),
    ("simulation", "Time-varying simulation", simulation_section, None),
    ("monte_carlo", "Monte Carlo over the actuator box", monte_carlo_section,
     {"delta_abs_max": None}),
    ("witness", "Witness: a destabilising member outside the region", witness_section, None),
)
# computation phases: sections in one phase only depend on earlier phases
_PHASES = (("scenario", "actuator", "stability_areas", "region"), ("design",),
           ("certificates", "time_varying", "simulation", "monte_carlo", "witness"))


@dataclass(frozen=True)
class Report:
    """A computed report: the JSON-ready data and the rendered figures.

    Attributes
    ----------
    data : dict
        Results by section key (``results.json``), with ``sections`` (display content
        in reading order), ``figures`` (descriptions) and ``manifest``.
    figures : tuple of FigureAsset
        Rendered figures, in reading order.
    """

    data: dict[str, Any]
    figures: tuple[FigureAsset, ...]

    def to_json(self) -> str:
        """``results.json`` text (strict JSON)."""
        return dumps(self.data)

    def to_html(self) -> str:
        """The self-contained HTML document."""
        from robustyaw.report.html import render_html

        return render_html(self.data, self.figures)

    def to_pdf(self) -> bytes:
        """The PDF document."""
        from robustyaw.report.pdf import render_pdf

        return render_pdf(self.data, self.figures)

    def summary(self) -> str:
        """A few lines for the terminal."""
        reg = self.data.get("region", {})
        lines = [f"{REPORT_TITLE}: scenario {self.data['scenario'].get('name')!r}"]
        if reg.get("available", True) and reg["certified"]["area"] is not None:
            lines.append(f"  certified region area {reg['certified']['area']:.4g} "
                         f"(sampled region area {reg['sampled']['area']:.4g})")
        if self.data.get("recommended_gains"):
            g = self.data["recommended_gains"]
            lines.append(f"  recommended gains Kp = {g['kp']:.4g}, Kd = {g['kd']:.4g}")
        for s in self.data["sections"]:
            if not s["available"]:
                lines.append(f"  {s['title']}: not available: {s['reason']}")
        return "\n".join(lines)

    def write(self, out_dir: str | os.PathLike) -> dict[str, Path]:
        """Render all three documents, then write them into ``out_dir`` together.

        Everything is rendered in memory and written to a temporary directory beside
        ``out_dir`` first, then moved into place, so an error leaves no partial report.
        """
        out = Path(out_dir)
        payload = {"report.html": self.to_html().encode("utf-8"), "report.pdf": self.to_pdf(),
                   "results.json": self.to_json().encode("utf-8")}
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
        try:
            for name, blob in payload.items():
                (tmp / name).write_bytes(blob)
            out.mkdir(parents=True, exist_ok=True)
            paths = {}
            for name in OUTPUT_FILES:
                os.replace(tmp / name, out / name)
                paths[name] = out / name
            return paths
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def _tqdm_progress(quiet: bool):
    from tqdm.auto import tqdm

    def factory(desc: str) -> Callable[[float], None]:
        if quiet:
            return lambda fraction: None
        bar = tqdm(total=100, desc=desc, file=sys.stderr, leave=False, unit="%")

        def update(fraction: float) -> None:
            n = min(100, max(0, round(100 * float(fraction))))
            if n > bar.n:
                bar.update(n - bar.n)
            if n >= 100:
                bar.close()

        return update

    return factory


def build_report(scenario: Any = None, *, fast: bool = False, jobs: int = 1,
                 quiet: bool = True, seed: int = 0, strict: bool = False,
                 skip: tuple[str, ...] = ()) -> Report:
    """Run every analysis for ``scenario`` and assemble the report.

    Parameters
    ----------
    scenario : Scenario, optional
        Default :meth:`robustyaw.model.scenario.Scenario.paper`.
    fast : bool
        Coarse resolutions and few Monte Carlo runs (for smoke tests); recorded in the
        manifest and stated in the report.
    jobs : int
        Number of sections computed concurrently (threads), >= 1.
    quiet : bool
        No progress bars (they go to stderr otherwise).
    seed : int
        Seed of every random draw (Monte Carlo); recorded in the manifest.
    strict : bool
        Re-raise a failing analysis instead of marking its section "not available"
        (missing modules are still reported as not available).
    skip : tuple of str
        Section keys not to compute (their sections say so).

    Raises
    ------
    ValueError
        For ``jobs < 1`` or an unknown key in ``skip``.
    """
    if scenario is None:
        from robustyaw.model.scenario import Scenario

        scenario = Scenario.paper()
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"`jobs` must be an integer >= 1, got {jobs!r}")
    keys = [p[0] for p in _PLAN]
    bad = sorted(set(skip) - set(keys))
    if bad:
        raise ValueError(f"`skip` has unknown section key(s) {bad}; allowed: {keys}")
    clock = RunClock()
    ctx = Context(scenario=scenario, fast=fast, seed=int(seed), progress=_tqdm_progress(quiet),
                  strict=strict)
    plan = {p[0]: p for p in _PLAN}
    done: dict[str, Section] = {}

    def run(key: str) -> Section:
        _, title, fn, required = plan[key]
        if key in skip:
            def fn(ctx, key=key, title=title):  # noqa: ARG001
                raise Unavailable(f"section skipped on request (skip={key!r})")
        with clock.step(key):
            return run_section(fn, ctx, key, title, required)

    overall = None if quiet else _overall_bar(len(_PLAN))
    for phase in _PHASES:
        if jobs > 1 and len(phase) > 1:
            with ThreadPoolExecutor(max_workers=jobs) as pool:
                for key, sec in zip(phase, pool.map(run, phase), strict=True):
                    done[key] = sec
                    overall and overall.update(1)
        else:
            for key in phase:
                done[key] = run(key)
                overall and overall.update(1)
    if overall is not None:
        overall.close()
    region_figure(ctx, done["region"])
    sections = [done[k] for k in keys]
    return _assemble(sections, ctx, clock, fast=fast, jobs=jobs)


def _overall_bar(total: int):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="robustyaw report", file=sys.stderr, unit="section")


def _assemble(sections: list[Section], ctx: Context, clock: RunClock, *, fast: bool,
              jobs: int) -> Report:
    data: dict[str, Any] = {"title": REPORT_TITLE}
    for sec in sections:
        data[sec.key] = sec.results
    rec = ctx.store.get("recommended")
    data["recommended_gains"] = None if rec is None else {"kp": rec[0], "kd": rec[1]}
    data["paper_gains"] = {"kp": PAPER_GAINS[0], "kd": PAPER_GAINS[1],
                           "source": "paper, section 6 (chosen at t = 0.6 s)"}
    issues = [f"{s.key}: {s.reason}" for s in sections if not s.available]
    figures = tuple(f for s in sections for f in s.figures)
    keys = [f.key for f in figures]
    if len(set(keys)) != len(keys):  # the renderers place figures by key
        raise RuntimeError(f"duplicate figure keys in the report: {sorted(keys)}")
    scenario = ctx.scenario
    data["manifest"] = build_manifest(
        scenario=scenario.to_dict(), scenario_digest=scenario.digest(),
        tolerances=ctx.tolerances, seeds=ctx.seeds, clock=clock,
        settings={"fast": fast, "jobs": jobs, "seed": ctx.seed}, issues=issues)
    data["key_findings"] = key_findings(jsonable(data))
    data["sections"] = [s.display() for s in sections]
    data["figures"] = [f.to_dict() for f in figures]
    return Report(data=jsonable(data), figures=figures)

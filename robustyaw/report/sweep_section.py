"""The report's design-study section: a finished sweep (``robustyaw sweep``), rendered.

The sweep was computed by :mod:`robustyaw.sweep`; here its stored result (loaded with
:func:`robustyaw.sweep.results.load_sweep`) is only drawn and summarised. The command
line refuses a sweep of another scenario (digest check); an unfinished sweep is
labelled PARTIAL and never certified.
"""

from __future__ import annotations

from typing import Any

from robustyaw.report.data import Evidence, Section
from robustyaw.report.figures import new_figure, render

__all__ = ["sweep_section"]

_EVIDENCE = {"ToleranceMap": Evidence.CERTIFIED, "ScenarioSweep": Evidence.CERTIFIED,
             "MonteCarloSweep": Evidence.SAMPLED}
_TITLES = {"ToleranceMap": "Design study: actuator tolerance map",
           "ScenarioSweep": "Design study: regions across scenarios",
           "MonteCarloSweep": "Design study: Monte Carlo over the box"}


def sweep_section(sweep: Any, recommended: tuple[float, float] | None = None) -> Section:
    """A section with the sweep's summary lines and its figure."""
    kind = type(sweep).__name__
    complete = bool(sweep.complete)
    # a partial sweep is never presented as certified: the study's claim covers every
    # task, and the missing ones were not computed
    ev = _EVIDENCE.get(kind, Evidence.SAMPLED) if complete else Evidence.NOT_CERTIFIED
    title = _TITLES.get(kind, "Design study")
    if not complete:
        title += f" (PARTIAL: {sweep.n_finished} of {sweep.n_tasks} tasks)"
    sec = Section("sweep", title, ev)
    sec.paragraphs = [line.strip() for line in sweep.summary().splitlines() if line.strip()]
    if not complete:
        sec.paragraphs.insert(0, (
            f"This sweep is unfinished: {sweep.n_finished} of {sweep.n_tasks} tasks are "
            "stored. Only the finished tasks are shown; the study as a whole is not "
            "certified (resume it with `robustyaw sweep STUDY.toml --resume`)."))
    if kind == "ToleranceMap":
        sec.paragraphs.append(
            "Each cell's value is the largest scaling s of the actuator box about its "
            "centre for which the whole cell is certified (a proof at that s; the failing "
            "value above it is no proof of instability).")
    fig, ax = new_figure()
    if kind == "MonteCarloSweep":
        sweep.plot(ax)
    else:
        marks = None if recommended is None else [("recommended", *recommended)]
        sweep.plot(ax, marks=marks)
    sec.figures.append(render(fig, key="sweep", title=sec.title,
                              caption="From the sweep folder given with --sweep.",
                              evidence=ev.label))
    return sec

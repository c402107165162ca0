"""The robustness report: the study's results rendered to HTML, PDF and JSON.

:func:`render_report` turns a :class:`~robustyaw.study.StudyResults` into a
:class:`Report` (``results.json`` data, display sections and rendered figures) without
computing any analysis; :func:`build_report` runs the study first. :meth:`Report.write`
writes ``report.html``, ``report.pdf`` and ``results.json`` together, through a
temporary directory renamed into place, so a failure leaves no partial report.

Examples
--------
>>> from robustyaw.report import Evidence
>>> Evidence.CERTIFIED.value, Evidence.SAMPLED.value
('certified', 'sampled evidence')
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robustyaw.report.answer import answer
from robustyaw.report.data import Evidence, Section, Table, dumps
from robustyaw.report.figures import FigureAsset, render
from robustyaw.report.manifest import build_manifest
from robustyaw.report.reproduction import reproduction_section
from robustyaw.report.sections import (
    certificates_section,
    design_section,
    region_section,
    scenario_section,
    time_varying_section,
)
from robustyaw.report.sweep_section import sweep_section
from robustyaw.report.timedomain import monte_carlo_section, simulation_section, witness_section
from robustyaw.study import NOTHING_CERTIFIED, StudyResults, run_study

__all__ = ["Report", "build_report", "render_report", "results_schema", "Evidence", "Section",
           "Table", "FigureAsset", "OUTPUT_FILES", "REPORT_TITLE"]

#: Files written by :meth:`Report.write`.
OUTPUT_FILES = ("report.html", "report.pdf", "results.json")
REPORT_TITLE = "robustyaw robustness report"


@dataclass(frozen=True)
class Report:
    """A rendered report.

    Attributes
    ----------
    data : dict
        ``results.json`` (schema ``robustyaw/report/schema/results.schema.json``).
    display : dict
        What the documents show: ``answer`` (first screen), ``sections`` in reading
        order, ``region_figure`` (key of the first-screen figure).
    figures : tuple of FigureAsset
        Rendered figures, in reading order.
    """

    data: dict[str, Any]
    display: dict[str, Any]
    figures: tuple[FigureAsset, ...]

    def to_json(self) -> str:
        """``results.json`` text (strict JSON)."""
        return dumps(self.data)

    def to_html(self) -> str:
        """The self-contained HTML document."""
        from robustyaw.report.html import render_html

        return render_html(self.data, self.display, self.figures)

    def to_pdf(self) -> bytes:
        """The PDF document."""
        from robustyaw.report.pdf import render_pdf

        return render_pdf(self.data, self.display, self.figures)

    def summary(self) -> str:
        """A few lines for the terminal."""
        lines = [f"{REPORT_TITLE}: scenario {self.data['scenario']['name']!r}"]
        for block in ("ranges", "recommended"):
            for row in self.display["answer"][block]:
                tag = f"  [{row['tag']}]" if row["evidence"] else ""
                lines.append(f"  {row['item']}: {row['value']}{tag}")
        for s in self.display["sections"]:
            if not s["available"]:
                lines.append(f"  {s['title']}: not available: {s['reason']}")
        return "\n".join(lines)

    def write(self, out_dir: str | os.PathLike) -> dict[str, Path]:
        """Render the three documents, then move them into ``out_dir`` together.

        Everything is rendered in memory and written to a temporary directory beside
        ``out_dir`` first, then renamed into place, so an error leaves no partial report.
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


def results_schema() -> dict[str, Any]:
    """The JSON Schema of ``results.json`` shipped with the package.

    Examples
    --------
    >>> results_schema()["properties"]["schema_version"]["const"]
    '1.2'
    """
    import json
    from importlib import resources

    text = resources.files("robustyaw.report").joinpath("schema/results.schema.json")
    return json.loads(text.read_text(encoding="utf-8"))


def _first_screen_figure(d: dict[str, Any]) -> FigureAsset | None:
    from robustyaw.report.figures_answer import first_screen_figure
    from robustyaw.report.first_screen import outcome_kind

    reg = d["region"]
    if not reg.get("available"):
        return None
    sc = d["scenario"]
    window = (tuple(sc["kp_range"]), tuple(sc["kd_range"]))
    kind = outcome_kind(reg, window)
    witness = d.get("witness") or {}
    if kind == "none" and not witness.get("available") and not reg["sampled"].get("area_s"):
        return None  # nothing to draw: the first screen says so in words
    gains = {p["label"]: (p["kp"], p["kd_s"]) for p in d["gain_pairs"]}
    rec = next((p for p in d["gain_pairs"] if p["label"] == "recommended"), {})
    tvr = d.get("time_varying_region")
    # the time-varying cells are drawn only when they are about the region's loop (not
    # with a loop delay: they are certified for the loop without it)
    tvr = tvr if tvr and tvr.get("kind") == "certified cells" and not tvr.get(
        "loop_delay_note") else None
    fig = first_screen_figure(kind, reg, window, gains, tvr, rec.get("fragility_radius"),
                              witness)
    parts = []
    if kind == "none":
        parts.append("nothing is certified in the gain window")
        if reg["sampled"].get("area_s"):
            parts.append("sampled region (dashed outline: evidence, not a proof)")
        if witness.get("available"):
            parts.append("the witness: a gain pair with an unstable member (a counter-example "
                         "checked by its roots)")
        return render(fig, key="region", title="Robust gain region: nothing certified",
                      caption="; ".join(parts) + ".", evidence=Evidence.NOT_CERTIFIED.label)
    delay = reg.get("loop_delay_s")
    parts = ["certified region (filled: a proof for the whole box and burn window"
             + (f", every loop delay in [{delay[0]:g}, {delay[1]:g}] s)" if delay else ")"),
             "sampled region (dashed outline: evidence, not a proof)"]
    if tvr and tvr.get("n_cells"):
        parts.append("time-varying region, certified (purple cells: union of cells proven by "
                     f"one LMI each, {tvr['n_cells']} cells, {tvr['area_s']:.3g} s; it covers "
                     "only part of the true time-varying region)")
    if kind == "sliver":
        tail = (" Upper panel: zoomed to the certified region, which is too thin to see at the "
                "scale of the gain window; lower panel: the whole window with that area "
                "outlined.")
    else:
        tail = (" Lower panel: zoom on the recommended gains; the dotted circle's radius is "
                "their distance to the certified boundary." if rec.get("fragility_radius")
                else " Lower panel: the certified region.")
    return render(fig, key="region", title="Robust gain region",
                  caption="; ".join(parts) + "." + tail,
                  evidence=f"{Evidence.CERTIFIED.label} / {Evidence.SAMPLED.label}")


def _jsonable(x: Any) -> Any:
    import json

    return json.loads(json.dumps(x, default=lambda o: o.tolist() if hasattr(o, "tolist")
                                 else str(o), allow_nan=True))


def render_report(study: StudyResults, *, full: bool = False,
                  command: list[str] | None = None, sweep: Any = None) -> Report:
    """Render ``study`` into a :class:`Report` (no analysis is run here).

    Parameters
    ----------
    study : StudyResults
    full : bool
        Put the bulky data (polygons of single members, sub-box certificates...) into
        ``results.json`` as well.
    command : list of str, optional
        The command line, recorded in the manifest.
    sweep : optional
        A finished design study (:func:`robustyaw.sweep.results.load_sweep`), shown in
        its own section and stored under ``sweep`` in results.json.
    """
    d = study.to_dict(full=full)
    d["sweep"] = None if sweep is None else _jsonable(sweep.to_dict())
    d["title"] = REPORT_TITLE
    d["manifest"] = {**build_manifest(study, command=command), **(d.get("manifest") or {})}
    sections = [
        scenario_section(d),
        region_section(d),
        design_section(d, study),
        certificates_section(d),
        time_varying_section(d),
        monte_carlo_section(d, study),
        simulation_section(d, study),
        witness_section(d, study),
    ]
    if sweep is not None:
        rec = getattr(study, "recommended", None)
        sections.append(sweep_section(sweep, tuple(rec) if rec is not None else None))
    rep = reproduction_section(d, study)
    if rep is not None:
        sections.append(rep)
    if not (d["region"].get("certified") or {}).get("area_s") and d["region"].get("available"):
        for s in sections:  # nothing certified: the pair analyses have nothing to analyse
            if not s.available and s.reason and NOTHING_CERTIFIED in s.reason:
                s.mark_not_applicable("no gain pair to analyse: nothing is certified for this "
                                      "box and gain window (see the first screen)")
    first = _first_screen_figure(d)
    figures = ([first] if first else []) + [f for s in sections for f in s.figures]
    keys = [f.key for f in figures]
    if len(set(keys)) != len(keys):  # the renderers place figures by key
        raise RuntimeError(f"duplicate figure keys in the report: {sorted(keys)}")
    display = {"answer": answer(d), "sections": [s.display() for s in sections],
               "region_figure": None if first is None else first.key,
               "figures": [f.to_dict() for f in figures]}
    return Report(data=d, display=display, figures=tuple(figures))


def build_report(scenario: Any = None, *, fast: bool = False, jobs: int = 1, seed: int = 0,
                 strict: bool = False, skip: tuple[str, ...] = (), full: bool = False,
                 progress: Any = None) -> Report:
    """Run the study for ``scenario`` (:func:`robustyaw.study.run_study`) and render it."""
    study = run_study(scenario, jobs=jobs, fast=fast, seed=seed, strict=strict, skip=skip,
                      progress=progress)
    return render_report(study, full=full)

"""Self-contained HTML report: a jinja2 template with autoescape, figures as data URIs.

Every string that reaches the page (scenario name, table cells, reasons) goes through
jinja2's autoescape, so user text cannot inject markup.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import jinja2

from robustyaw.report.data import fmt
from robustyaw.report.figures import FigureAsset

__all__ = ["render_html", "manifest_tables"]

_TEMPLATES = Path(__file__).with_name("templates")


def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(_TEMPLATES)),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=False,
        lstrip_blocks=False,
    )


def manifest_tables(manifest: dict[str, Any]) -> list[dict[str, Any]]:
    """The manifest as display tables (shared by the HTML and PDF renderers).

    Examples
    --------
    >>> t = manifest_tables({"versions": {"numpy": "2.0"}, "seeds": {"mc": 0}})
    >>> [x["caption"] for x in t]
    ['Run', 'Package versions', 'Seeds', 'Settings, resolutions and budgets', 'Step times']
    """
    run_keys = ("scenario_name", "scenario_digest", "finished_utc", "run_time_s",
                "cpu_time_s", "python", "platform", "command", "unavailable_sections")
    run_rows = []
    for k in run_keys:
        if k not in manifest:
            continue
        v = manifest[k]
        if isinstance(v, list):
            v = "; ".join(str(x) for x in v) if v else "none"
        run_rows.append([k.replace("_", " "), fmt(v)])

    def kv(name: str, unit_fmt=str) -> list[list[str]]:
        return [[str(k), "not installed" if v is None else unit_fmt(v)]
                for k, v in (manifest.get(name) or {}).items()]

    def flat(d: dict, prefix: str = "") -> list[list[str]]:
        rows = []
        for k, v in d.items():
            if isinstance(v, dict):
                rows += flat(v, f"{prefix}{k}.")
            else:
                rows.append([f"{prefix}{k}", fmt(v)])
        return rows

    return [
        {"caption": "Run", "columns": ["item", "value"], "rows": run_rows},
        {"caption": "Package versions", "columns": ["distribution", "version"],
         "rows": kv("versions")},
        {"caption": "Seeds", "columns": ["used by", "seed"], "rows": kv("seeds")},
        {"caption": "Settings, resolutions and budgets", "columns": ["setting", "value"],
         "rows": flat(manifest.get("settings") or {})},
        {"caption": "Step times", "columns": ["step", "wall (s)", "CPU (s)"],
         "rows": [[k, fmt(v), fmt((manifest.get("step_cpu_times_s") or {}).get(k))]
                  for k, v in (manifest.get("step_times_s") or {}).items()]},
    ]


def render_html(data: dict[str, Any], display: dict[str, Any],
                figures: tuple[FigureAsset, ...]) -> str:
    """Render the report to one self-contained HTML document.

    Parameters
    ----------
    data : dict
        ``results.json`` data (``Report.data``).
    display : dict
        Display content (``Report.display``).
    figures : tuple of FigureAsset
        The rendered figures referred to by ``display``.
    """
    figs = {}
    for i, f in enumerate(figures, start=1):
        w, h = f.size_px()
        aw = min(w, ANSWER_FIGURE_PX)
        figs[f.key] = {"uri": f.data_uri(), "title": f.title, "caption": f.caption,
                       "evidence": f.evidence, "number": i, "width": min(w, 1040),
                       "answer_width": aw, "answer_height": round(h * aw / w),
                       "evidence_class": _evidence_class(f.evidence)}
    template = _environment().get_template("report.html.j2")
    return template.render(data=data, display=display, figures=figs,
                           manifest_tables=manifest_tables(data["manifest"]))


#: Width (CSS px) of the first-screen region figure.
ANSWER_FIGURE_PX = 660


def _evidence_class(label: str) -> str:
    head = label.split(" - ")[0].split(" / ")[0].split(" (")[0].strip().lower()
    return head.replace(" ", "-")

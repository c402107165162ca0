"""PDF report built with reportlab from the same data and figures as the HTML report.

Text is real text (selectable, extractable with pypdf); every string is XML-escaped
before it reaches reportlab's paragraph markup.
"""

from __future__ import annotations

import io
from typing import Any
from xml.sax.saxutils import escape

from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle, getSampleStyleSheet
from reportlab.lib.units import cm
from reportlab.platypus import (
    Image,
    KeepTogether,
    Paragraph,
    SimpleDocTemplate,
    Spacer,
    Table,
    TableStyle,
)

from robustyaw.report.figures import FigureAsset
from robustyaw.report.html import manifest_tables

__all__ = ["render_pdf"]

_EVIDENCE_COLOURS = {
    "certified": "#11551f",
    "not certified": "#7a3b00",
    "sampled evidence": "#6b4a00",
    "simulation": "#173f7a",
    "single member": "#4c2a6b",
    "model check": "#333333",
    "not available": "#7a1712",
}


def _styles() -> dict[str, ParagraphStyle]:
    base = getSampleStyleSheet()
    return {
        "title": ParagraphStyle("t", parent=base["Title"], fontSize=20, leading=24),
        "h2": ParagraphStyle("h2", parent=base["Heading2"], fontSize=14, leading=17,
                             spaceBefore=14, spaceAfter=4),
        "body": ParagraphStyle("b", parent=base["BodyText"], fontSize=9.5, leading=12.5),
        "small": ParagraphStyle("s", parent=base["BodyText"], fontSize=8, leading=10),
        "cell": ParagraphStyle("c", parent=base["BodyText"], fontSize=7.5, leading=9),
        "head": ParagraphStyle("h", parent=base["BodyText"], fontSize=7.5, leading=9,
                               fontName="Helvetica-Bold"),
        "badge": ParagraphStyle("e", parent=base["BodyText"], fontSize=8.5, leading=11,
                                fontName="Helvetica-Bold"),
        "warn": ParagraphStyle("w", parent=base["BodyText"], fontSize=9.5, leading=12.5,
                               textColor=colors.HexColor("#7a1712"), backColor="#fff5f4",
                               borderPadding=4),
    }


def _p(text: Any, style: ParagraphStyle) -> Paragraph:
    return Paragraph(escape(str(text)), style)


def _badge(evidence: str, label: str, st) -> Paragraph:
    colour = _EVIDENCE_COLOURS.get(evidence, "#333333")
    return Paragraph(f'<font color="{colour}">[{escape(label)}]</font>', st["badge"])


def _table(caption: str, columns, rows, width: float, st, evidence=None, label=None):
    data = [[_p(c, st["head"]) for c in columns]]
    data += [[_p(c, st["cell"]) for c in row] for row in rows]
    tbl = Table(data, colWidths=_column_widths(columns, rows, width), repeatRows=1,
                hAlign="LEFT")
    tbl.setStyle(TableStyle([
        ("GRID", (0, 0), (-1, -1), 0.4, colors.HexColor("#b8bec5")),
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#eef0f2")),
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("LEFTPADDING", (0, 0), (-1, -1), 3),
        ("RIGHTPADDING", (0, 0), (-1, -1), 3),
    ]))
    head = [_p(caption, st["badge"])]
    if evidence:
        head.append(_badge(evidence, label, st))
    return [*head, tbl, Spacer(1, 6)]


def _column_widths(columns, rows, width: float) -> list[float]:
    """Widths proportional to each column's typical text length (clamped), summing to width."""
    weights = []
    for j, c in enumerate(columns):
        cells = [str(c)] + [str(r[j]) for r in rows]
        longest_word = max(len(w) for cell in cells for w in (cell.split() or [""]))
        typical = max(len(cell) for cell in cells)
        weights.append(min(max(typical, longest_word + 1, 6), 40) ** 0.75)
    total = sum(weights)
    return [width * w / total for w in weights]


def _image(fig: FigureAsset, width: float) -> Image:
    w, h = fig.size_px()
    scale = min(width / w, 11.5 * cm / h)
    return Image(io.BytesIO(fig.png), width=w * scale, height=h * scale)


def render_pdf(data: dict[str, Any], figures: tuple[FigureAsset, ...]) -> bytes:
    """Render the report data to PDF bytes (A4, numbered sections, figures and tables).

    Parameters
    ----------
    data : dict
        The report data (``Report.data``).
    figures : tuple of FigureAsset
        The figures referred to by the sections.
    """
    st = _styles()
    buf = io.BytesIO()
    doc = SimpleDocTemplate(buf, pagesize=A4, leftMargin=1.6 * cm, rightMargin=1.6 * cm,
                            topMargin=1.5 * cm, bottomMargin=1.5 * cm,
                            title=str(data["title"]), author="robustyaw",
                            subject=str(data["scenario"].get("name")))
    width = doc.width
    man = data["manifest"]
    figs = {f.key: (i, f) for i, f in enumerate(figures, start=1)}
    story: list[Any] = [
        _p(data["title"], st["title"]),
        _p(f"Scenario: {data['scenario'].get('name')} - digest {man['scenario_digest'][:16]} - "
           f"generated {man['finished_utc']} in {man['run_time_s']:.1f} s", st["body"]),
        Spacer(1, 6),
        _p("Labels: CERTIFIED = a proof for the whole uncertainty box; NOT CERTIFIED = the "
           "sufficient tests ran but proved nothing (no claim either way); SAMPLED EVIDENCE = "
           "finitely many samples, never a proof; SIMULATION, SINGLE MEMBER and MODEL CHECK "
           "= statements about the listed cases only.", st["small"]),
    ]
    if man.get("settings", {}).get("fast"):
        story.append(_p("Fast mode: coarse resolutions and few Monte Carlo runs (a smoke "
                        "test). Do not quote these numbers.", st["warn"]))
    k = data["key_findings"]
    story += [Spacer(1, 6), *_table(k["caption"], k["columns"], k["rows"], width, st)]
    for n, s in enumerate(data["sections"], start=1):
        story += [_p(f"{n}. {s['title']}", st["h2"]),
                  _badge(s["evidence"], s["evidence_label"], st)]
        if not s["available"]:
            story.append(_p(f"Not available: {s['reason']}", st["warn"]))
        story += [_p(p, st["body"]) for p in s["paragraphs"]]
        story.append(Spacer(1, 4))
        for t in s["tables"]:
            story += _table(t["caption"], t["columns"], t["rows"], width, st,
                            t.get("evidence"), t.get("evidence_label"))
        for key in s["figures"]:
            i, f = figs[key]
            story.append(KeepTogether([
                _image(f, width),
                _p(f"Figure {i}. {f.title}. {f.caption} [{f.evidence}]", st["small"]),
                Spacer(1, 8)]))
    story.append(_p(f"{len(data['sections']) + 1}. Reproducibility manifest", st["h2"]))
    for t in manifest_tables(man):
        story += _table(t["caption"], t["columns"], t["rows"], width, st)
    doc.build(story, onFirstPage=_footer, onLaterPages=_footer)
    return buf.getvalue()


def _footer(canvas, doc) -> None:
    canvas.saveState()
    canvas.setFont("Helvetica", 7.5)
    canvas.drawRightString(A4[0] - 1.6 * cm, 0.9 * cm, f"robustyaw report - page {doc.page}")
    canvas.restoreState()

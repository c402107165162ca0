"""PDF report built with reportlab from the same data and figures as the HTML report.

Page 1 holds the answer (region figure, recommended gains, certified ranges, legend),
then a contents page; every section heading is a PDF bookmark and is kept with what
follows it. Text is real text (extractable); every string is XML-escaped before it
reaches reportlab's paragraph markup.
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
    BaseDocTemplate,
    Flowable,
    Frame,
    Image,
    KeepTogether,
    PageBreak,
    PageTemplate,
    Paragraph,
    Spacer,
    Table,
    TableStyle,
)
from reportlab.platypus.tableofcontents import TableOfContents

from robustyaw.report.figures import PDF_BOX_IN, FigureAsset
from robustyaw.report.html import manifest_tables

__all__ = ["render_pdf"]

_EVIDENCE_COLOURS = {
    "certified": "#11551f",
    "not certified": "#7a3b00",
    "sampled evidence": "#6b4a00",
    "simulation": "#173f7a",
    "single member": "#4c2a6b",
    "counter-example": "#4c2a6b",
    "model check": "#333333",
    "input": "#333333",
    "not available": "#7a1712",
    "not applicable": "#333333",
}
_MARGIN = 1.6 * cm
#: Tables with at most this many rows are never split across pages.
_KEEP_ROWS = 24


def _styles() -> dict[str, ParagraphStyle]:
    base = getSampleStyleSheet()
    return {
        "title": ParagraphStyle("title", parent=base["Title"], fontSize=18, leading=22,
                                spaceAfter=2),
        "h1": ParagraphStyle("h1", parent=base["Heading2"], fontSize=14, leading=17,
                             spaceBefore=12, spaceAfter=4, keepWithNext=1),
        "h2": ParagraphStyle("h2", parent=base["Heading3"], fontSize=11.5, leading=14,
                             spaceBefore=6, spaceAfter=3, keepWithNext=1),
        "body": ParagraphStyle("b", parent=base["BodyText"], fontSize=9.5, leading=12.5),
        "small": ParagraphStyle("s", parent=base["BodyText"], fontSize=8, leading=10),
        "cell": ParagraphStyle("c", parent=base["BodyText"], fontSize=8, leading=9.5),
        "value": ParagraphStyle("v", parent=base["BodyText"], fontSize=8.5, leading=10.5,
                                fontName="Helvetica-Bold"),
        "head": ParagraphStyle("h", parent=base["BodyText"], fontSize=8, leading=9.5,
                               fontName="Helvetica-Bold"),
        "caption": ParagraphStyle("cap", parent=base["BodyText"], fontSize=8.5, leading=11,
                                  fontName="Helvetica-Bold", keepWithNext=1),
        "badge": ParagraphStyle("e", parent=base["BodyText"], fontSize=8.5, leading=11,
                                fontName="Helvetica-Bold", keepWithNext=1),
        "warn": ParagraphStyle("w", parent=base["BodyText"], fontSize=9.5, leading=12.5,
                               textColor=colors.HexColor("#7a1712"), backColor="#fff5f4",
                               borderPadding=4),
        "toc1": ParagraphStyle("toc1", parent=base["BodyText"], fontSize=10.5, leading=15),
    }


class _Doc(BaseDocTemplate):
    """A4 document whose headings become bookmarks and contents entries."""

    def __init__(self, buf, **kw):
        super().__init__(buf, pagesize=A4, leftMargin=_MARGIN, rightMargin=_MARGIN,
                         topMargin=1.4 * cm, bottomMargin=1.5 * cm, **kw)
        frame = Frame(self.leftMargin, self.bottomMargin, self.width, self.height, id="f")
        self.addPageTemplates([PageTemplate(id="page", frames=[frame], onPage=_footer)])
        self._heading = 0

    def beforeDocument(self) -> None:  # noqa: N802 - reportlab hook name (once per pass)
        self._heading = 0

    def afterFlowable(self, flowable) -> None:  # noqa: N802 - reportlab hook name
        levels = {"title": 0, "h1": 0, "h2": 1}
        if isinstance(flowable, Paragraph) and flowable.style.name in levels:
            level = levels[flowable.style.name]
            text = flowable.getPlainText()
            key = f"h{self._heading}"
            self._heading += 1
            self.canv.bookmarkPage(key)
            self.canv.addOutlineEntry(text, key, level=level, closed=level > 0)
            if flowable.style.name == "h1":
                self.notify("TOCEntry", (level, text, self.page, key))


def _p(text: Any, style: ParagraphStyle) -> Paragraph:
    return Paragraph(escape(str(text)), style)


def _tag(evidence: str, label: str, st, style: str = "badge") -> Paragraph:
    colour = _EVIDENCE_COLOURS.get(evidence, "#333333")
    return Paragraph(f'<font color="{colour}">[{escape(label)}]</font>', st[style])


def _grid(data, widths, repeat: int = 1) -> Table:
    tbl = Table(data, colWidths=widths, repeatRows=repeat, hAlign="LEFT")
    tbl.setStyle(TableStyle([
        ("GRID", (0, 0), (-1, -1), 0.4, colors.HexColor("#b8bec5")),
        ("BACKGROUND", (0, 0), (-1, repeat - 1), colors.HexColor("#eef0f2")),
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("LEFTPADDING", (0, 0), (-1, -1), 3),
        ("RIGHTPADDING", (0, 0), (-1, -1), 3),
    ]))
    return tbl


def _table(caption: str, columns, rows, width: float, st, evidence=None, label=None):
    data = [[_p(c, st["head"]) for c in columns]]
    data += [[_p(c, st["cell"]) for c in row] for row in rows]
    head = [_p(caption, st["caption"])]
    if evidence:
        head.append(_tag(evidence, label, st))
    tbl = _grid(data, _column_widths(columns, rows, width))
    if len(rows) <= _KEEP_ROWS:
        return [KeepTogether([*head, tbl]), Spacer(1, 6)]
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


class _VectorFigure(Flowable):
    """Space for a figure's vector PDF page; where it lands is recorded in ``placements``.

    reportlab lays the page out (and may draw it more than once: ``multiBuild`` runs
    passes until the contents settle); the last pass's position is the one kept, and
    :func:`_place_figures` draws the figure's own PDF page there afterwards.
    """

    def __init__(self, fig: FigureAsset, width: float, height: float, placements: dict):
        super().__init__()
        self.fig, self.width, self.height, self.placements = fig, width, height, placements

    def wrap(self, avail_width, avail_height):  # noqa: D102 - reportlab API
        return self.width, self.height

    def draw(self) -> None:  # noqa: D102 - reportlab API
        x, y = self.canv.absolutePosition(0, 0)
        self.placements[self.fig.key] = (self.canv.getPageNumber(), x, y, self.width,
                                         self.height, self.fig)


def _image(fig: FigureAsset, width: float, placements: dict,
           max_height: float = PDF_BOX_IN[1] * 72):
    w_in, h_in = fig.size_in()
    nat_w, nat_h = w_in * 72, h_in * 72  # natural size in points
    scale = min(1.0, width / nat_w, max_height / nat_h)
    if not fig.pdf:  # a figure without a vector drawing keeps its raster image
        return Image(io.BytesIO(fig.png), width=nat_w * scale, height=nat_h * scale)
    return _VectorFigure(fig, nat_w * scale, nat_h * scale, placements)


def _place_figures(pdf: bytes, placements: dict) -> bytes:
    """Draw each figure's vector PDF page into the space reserved for it (pypdf).

    The figure's page becomes a form XObject (its content stream and resources copied
    as they are, never parsed) drawn by ``q <scale and shift> cm /Name Do Q`` appended
    to the report page: the same drawing, without rewriting either content stream.
    """
    from pypdf import PdfReader, PdfWriter
    from pypdf.generic import (
        ArrayObject,
        DecodedStreamObject,
        DictionaryObject,
        FloatObject,
        NameObject,
    )

    if not placements:
        return pdf
    writer = PdfWriter(clone_from=PdfReader(io.BytesIO(pdf)))
    for n, (page_no, x, y, w, h, fig) in enumerate(placements.values()):
        src = PdfReader(io.BytesIO(fig.pdf)).pages[0]
        box = src.mediabox
        left, bottom = float(box.left), float(box.bottom)
        sx, sy = w / float(box.width), h / float(box.height)
        contents = src["/Contents"].get_object()
        if isinstance(contents, ArrayObject):  # several streams: one form of their data
            form = DecodedStreamObject()
            form.set_data(b"\n".join(c.get_object().get_data() for c in contents))
        else:
            form = contents.clone(writer, force_duplicate=True)
        form.update({
            NameObject("/Type"): NameObject("/XObject"),
            NameObject("/Subtype"): NameObject("/Form"),
            NameObject("/BBox"): ArrayObject(FloatObject(float(v)) for v in box),
            NameObject("/Resources"): src["/Resources"].get_object().clone(writer),
        })
        name = NameObject(f"/RyFigure{n}")
        page = writer.pages[page_no - 1]
        res = page["/Resources"].get_object()
        if "/XObject" not in res:
            res[NameObject("/XObject")] = DictionaryObject()
        res["/XObject"].get_object()[name] = writer._add_object(form)
        op = (f"q {sx:.6f} 0 0 {sy:.6f} {x - left * sx:.4f} {y - bottom * sy:.4f} cm "
              f"{name} Do Q").encode("ascii")
        _append_content(writer, page, op)
    out = io.BytesIO()
    writer.write(out)
    return out.getvalue()


def _append_content(writer, page, op: bytes) -> None:
    """Append ``op`` to ``page``'s contents, after restoring the page's graphics state."""
    from pypdf.generic import ArrayObject, DecodedStreamObject, NameObject

    def stream(data: bytes):
        s = DecodedStreamObject()
        s.set_data(data)
        return writer._add_object(s)

    old = page["/Contents"]
    parts = list(old.get_object()) if isinstance(old.get_object(), ArrayObject) else [old]
    page[NameObject("/Contents")] = ArrayObject([stream(b"q\n"), *parts,
                                                 stream(b"\nQ\n" + op + b"\n")])


def _rows_table(rows, width: float, st):
    data = [[_p(r["item"], st["cell"]), _p(r["value"], st["value"]),
             _tag(r["evidence"], r["tag"], st, "cell") if r["evidence"] else ""] for r in rows]
    return _grid(data, [0.3 * width, 0.56 * width, 0.14 * width], repeat=0)


def _answer(display: dict, figs: dict, width: float, st, placements: dict) -> list[Any]:
    a = display["answer"]
    o, card = a["outcome"], a["card"]
    colour = _EVIDENCE_COLOURS.get(o["evidence"], "#333333")
    out: list[Any] = [Paragraph(f'<font color="{colour}">[{escape(o["evidence"].upper())}]'
                                f'</font> {escape(o["headline"])}', st["h2"])]
    out += [_p(x, st["small"]) for x in o["details"]]
    if o["advice"]:
        out.append(_p("What would help:", st["small"]))
        out += [_p(f"- {x}", st["small"]) for x in o["advice"]]
    out.append(Spacer(1, 4))
    key = display.get("region_figure")
    if key:
        i, f = figs[key]
        out += [_image(f, width, placements, max_height=8.6 * cm),
                _p(f"Figure {i}. {f.title}. {f.caption}", st["small"]), Spacer(1, 4)]
    block = [_p(card["title"], st["h2"])]
    if card.get("why"):
        block.append(_p(card["why"], st["small"]))
    if card.get("objective"):
        block.append(_p(f"Design objective: {card['objective']}", st["small"]))
    if card["rows"]:
        block.append(_rows_table(card["rows"], width, st))
    out.append(KeepTogether(block))
    if card["requirements"]:
        out += _table("Requirements of the scenario, checked over the box",
                      ("requirement", "required", "achieved", "worst member", "status"),
                      [(r["name"], r["required"], r["achieved"], r["worst_member"],
                        r["status"].upper()) for r in card["requirements"]], width, st)
    out += [_p(n, st["small"]) for n in card["notes"]]
    out.append(KeepTogether([_p("Certified gain ranges", st["h2"]),
                             _rows_table(a["ranges"], width, st)]))
    legend = " &nbsp; ".join(
        f'<font color="{_EVIDENCE_COLOURS.get(x["evidence"], "#333")}"><b>{escape(x["tag"])}'
        f'</b></font> {escape(x["meaning"])}' for x in a["legend"])
    out += [Spacer(1, 4), Paragraph(legend, st["small"])]
    return out


def render_pdf(data: dict[str, Any], display: dict[str, Any],
               figures: tuple[FigureAsset, ...]) -> bytes:
    """Render the report to PDF bytes (A4, bookmarks, contents page, numbered sections).

    Parameters
    ----------
    data : dict
        ``results.json`` data (``Report.data``).
    display : dict
        Display content (``Report.display``).
    figures : tuple of FigureAsset
        The figures referred to by ``display``.
    """
    st = _styles()
    buf = io.BytesIO()
    doc = _Doc(buf, title=str(data["title"]), author="robustyaw",
               subject=str(data["scenario"].get("name")))
    width = doc.width
    man = data["manifest"]
    figs = {f.key: (i, f) for i, f in enumerate(figures, start=1)}
    story: list[Any] = [
        _p(data["title"], st["title"]),
        _p(f"Scenario: {data['scenario'].get('name')} - digest {man['scenario_digest'][:16]} - "
           f"generated {man['finished_utc']} in {man['run_time_s'] or 0:.0f} s", st["small"]),
    ]
    if man.get("settings", {}).get("fast"):
        story.append(_p("Fast mode: coarse resolutions and few Monte Carlo runs (a smoke "
                        "test). Do not quote these numbers.", st["warn"]))
    placements: dict = {}
    story += [Spacer(1, 4), *_answer(display, figs, width, st, placements), PageBreak()]
    toc = TableOfContents()
    toc.levelStyles = [st["toc1"]]
    story += [_p("Contents", st["title"]), toc, PageBreak()]
    for n, s in enumerate(display["sections"], start=1):
        head = [_p(f"{n}. {s['title']}", st["h1"]), _tag(s["evidence"], s["evidence_label"], st)]
        if s.get("not_applicable"):
            head.append(_p(f"Not applicable: {s['reason']}", st["small"]))
        elif not s["available"]:
            head.append(_p(f"Not available: {s['reason']}", st["warn"]))
        paras = [_p(p, st["body"]) for p in s["paragraphs"]]
        story.append(KeepTogether(head + paras[:1]))  # never a heading alone at a page end
        story += paras[1:]
        story.append(Spacer(1, 4))
        for t in s["tables"]:
            story += _table(t["caption"], t["columns"], t["rows"], width, st,
                            t.get("evidence"), t.get("evidence_label"))
        for key in s["figures"]:
            i, f = figs[key]
            story.append(KeepTogether([
                _image(f, width, placements),
                _p(f"Figure {i}. {f.title}. {f.caption} [{f.evidence}]", st["small"]),
                Spacer(1, 8)]))
    for i, t in enumerate(manifest_tables(man)):
        part = _table(t["caption"], t["columns"], t["rows"], width, st)
        if i == 0:
            heading = _p(f"{len(display['sections']) + 1}. Reproducibility manifest", st["h1"])
            part = [KeepTogether([heading, *part])]
        story += part
    doc.multiBuild(story)
    return _place_figures(buf.getvalue(), placements)


def _footer(canvas, doc) -> None:
    canvas.saveState()
    canvas.setFont("Helvetica", 7.5)
    canvas.drawRightString(A4[0] - _MARGIN, 0.9 * cm, f"robustyaw report - page {doc.page}")
    canvas.restoreState()

"""Display building blocks of the report: evidence labels, tables, sections, formatting.

The report renders the study's ``results.json`` data (:meth:`StudyResults.to_dict`);
this module holds the display vocabulary. Every status word comes from
:class:`Evidence`, so a section, a table and a figure cannot label the same statement
differently.
"""

from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.study.results import jsonable

__all__ = ["Evidence", "Section", "Table", "fmt", "gain_text", "pct", "interval_text", "dumps",
           "jsonable", "compared_digits", "compared", "degrees_compared"]


class Evidence(enum.Enum):
    """What kind of statement a section or figure makes.

    ``CERTIFIED``: a proof for the whole uncertainty box (a theorem whose assumptions
    were checked, or a certificate that was re-verified). ``SAMPLED``: evidence from
    finitely many samples (grids, vertices, random draws); not a proof. ``SIMULATION``:
    time-domain runs of the listed cases only. ``MEMBER``: an exact result for one
    listed member, not a robust statement. ``MODEL``: a model check against published
    numbers. ``INPUT``: the scenario and assumptions. ``NOT_CERTIFIED``: the sufficient
    tests ran but proved nothing (no claim).
    ``UNAVAILABLE``: the analysis did not run (a failure, with its reason).
    ``NOT_APPLICABLE``: there is nothing to analyse (e.g. no gain pair when nothing is
    certified): a result, not a failure.
    """

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not certified"
    SAMPLED = "sampled evidence"
    SIMULATION = "simulation"
    MEMBER = "single member"
    MODEL = "model check"
    INPUT = "input"
    UNAVAILABLE = "not available"
    NOT_APPLICABLE = "not applicable"

    @property
    def label(self) -> str:
        """Long label shown next to every section and figure."""
        return _LABELS[self]


_LABELS = {
    Evidence.CERTIFIED: "CERTIFIED - a proof for the whole uncertainty box",
    Evidence.NOT_CERTIFIED: "NOT CERTIFIED - the sufficient tests proved nothing here",
    Evidence.SAMPLED: "SAMPLED EVIDENCE - finitely many samples, not a proof",
    Evidence.SIMULATION: "SIMULATION - evidence for the simulated cases only, not a proof",
    Evidence.MEMBER: "SINGLE MEMBER - exact for the listed members only, not a robust result",
    Evidence.MODEL: "MODEL CHECK - computed model against published numbers",
    Evidence.INPUT: "INPUT - the scenario as given; every statement below assumes it",
    Evidence.UNAVAILABLE: "NOT AVAILABLE",
    Evidence.NOT_APPLICABLE: "NOT APPLICABLE - nothing to analyse here",
}


@dataclass(frozen=True)
class Table:
    """A display table: caption, column names and rows of already formatted strings."""

    caption: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    evidence: Evidence | None = None

    def __post_init__(self) -> None:
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(
                    f"`rows[{i}]` has {len(row)} cells but the table has "
                    f"{len(self.columns)} columns"
                )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"caption": self.caption, "columns": list(self.columns),
                "rows": [list(r) for r in self.rows],
                "evidence": None if self.evidence is None else self.evidence.value,
                "evidence_label": None if self.evidence is None else self.evidence.label}


@dataclass
class Section:
    """One report section's display content, built from ``results.json`` data.

    Attributes
    ----------
    key : str
        Anchor of the section (and the ``results.json`` key it renders, where one exists).
    title : str
        Section title (numbered by the renderer's order).
    evidence : Evidence
        What the section's headline statement is; ``evidence_scope`` says what it is
        about (e.g. "for the recommended gains") when a section covers several cases.
    paragraphs, tables, figures
        Display content; ``figures`` holds :class:`FigureAsset` objects.
    available : bool
        False when the analysis is missing or failed; ``reason`` says why.
    """

    key: str
    title: str
    evidence: Evidence
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[Any] = field(default_factory=list)
    available: bool = True
    reason: str | None = None
    evidence_scope: str = ""

    def mark_unavailable(self, reason: str | None) -> Section:
        """Record that the section could not be computed."""
        self.available = False
        self.reason = reason or "not computed"
        self.evidence = Evidence.UNAVAILABLE
        return self

    def mark_not_applicable(self, reason: str) -> Section:
        """Record that there is nothing to analyse (a result, not a failure)."""
        self.available = False
        self.reason = reason
        self.evidence = Evidence.NOT_APPLICABLE
        return self

    def display(self) -> dict[str, Any]:
        """JSON-ready display content (figures by key)."""
        label = self.evidence.label
        if self.evidence_scope and self.evidence not in (Evidence.UNAVAILABLE,
                                                         Evidence.NOT_APPLICABLE):
            label = f"{label.split(' - ')[0]} {self.evidence_scope}"
        return {
            "key": self.key,
            "title": self.title,
            "evidence": self.evidence.value,
            "evidence_label": label,
            "available": self.available,
            "not_applicable": self.evidence is Evidence.NOT_APPLICABLE,
            "reason": self.reason,
            "paragraphs": list(self.paragraphs),
            "tables": [t.to_dict() for t in self.tables],
            "figures": [f.key for f in self.figures],
        }


def fmt(x: Any, digits: int = 4) -> str:
    """Format a number for a table cell (``-`` for missing values).

    Examples
    --------
    >>> fmt(3.14159), fmt(None), fmt(1e-7), fmt(complex(-10, 99.5)), fmt(True)
    ('3.142', '-', '1e-07', '-10 + 99.5i', 'yes')
    """
    if x is None:
        return "-"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (complex, np.complexfloating)):
        sign = "-" if x.imag < 0 else "+"
        return f"{x.real:.{digits}g} {sign} {abs(x.imag):.{digits}g}i"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        return "-" if not math.isfinite(float(x)) else f"{float(x):.{digits}g}"
    if isinstance(x, (list, tuple)) and len(x) == 2 and all(
            isinstance(v, (int, float, np.floating, np.integer)) for v in x):
        return f"[{fmt(x[0], digits)}, {fmt(x[1], digits)}]"
    return str(x)


def compared_digits(value: Any, limit: Any, digits: int = 4, *, fixed: bool = False) -> int:
    """The precision at which ``value`` and the ``limit`` it is compared with read differently.

    ``digits`` (significant digits, or decimals when ``fixed``), raised one at a time up
    to 17 while the two numbers differ but print the same; rounding to a common precision
    keeps their order, so the printed pair shows on which side of the limit the value is.
    A missing or non-finite number leaves ``digits``.

    Examples
    --------
    >>> compared_digits(0.10998, 0.11), compared_digits(0.0812, 0.0873)
    (5, 4)
    >>> compared_digits(6.3014, 6.3025, 2, fixed=True), compared_digits(0.11, 0.11)
    (3, 4)
    """
    try:
        a, b = float(value), float(limit)
    except (TypeError, ValueError):
        return digits
    if not (math.isfinite(a) and math.isfinite(b)):
        return digits
    kind = "f" if fixed else "g"
    n = digits
    while a != b and n < 17 and f"{a:.{n}{kind}}" == f"{b:.{n}{kind}}":
        n += 1
    return n


def compared(value: Any, limit: Any, digits: int = 4) -> tuple[str, str]:
    """``value`` and the ``limit`` it is compared with, as :func:`fmt` prints them with
    enough significant digits to differ when they differ (:func:`compared_digits`).

    Examples
    --------
    >>> compared(0.10998, 0.11), compared(0.0812, 0.0873), compared(None, 0.11)
    (('0.10998', '0.11'), ('0.0812', '0.0873'), ('-', '0.11'))
    """
    n = compared_digits(value, limit, digits)
    return fmt(value, n), fmt(limit, n)


def degrees_compared(value_rad: float | None, limit_rad: float | None,
                     decimals: int = 2) -> tuple[str, str]:
    """An angle and the limit it is compared with (radians in) as ``"x.xx deg"`` texts,
    with as many more decimals as make them differ when they differ (``-`` when missing).

    Examples
    --------
    >>> degrees_compared(0.10998, 0.11), degrees_compared(0.0812, None)
    (('6.301 deg', '6.303 deg'), ('4.65 deg', '-'))
    """
    a = None if value_rad is None else math.degrees(value_rad)
    b = None if limit_rad is None else math.degrees(limit_rad)
    n = compared_digits(a, b, decimals, fixed=True)
    return tuple("-" if x is None else f"{x:.{n}f} deg" for x in (a, b))


def gain_text(x: float | None) -> str:
    """A gain as printed everywhere in the report: 4 significant digits.

    Examples
    --------
    >>> gain_text(0.2974993043172153), gain_text(1.33), gain_text(None)
    ('0.2975', '1.33', '-')
    """
    return "-" if x is None else f"{float(x):.4g}"


def pct(x: float | None, digits: int = 1) -> str:
    """A fraction as a percentage (``-`` when missing).

    Examples
    --------
    >>> pct(0.98745), pct(None)
    ('98.7 %', '-')
    """
    return "-" if x is None else f"{100 * float(x):.{digits}f} %"


def interval_text(iv, unit: str = "", digits: int = 4) -> str:
    """``[lo, hi] unit`` (``-`` when missing).

    Examples
    --------
    >>> interval_text([1.09375, 49.21875]), interval_text([0.1, 2.3], "s")
    ('[1.094, 49.22]', '[0.1, 2.3] s')
    """
    if iv is None:
        return "-"
    text = f"[{fmt(iv[0], digits)}, {fmt(iv[1], digits)}]"
    return f"{text} {unit}" if unit else text


def dumps(data: dict[str, Any]) -> str:
    """Strict JSON text of the report data."""
    return json.dumps(jsonable(data), indent=2, allow_nan=False)

"""Report data: one JSON-ready dictionary assembled from the analyses' ``to_dict()``.

The HTML and PDF renderers both read the same dictionary (and the same rendered
figures), so the two documents cannot disagree. Its top level holds the machine-
readable results (``scenario``, ``actuator``, ``stability_areas``, ``region``,
``recommended_gains``, ``paper_gains``, ``certificates``, ``time_varying``,
``simulation``, ``monte_carlo``, ``witness``, ``manifest``) and, under ``sections``,
the display content (paragraphs, tables, figure keys) in reading order.

A section whose analysis is missing or failed is kept, with ``available: false`` and
the reason: the report never shows a number it did not compute.
"""

from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.report.figures import FigureAsset

__all__ = ["Evidence", "Section", "Table", "Unavailable", "jsonable", "fmt",
           "unavailable_reason"]


class Unavailable(ImportError):
    """Raised by a section whose inputs are missing; the message is shown verbatim."""


class Evidence(enum.Enum):
    """What kind of statement a section or figure makes.

    ``CERTIFIED``: a proof for the whole uncertainty box (a theorem whose assumptions
    were checked, or a certificate that was re-verified). ``SAMPLED``: evidence from
    finitely many samples (grids, vertices, random draws); not a proof. ``SIMULATION``:
    time-domain runs of the listed cases only. ``MEMBER``: an exact result for one
    listed member, not a robust statement. ``MODEL``: a model check against published
    numbers. ``NOT_CERTIFIED``: the sufficient tests ran but proved nothing (no claim).
    ``UNAVAILABLE``: the analysis did not run.
    """

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not certified"
    SAMPLED = "sampled evidence"
    SIMULATION = "simulation"
    MEMBER = "single member"
    MODEL = "model check"
    UNAVAILABLE = "not available"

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
    Evidence.UNAVAILABLE: "NOT AVAILABLE",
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
    """One report section: machine-readable results plus display content.

    Attributes
    ----------
    key : str
        Top-level key of its results in ``results.json``.
    title : str
        Section title (numbered by the renderer's order).
    evidence : Evidence
        What the section's headline statement is.
    results : dict
        JSON-ready results (the analyses' ``to_dict()`` and the required keys).
    paragraphs, tables, figures
        Display content; ``figures`` holds :class:`FigureAsset` objects.
    available : bool
        False when the analysis is missing or failed; ``reason`` says why.
    """

    key: str
    title: str
    evidence: Evidence
    results: dict[str, Any] = field(default_factory=dict)
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[FigureAsset] = field(default_factory=list)
    available: bool = True
    reason: str | None = None

    def mark_unavailable(self, reason: str) -> Section:
        """Record that the section could not be computed (keeps what it already has)."""
        self.available = False
        self.reason = reason
        self.evidence = Evidence.UNAVAILABLE
        self.results["available"] = False
        self.results["reason"] = reason
        return self

    def display(self) -> dict[str, Any]:
        """JSON-ready display content (figures by key)."""
        return {
            "key": self.key,
            "title": self.title,
            "evidence": self.evidence.value,
            "evidence_label": self.evidence.label,
            "available": self.available,
            "reason": self.reason,
            "paragraphs": list(self.paragraphs),
            "tables": [t.to_dict() for t in self.tables],
            "figures": [f.key for f in self.figures],
        }


def unavailable_reason(exc: BaseException) -> str:
    """One-line reason for a missing or failed analysis.

    Examples
    --------
    >>> unavailable_reason(ModuleNotFoundError("x", name="robustyaw.region.gain_region"))
    'module robustyaw.region.gain_region is not available in this installation'
    >>> unavailable_reason(ValueError("bad\\nthing"))
    'computation failed: ValueError: bad thing'
    """
    if isinstance(exc, Unavailable):
        return " ".join(str(exc).split())
    if isinstance(exc, ModuleNotFoundError) and (exc.name or "").startswith("robustyaw"):
        return f"module {exc.name} is not available in this installation"
    if isinstance(exc, ImportError):
        return f"required interface missing: {' '.join(str(exc).split())}"
    return f"computation failed: {type(exc).__name__}: {' '.join(str(exc).split())}"


def jsonable(x: Any) -> Any:
    """Convert numpy types, tuples, complex numbers and enums to JSON-ready values.

    Non-finite floats become ``None`` (strict JSON has no NaN).

    Examples
    --------
    >>> jsonable({"a": np.float64(1.5), "b": (1, np.int64(2)), "c": float("nan"), "d": 1j})
    {'a': 1.5, 'b': [1, 2], 'c': None, 'd': [0.0, 1.0]}
    """
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer, int)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (complex, np.complexfloating)):
        return [jsonable(float(x.real)), jsonable(float(x.imag))]
    if isinstance(x, enum.Enum):
        return jsonable(x.value)
    if x is None or isinstance(x, str):
        return x
    if hasattr(x, "to_dict"):
        return jsonable(x.to_dict())
    return str(x)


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


def dumps(data: dict[str, Any]) -> str:
    """Strict JSON text of the report data."""
    return json.dumps(jsonable(data), indent=2, allow_nan=False)

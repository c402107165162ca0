"""Published benchmark problems for the certified engine, stored as data.

Each problem is a TOML file in ``robustyaw/data/suite/``: a ``[family]`` table (read
by :meth:`~robustyaw.family.parametric.ParametricFamily.from_dict`; a parameter
with a zero-width interval is a fixed value and is substituted exactly) and a
``[problem]`` table saying which question is asked of it:

- ``"gain_region"``: the robust region of the two gains over ``window``
  (:func:`~robustyaw.region.robust.robust_region`);
- ``"parameter_map"``: the stable cells of the plane of the two parameters ``axes``
  (:func:`~robustyaw.region.parameter_map.parameter_map`);
- ``"stability"``: is every member Hurwitz
  (:func:`~robustyaw.region.robust.robust_stability`), with the published verdict
  in ``expected`` when one is known.

``sources`` cite where the problem was published; ``peer_resolution`` is the
relative box size the verified C++ tool of Schauss et al. maps at on the same
problem (used by the benchmark that runs both side by side).

The suite holds the delay-free examples of that tool's published example set
(crane, city bus, Bernstein benchmarks).

References
----------
T. Schauss, A. Peer, M. Buss, "Parameter-space stability analysis of LTI time-delay
systems with parametric uncertainties", IEEE Trans. Automatic Control, 2017.
Each problem's own ``sources``.

Examples
--------
>>> p = load_problem("garloff1999ex1")
>>> p.question.value, p.family.gain_names, p.window
('gain_region', ('v', 'w'), ((1.9, 10.2), (39.9, 50.2)))
"""

from __future__ import annotations

import enum
import sys
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

from robustyaw.errors import ModelError
from robustyaw.family.expr import Polynomial
from robustyaw.family.parametric import ParametricFamily
from robustyaw.validation import interval

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Question", "SuiteProblem", "load_problem", "problem_names", "SUITE_DIR"]

#: Where the problem files live.
SUITE_DIR = Path(__file__).resolve().parent.parent / "data" / "suite"


class Question(enum.Enum):
    """What is asked of a suite problem's family."""

    GAIN_REGION = "gain_region"
    PARAMETER_MAP = "parameter_map"
    STABILITY = "stability"


@dataclass(frozen=True, eq=False)
class SuiteProblem:
    """One benchmark problem: a family and the question asked of it.

    Attributes
    ----------
    name : str
    question : Question
    family : ParametricFamily
        Fixed parameters already substituted.
    window : ((float, float), (float, float)) or None
        The gain window (``GAIN_REGION``) or the mapped rectangle (``PARAMETER_MAP``).
    axes : (str, str) or None
        The mapped parameters (``PARAMETER_MAP``).
    expected : str or None
        Published verdict of a ``STABILITY`` problem: ``"stable"`` or ``"not stable"``.
    sources : tuple of str
    peer_resolution : float or None
    fixed : dict
        Parameters held at a value (name -> value), as given in the file.
    options : dict
        Keyword arguments of the question's function given by the file (a parameter
        map's ``grid`` and ``max_depth``: its resolution).
    """

    name: str
    question: Question
    family: ParametricFamily
    window: tuple | None
    axes: tuple[str, str] | None
    expected: str | None
    sources: tuple[str, ...]
    peer_resolution: float | None
    fixed: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)

    def run(self, **kwargs) -> Any:
        """Answer the question (the file's ``options``, then ``kwargs``, passed on)."""
        kwargs = {**self.options, **kwargs}
        from robustyaw.region.parameter_map import parameter_map
        from robustyaw.region.robust import robust_region, robust_stability

        if self.question is Question.GAIN_REGION:
            return robust_region(self.family, self.window, **kwargs)
        if self.question is Question.PARAMETER_MAP:
            return parameter_map(self.family, *self.axes, bounds=self.window, **kwargs)
        return robust_stability(self.family, **kwargs)

    def summary(self) -> str:
        """One line."""
        what = {Question.GAIN_REGION: f"gain region over {self.window}",
                Question.PARAMETER_MAP: f"map of {self.axes} over {self.window}",
                Question.STABILITY: f"robust stability (published: {self.expected})"}
        return f"{self.name}: {self.family.summary()}; {what[self.question]}"

    def to_dict(self) -> dict[str, Any]:
        """Plain data."""
        return {"name": self.name, "question": self.question.value,
                "family": self.family.to_dict(),
                "window": None if self.window is None else [list(w) for w in self.window],
                "axes": None if self.axes is None else list(self.axes),
                "expected": self.expected, "sources": list(self.sources),
                "peer_resolution": self.peer_resolution, "fixed": dict(self.fixed),
                "options": dict(self.options)}


def problem_names() -> list[str]:
    """Names of the stored problems (sorted)."""
    return sorted(p.stem for p in SUITE_DIR.glob("*.toml"))


def _substitute(poly: Polynomial, keep: tuple[str, ...], values: dict[str, Fraction]):
    """``poly`` with the variables in ``values`` replaced by exact constants."""
    terms: dict[tuple[int, ...], Fraction] = {}
    pos = {n: i for i, n in enumerate(poly.names)}
    for e, c in poly.terms.items():
        for n, v in values.items():
            c = c * v ** e[pos[n]]
        key = tuple(e[pos[n]] for n in keep)
        terms[key] = terms.get(key, Fraction(0)) + c
    return Polynomial(keep, terms)


def _family(data: dict, what: str) -> tuple[ParametricFamily, dict]:
    full = ParametricFamily.from_dict(data)
    fixed = {n: b[0] for n, b in zip(full.names, full.box, strict=True) if b[0] == b[1]}
    if not fixed:
        return full, {}
    keep = tuple(n for n in full.names if n not in fixed)
    values = {n: Fraction(str(v)) for n, v in fixed.items()}
    polys = [[_substitute(p, keep, values) for p in x] for x in full.polynomials()]
    params = {n: b for n, b in zip(full.names, full.box, strict=True) if n in keep}
    try:
        fam = ParametricFamily(*polys, params=params, gains=full.gain_names or None,
                               name=full.name)
    except ModelError as exc:
        raise ModelError(f"{what}: {exc}") from None
    return fam, fixed


def load_problem(name_or_path) -> SuiteProblem:
    """A stored problem by name (see :func:`problem_names`) or a problem file's path."""
    path = Path(name_or_path)
    if path.suffix != ".toml":
        if str(name_or_path) not in problem_names():
            raise ModelError(f"unknown suite problem {str(name_or_path)!r} (known: "
                             f"{', '.join(problem_names())})")
        path = SUITE_DIR / f"{name_or_path}.toml"
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ModelError(f"cannot read problem file {str(path)!r}: {exc.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ModelError(f"problem file {str(path)!r} is not valid TOML: {exc}") from None
    for key in ("problem", "family"):
        if key not in data:
            raise ModelError(f"problem file {str(path)!r} has no [{key}] table")
    prob = data["problem"]
    allowed = {"name", "question", "window", "axes", "expected", "sources", "peer_resolution",
               "grid", "max_depth"}
    unknown = sorted(set(prob) - allowed)
    if unknown:
        raise ModelError(f"unknown [problem] key {unknown[0]!r} in {str(path)!r} (allowed: "
                         f"{', '.join(sorted(allowed))})")
    try:
        question = Question(prob.get("question"))
    except ValueError:
        raise ModelError(f"`question` in {str(path)!r} must be one of "
                         f"{', '.join(q.value for q in Question)}, got "
                         f"{prob.get('question')!r}") from None
    family, fixed = _family(data["family"], str(path))
    axes = tuple(prob["axes"]) if "axes" in prob else None
    window = prob.get("window")
    if question is Question.PARAMETER_MAP:
        if axes is None or len(axes) != 2 or any(a not in family.names for a in axes):
            raise ModelError(f"`axes` in {str(path)!r} must name two parameters of the "
                             f"family ({', '.join(family.names)}), got {axes!r}")
        if window is None:
            window = [family.box[family.names.index(a)] for a in axes]
    if question is Question.GAIN_REGION and window is None:
        raise ModelError(f"a gain_region problem needs `window` ({str(path)!r})")
    if window is not None:
        window = tuple(interval(w, f"window[{i}]", allow_degenerate=False)
                       for i, w in enumerate(window))
    expected = prob.get("expected")
    if expected not in (None, "stable", "not stable"):
        raise ModelError(f"`expected` must be 'stable' or 'not stable', got {expected!r}")
    options: dict[str, Any] = {}
    if question is Question.PARAMETER_MAP:
        if "grid" in prob:
            options["grid"] = tuple(prob["grid"])
        if "max_depth" in prob:
            options["max_depth"] = prob["max_depth"]
    elif "grid" in prob or "max_depth" in prob:
        raise ModelError(f"`grid` and `max_depth` apply to parameter maps only "
                         f"({str(path)!r})")
    res = prob.get("peer_resolution")
    return SuiteProblem(str(prob.get("name", path.stem)), question, family, window, axes,
                        expected, tuple(str(s) for s in prob.get("sources", ())),
                        None if res is None else float(res), fixed, options)

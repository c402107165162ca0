"""Study files: what a sweep computes (TOML data, validated; nothing in it is executed).

A study names its ``kind`` and a base scenario, plus one table for that kind::

    kind = "tolerance_map"          # or "scenarios", "monte_carlo"
    name = "SM tolerance, paper window"
    scenario = "vehicle.toml"       # a scenario file (relative to the study file),
                                    # or a [scenario] table; default: the paper's

    [tolerance_map]                 # the gain window defaults to the scenario's
    grid = [32, 32]                 # cells along Kp and Kd
    s_max = 2.0                     # largest box scaling tried (capped physically)
    tol = 0.01                      # bisection tolerance on s
    cells_per_task = 64

    [scenarios]                     # a list of overrides of the base scenario ...
    list = [{name = "early", t = [0.1, 0.3]}, {t = [0.5, 0.7]}]
    # ... or a grid: every combination of the values given per key
    grid = {t = [[0.1, 0.3], [0.5, 0.7]], zeta = [[0.1, 0.4], [0.2, 0.4]]}
    resolution = {grid = [16, 16], max_depth = 3}

    [monte_carlo]
    gains = [[1.33, 0.2]]
    n = 100000
    draws_per_task = 500

Errors are :class:`StudyError` (a :class:`~robustyaw.errors.ScenarioError`) with one
line naming the key, what was expected and what was received, like scenario files.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import sys
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from robustyaw.errors import ScenarioError
from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import PAPER_GAINS
from robustyaw.validation import finite_float, interval

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["StudyError", "StudyKind", "Study", "ToleranceMapSpec", "ScenarioSweepSpec",
           "MonteCarloSpec", "load_study", "PAPER_GAINS"]

#: Keys of RegionResolution a scenario sweep may set.
RESOLUTION_KEYS = ("n_actuator", "n_times", "n_freq", "grid", "max_depth")


class StudyError(ScenarioError):
    """A study (or a study file) is invalid: unknown key, wrong type, value out of range."""


class StudyKind(Enum):
    """What a study sweeps."""

    TOLERANCE_MAP = "tolerance_map"
    SCENARIOS = "scenarios"
    MONTE_CARLO = "monte_carlo"


def _reject_unknown(data: dict, allowed: tuple[str, ...], prefix: str) -> None:
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise StudyError(f"unknown key(s) {', '.join(f'`{prefix}{k}`' for k in unknown)}; "
                         f"allowed: {list(allowed)}")


def _table(data: dict, key: str, prefix: str = "") -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise StudyError(f"`{prefix}{key}` must be a table, got {type(value).__name__} "
                         f"{value!r}")
    return value


def _int(value: object, key: str, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise StudyError(f"`{key}` must be an integer, got {type(value).__name__} {value!r}")
    if value < lo or (hi is not None and value > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise StudyError(f"`{key}` must be an integer {rng}, got {value!r}")
    return value


def _positive(value: object, key: str) -> float:
    x = finite_float(value, key, StudyError)
    if x <= 0.0:
        raise StudyError(f"`{key}` must be > 0, got {x!r}")
    return x


def _pair_of_ints(value: object, key: str) -> tuple[int, int]:
    if not isinstance(value, list) or len(value) != 2:
        raise StudyError(f"`{key}` must be two integers [n_kp, n_kd], got {value!r}")
    return _int(value[0], f"{key}[0]", 1, 4096), _int(value[1], f"{key}[1]", 1, 4096)


def _gain_pairs(value: object, key: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list) or not value:
        raise StudyError(f"`{key}` must be a non-empty list of [Kp, Kd] pairs, got {value!r}")
    out = []
    for i, g in enumerate(value):
        if not isinstance(g, list) or len(g) != 2:
            raise StudyError(f"`{key}[{i}]` must be a pair [Kp, Kd], got {g!r}")
        out.append((finite_float(g[0], f"{key}[{i}][0]", StudyError),
                    finite_float(g[1], f"{key}[{i}][1]", StudyError)))
    return tuple(out)


def _marks(value: object, key: str) -> tuple[tuple[str, float, float], ...]:
    if not isinstance(value, dict):
        raise StudyError(f"`{key}` must be a table label = [Kp, Kd], got {value!r}")
    pairs = _gain_pairs(list(value.values()), key) if value else ()
    return tuple((str(k), kp, kd) for k, (kp, kd) in zip(value, pairs, strict=True))


def _scenario(value: object, base_dir: Path | None) -> Scenario:
    if value is None:
        return Scenario.paper()
    if isinstance(value, str):
        path = Path(value) if base_dir is None else base_dir / value
        if not path.is_file():
            raise StudyError(f"`scenario` names the file {str(path)!r}, which does not exist")
        try:
            return Scenario.from_toml(path)
        except ScenarioError as exc:
            raise StudyError(f"`scenario` file {str(path)!r}: {exc}") from None
    if isinstance(value, dict):
        try:
            return Scenario.from_dict(value)
        except ScenarioError as exc:
            raise StudyError(f"`scenario`: {exc}") from None
    raise StudyError(f"`scenario` must be a file name or a table, got {value!r}")


@dataclass(frozen=True)
class ToleranceMapSpec:
    """Tolerance map: per gain cell, the largest certified scaling of the actuator box.

    The box of the scenario, ``centre +- halfwidth`` per parameter (tau1, tau2, zeta),
    is scaled to ``centre +- s halfwidth``; ``s = 1`` is the scenario's box, ``s = 0``
    the nominal actuator. ``s`` is bisected in ``[0, min(s_max, physical cap)]`` to
    ``tol`` (the cap keeps every lower bound positive).
    """

    grid: tuple[int, int] = (32, 32)
    kp_range: tuple[float, float] | None = None
    kd_range: tuple[float, float] | None = None
    s_max: float = 2.0
    tol: float = 0.01
    cells_per_task: int = 64

    @classmethod
    def from_dict(cls, data: dict) -> ToleranceMapSpec:
        """Validated spec from the ``[tolerance_map]`` table."""
        p = "tolerance_map."
        _reject_unknown(data, ("grid", "kp_range", "kd_range", "s_max", "tol",
                               "cells_per_task"), p)
        kw: dict[str, Any] = {}
        if "grid" in data:
            kw["grid"] = _pair_of_ints(data["grid"], p + "grid")
        for k in ("kp_range", "kd_range"):
            if k in data:
                kw[k] = interval(data[k], p + k, StudyError, allow_degenerate=False)
        for k in ("s_max", "tol"):
            if k in data:
                kw[k] = _positive(data[k], p + k)
        if "cells_per_task" in data:
            kw["cells_per_task"] = _int(data["cells_per_task"], p + "cells_per_task", 1)
        spec = cls(**kw)
        if spec.tol >= spec.s_max:
            raise StudyError(f"`{p}tol` must be smaller than `{p}s_max` = {spec.s_max!r}, "
                             f"got {spec.tol!r}")
        return spec

    def to_dict(self) -> dict[str, Any]:
        """Plain data (``from_dict`` inverts it)."""
        out: dict[str, Any] = {"grid": list(self.grid), "s_max": self.s_max, "tol": self.tol,
                               "cells_per_task": self.cells_per_task}
        for k in ("kp_range", "kd_range"):
            if getattr(self, k) is not None:
                out[k] = list(getattr(self, k))
        return out


@dataclass(frozen=True)
class ScenarioSweepSpec:
    """A list (or a grid) of overrides of the base scenario; one region each."""

    overrides: tuple[dict[str, Any], ...]
    resolution: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, data: dict) -> ScenarioSweepSpec:
        """Validated spec from the ``[scenarios]`` table."""
        p = "scenarios."
        _reject_unknown(data, ("list", "grid", "resolution"), p)
        if ("list" in data) == ("grid" in data):
            raise StudyError(f"`scenarios` needs exactly one of `{p}list` or `{p}grid`, got "
                             f"{sorted(k for k in ('list', 'grid') if k in data) or 'neither'}")
        if "list" in data:
            items = data["list"]
            if not isinstance(items, list) or not items:
                raise StudyError(f"`{p}list` must be a non-empty list of tables, got {items!r}")
            for i, it in enumerate(items):
                if not isinstance(it, dict):
                    raise StudyError(f"`{p}list[{i}]` must be a table, got {it!r}")
            overrides = tuple(dict(it) for it in items)
        else:
            grid = data["grid"]
            if not isinstance(grid, dict) or not grid:
                raise StudyError(f"`{p}grid` must be a non-empty table key = [values], "
                                 f"got {grid!r}")
            for k, v in grid.items():
                if not isinstance(v, list) or not v:
                    raise StudyError(f"`{p}grid.{k}` must be a non-empty list of values, "
                                     f"got {v!r}")
            keys = list(grid)
            overrides = tuple(dict(zip(keys, combo, strict=True))
                              for combo in itertools.product(*(grid[k] for k in keys)))
        res = _table(data, "resolution", p)
        _reject_unknown(res, RESOLUTION_KEYS, p + "resolution.")
        clean: dict[str, Any] = {}
        for k, v in res.items():
            key = f"{p}resolution.{k}"
            clean[k] = list(_pair_of_ints(v, key)) if k == "grid" else _int(v, key, 0)
        return cls(overrides, clean)

    def scenarios(self, base: Scenario) -> tuple[Scenario, ...]:
        """The scenarios: ``base`` with each override applied (names made up if absent)."""
        out = []
        for i, ov in enumerate(self.overrides):
            data = base.to_dict()
            data.update(ov)
            if "name" not in ov:
                data["name"] = ", ".join(f"{k}={v}" for k, v in ov.items()) or base.name
            try:
                out.append(Scenario.from_dict(data))
            except ScenarioError as exc:
                raise StudyError(f"`scenarios` entry {i}: {exc}") from None
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (the grid expanded to a list)."""
        return {"list": [dict(o) for o in self.overrides], "resolution": dict(self.resolution)}


@dataclass(frozen=True)
class MonteCarloSpec:
    """Many time-varying runs per gain pair, in chunks (sampled evidence)."""

    gains: tuple[tuple[float, float], ...] = (PAPER_GAINS,)
    n: int = 10_000
    draws_per_task: int = 500
    seed: int = 0
    dt: float = 1e-4
    t_span: tuple[float, float] | None = None  # None: the scenario's simulation span

    @classmethod
    def from_dict(cls, data: dict) -> MonteCarloSpec:
        """Validated spec from the ``[monte_carlo]`` table."""
        p = "monte_carlo."
        _reject_unknown(data, ("gains", "n", "draws_per_task", "seed", "dt", "t_span"), p)
        kw: dict[str, Any] = {}
        if "gains" in data:
            kw["gains"] = _gain_pairs(data["gains"], p + "gains")
        if "n" in data:
            kw["n"] = _int(data["n"], p + "n", 8)
        if "draws_per_task" in data:
            kw["draws_per_task"] = _int(data["draws_per_task"], p + "draws_per_task", 8)
        if "seed" in data:
            kw["seed"] = _int(data["seed"], p + "seed", 0)
        if "dt" in data:
            kw["dt"] = _positive(data["dt"], p + "dt")
        if "t_span" in data:
            span = data["t_span"]
            if not isinstance(span, (list, tuple)) or len(span) != 2:
                raise StudyError(f"`{p}t_span` must be [t0, t1] (s), got {span!r}")
            t0, t1 = (finite_float(x, f"{p}t_span[{i}]", StudyError) for i, x in enumerate(span))
            if not t1 > t0:
                raise StudyError(f"`{p}t_span` must have t1 > t0, got {list(span)}")
            kw["t_span"] = (float(t0), float(t1))
        return cls(**kw)

    def to_dict(self) -> dict[str, Any]:
        """Plain data."""
        return {"gains": [list(g) for g in self.gains], "n": self.n,
                "draws_per_task": self.draws_per_task, "seed": self.seed, "dt": self.dt,
                **({} if self.t_span is None else {"t_span": list(self.t_span)})}


_SPECS = {StudyKind.TOLERANCE_MAP: ToleranceMapSpec, StudyKind.SCENARIOS: ScenarioSweepSpec,
          StudyKind.MONTE_CARLO: MonteCarloSpec}


@dataclass(frozen=True)
class Study:
    """A validated study: kind, base scenario, the kind's spec, marks for figures.

    ``marks`` (label, Kp, Kd) are drawn on figures (default: the paper's gains when the
    scenario is the paper's, none otherwise); they do not enter the computation nor
    :meth:`digest`.
    """

    kind: StudyKind
    scenario: Scenario
    spec: ToleranceMapSpec | ScenarioSweepSpec | MonteCarloSpec
    name: str = "sweep"
    marks: tuple[tuple[str, float, float], ...] | None = None

    def __post_init__(self) -> None:
        if self.marks is None:
            paper = self.scenario == Scenario.paper()
            object.__setattr__(self, "marks",
                               (("paper (1.33, 0.2)", *PAPER_GAINS),) if paper else ())

    @classmethod
    def from_dict(cls, data: object, base_dir: Path | None = None) -> Study:
        """Build a study from plain data (as read from TOML); ``base_dir`` resolves files.

        Examples
        --------
        >>> s = Study.from_dict({"kind": "tolerance_map", "tolerance_map": {"grid": [16, 16]}})
        >>> s.kind, s.spec.grid, s.scenario == Scenario.paper()
        (<StudyKind.TOLERANCE_MAP: 'tolerance_map'>, (16, 16), True)
        >>> Study.from_dict({"kind": "tolerance_map", "tolerance_map": {"tol": 0}})
        Traceback (most recent call last):
        ...
        robustyaw.sweep.study.StudyError: `tolerance_map.tol` must be > 0, got 0.0
        """
        if not isinstance(data, dict):
            raise StudyError(f"a study must be a table of keys, got {type(data).__name__}")
        kinds = [k.value for k in StudyKind]
        _reject_unknown(data, ("kind", "name", "scenario", "marks", *kinds), "")
        if "kind" not in data:
            raise StudyError(f"missing key `kind`; expected one of {kinds}")
        try:
            kind = StudyKind(data["kind"])
        except (ValueError, TypeError):
            raise StudyError(f"`kind` must be one of {kinds}, got {data['kind']!r}") from None
        other = [k for k in kinds if k in data and k != kind.value]
        if other:
            raise StudyError(f"`{other[0]}` given but `kind` is {kind.value!r}")
        if kind is StudyKind.SCENARIOS and kind.value not in data:
            raise StudyError("missing table `scenarios` (a `list` or a `grid` of overrides)")
        spec = _SPECS[kind].from_dict(_table(data, kind.value))
        name = data.get("name", kind.value)
        if not isinstance(name, str):
            raise StudyError(f"`name` must be a string, got {name!r}")
        kw: dict[str, Any] = {}
        if "marks" in data:
            kw["marks"] = _marks(data["marks"], "marks")
        study = cls(kind, _scenario(data.get("scenario"), base_dir), spec, name, **kw)
        if isinstance(spec, ScenarioSweepSpec):
            spec.scenarios(study.scenario)  # validate every entry now
        return study

    def to_dict(self) -> dict[str, Any]:
        """Plain data, self-contained (the scenario inlined); ``from_dict`` inverts it."""
        return {"kind": self.kind.value, "name": self.name, "scenario": self.scenario.to_dict(),
                "marks": {label: [kp, kd] for label, kp, kd in self.marks},
                self.kind.value: self.spec.to_dict()}

    def digest(self) -> str:
        """SHA-256 of the computational content (everything but ``marks``)."""
        data = self.to_dict()
        data.pop("marks")
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    def summary(self) -> str:
        """One line."""
        return (f"study {self.name!r} ({self.kind.value}) on scenario {self.scenario.name!r}, "
                f"digest {self.digest()[:12]}")


def load_study(path: str | Path) -> Study:
    """Read a study file (TOML data; nothing in it is executed).

    Raises
    ------
    StudyError
        One line naming the offending key, what was expected and what was received.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"`path` {str(path)!r} is not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise StudyError(f"`path` {str(path)!r}: cannot read: {exc}") from None
    return Study.from_dict(data, base_dir=path.parent)

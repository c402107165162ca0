"""One verification protocol: every ``verify()`` in robustyaw returns a :class:`VerificationReport`.

A report is falsy exactly when the verification failed, so ``assert obj.verify()``
is a real check. It lists the individual :class:`Check` objects (one inequality
each, ``value <= bound`` in the "<= 0" orientation), a one-line ``reason`` when it
failed, and whether the checks were done in outward-rounded ball arithmetic
(``rigorous``) or in floating point.

Examples
--------
>>> ok = VerificationReport.from_checks([Check.at_most("x <= 1", 0.5, 1.0)])
>>> bool(ok), ok.reason
(True, '')
>>> bad = VerificationReport.from_checks([Check.at_most("x <= 1", 2.0, 1.0)])
>>> bool(bad), bad.reason
(False, "check 'x <= 1' failed")
>>> bool(VerificationReport.failure("no certificate data"))
False
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

__all__ = ["Check", "VerificationReport", "partition_check"]


@dataclass(frozen=True)
class Check:
    """One re-checked inequality ``value <= bound``.

    Attributes
    ----------
    name : str
        What is checked (e.g. ``"vertex 0: A'P + PA + 2 alpha P < 0"``).
    value : float
        The checked quantity in the "<= bound" orientation (for ``P > 0`` it is
        ``-lambda_min(P)``). In a rigorous check it is a proven upper bound (``inf``
        when none was proven).
    bound : float
        The bound it must not exceed.
    passed : bool
        The decision. For a floating-point check it is ``value <= bound``; for a
        rigorous check it is true only when the inequality was proven.
    """

    name: str
    value: float
    bound: float
    passed: bool

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise TypeError(f"`name` must be a string, got {type(self.name).__name__}")
        for field in ("value", "bound"):
            x = getattr(self, field)
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise TypeError(f"`{field}` must be a real number, got {type(x).__name__}")
            object.__setattr__(self, field, float(x))
        if not isinstance(self.passed, bool):
            raise TypeError(f"`passed` must be a bool, got {type(self.passed).__name__}")
        if self.passed and not self.value <= self.bound:
            # a pass with a value above its bound (or NaN) is a contradiction
            raise ValueError(
                f"check {self.name!r} cannot pass with value {self.value!r} > bound {self.bound!r}"
            )

    @classmethod
    def at_most(cls, name: str, value: float, bound: float) -> Check:
        """A floating-point check: passed when ``value <= bound`` (NaN fails)."""
        value, bound = float(value), float(bound)
        return cls(name, value, bound, bool(value <= bound))

    @property
    def violation(self) -> float:
        """``value - bound`` (> 0 means failed by that much; ``nan`` if undecided)."""
        return float(self.value - self.bound)


@dataclass(frozen=True)
class VerificationReport:
    """Outcome of a ``verify()``; truthy exactly when it passed.

    Attributes
    ----------
    passed : bool
        True only when every check passed and there was at least one.
    checks : tuple of Check
    reason : str
        Why it failed (empty when it passed).
    rigorous : bool
        True when the checks were evaluated in outward-rounded ball arithmetic
        (python-flint ``arb``), so a pass is a proof that does not depend on
        floating-point rounding.
    """

    passed: bool
    checks: tuple[Check, ...] = ()
    reason: str = ""
    rigorous: bool = False

    def __post_init__(self) -> None:
        checks = tuple(self.checks)
        if not isinstance(self.passed, bool):
            raise TypeError(f"`passed` must be a bool, got {type(self.passed).__name__}")
        if not all(isinstance(c, Check) for c in checks):
            raise TypeError("`checks` must hold Check objects")
        if not isinstance(self.rigorous, bool):
            raise TypeError(f"`rigorous` must be a bool, got {type(self.rigorous).__name__}")
        if not isinstance(self.reason, str):
            raise TypeError(f"`reason` must be a string, got {type(self.reason).__name__}")
        if self.passed and (not checks or not all(c.passed for c in checks)):
            raise ValueError("a report cannot pass with no checks or with a failing check")
        if self.passed == bool(self.reason):
            raise ValueError("a failed report needs a reason and a passed one has none")
        object.__setattr__(self, "checks", checks)

    @classmethod
    def from_checks(
        cls, checks: Iterable[Check], *, rigorous: bool = False, reason: str = ""
    ) -> VerificationReport:
        """Passed when there is at least one check and all pass; ``reason`` names the first
        failing check unless given."""
        checks = tuple(checks)
        passed = bool(checks) and all(c.passed for c in checks)
        if not passed and not reason:
            failed = [c for c in checks if not c.passed]
            reason = f"check {failed[0].name!r} failed" if failed else "nothing to check"
        return cls(passed, checks, "" if passed else reason, rigorous)

    @classmethod
    def failure(cls, reason: str, *, rigorous: bool = False,
                checks: Iterable[Check] = ()) -> VerificationReport:
        """A failed report with its reason."""
        return cls(False, tuple(checks), reason, rigorous)

    @classmethod
    def combine(cls, parts: Iterable[tuple[str, VerificationReport]], *,
                reason_if_empty: str = "nothing to check") -> VerificationReport:
        """One report from named sub-reports: passed when all pass; checks prefixed by name.

        ``rigorous`` is true only when every part is rigorous.
        """
        parts = list(parts)
        if not parts:
            return cls.failure(reason_if_empty)
        checks = tuple(
            Check(f"{name}: {c.name}", c.value, c.bound, c.passed)
            for name, rep in parts for c in rep.checks
        )
        failed = [(name, rep) for name, rep in parts if not rep.passed]
        rigorous = all(rep.rigorous for _, rep in parts)
        if failed:
            name, rep = failed[0]
            return cls(False, checks, f"{name}: {rep.reason}", rigorous)
        return cls(True, checks, "", rigorous)

    def __bool__(self) -> bool:
        return self.passed

    @property
    def failed(self) -> tuple[Check, ...]:
        """The failing checks."""
        return tuple(c for c in self.checks if not c.passed)

    @property
    def worst(self) -> Check | None:
        """The check with the largest violation (closest to failing if all passed)."""
        if not self.checks:
            return None
        return max(self.checks, key=lambda c: -math.inf if math.isnan(c.violation)
                   else c.violation)

    def summary(self) -> str:
        """Head line (passed/FAILED, arithmetic, reason) and the failing or tightest checks."""
        kind = "ball arithmetic" if self.rigorous else "floating point"
        head = (f"verification: {'passed' if self.passed else 'FAILED'} "
                f"({len(self.checks)} checks, {kind})")
        if self.reason:
            head += f": {self.reason}"
        shown = self.failed[:10] or ((self.worst,) if self.checks else ())
        lines = [head] + [
            f"  {c.name}: value {c.value:.6g} vs bound {c.bound:.6g} "
            f"({'margin' if c.passed else 'FAILED, by'} {abs(c.violation):.3g})"
            for c in shown
        ]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Horizontal bars: each check's value minus its bound (< 0 passes)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 0.25 * len(self.checks) + 1))
        v = [c.violation for c in self.checks]
        colors = ["tab:green" if c.passed else "tab:red" for c in self.checks]
        ax.barh(range(len(v)), v, color=colors)
        ax.set_yticks(range(len(v)), [c.name for c in self.checks], fontsize="x-small")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("value - bound (< 0 passes)")
        return ax

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (non-finite values as ``None``)."""

        def num(x: float) -> float | None:
            return x if math.isfinite(x) else None

        return {
            "passed": self.passed,
            "rigorous": self.rigorous,
            "reason": self.reason,
            "checks": [
                {"name": c.name, "value": num(c.value), "bound": num(c.bound),
                 "passed": c.passed}
                for c in self.checks
            ],
        }


Box = Sequence[tuple[float, float]]


def partition_check(full: Box, parts: Sequence[Box], name: str = "partition") -> Check:
    """Exact check that the boxes ``parts`` tile the box ``full`` (no gap, no overlap).

    In exact rational arithmetic (every float is a fraction): each part lies inside
    ``full``, agrees with it on its zero-width axes, no two parts overlap in more than
    a face, and their volumes (over the axes of positive width) sum to the volume
    of ``full``. Closed boxes with these properties cover ``full`` exactly.

    Returns
    -------
    Check
        ``value`` = uncovered fraction of the volume (``inf`` for a part outside the
        box or an overlap), ``bound`` = 0.

    Examples
    --------
    >>> partition_check([(0.0, 1.0), (0.0, 1.0)],
    ...                 [[(0.0, 0.5), (0.0, 1.0)], [(0.5, 1.0), (0.0, 1.0)]]).passed
    True
    >>> partition_check([(0.0, 1.0)], [[(0.0, 0.5)], [(0.6, 1.0)]]).value
    0.1
    """
    f = [(Fraction(lo), Fraction(hi)) for lo, hi in full]
    axes = [i for i, (lo, hi) in enumerate(f) if hi > lo]
    boxes = []
    for part in parts:
        b = [(Fraction(lo), Fraction(hi)) for lo, hi in part]
        inside = len(b) == len(f) and all(
            flo <= lo <= hi <= fhi and (i in axes or lo == flo)
            for i, ((lo, hi), (flo, fhi)) in enumerate(zip(b, f, strict=True))
        )
        if not inside:
            return Check(f"{name}: part {list(part)} inside the box", math.inf, 0.0, False)
        boxes.append(b)
    for j, b in enumerate(boxes):
        for c in boxes[:j]:
            if all(max(b[i][0], c[i][0]) < min(b[i][1], c[i][1]) for i in axes) and (
                axes or b == c
            ):
                return Check(f"{name}: parts overlap", math.inf, 0.0, False)
    if not boxes:
        return Check(f"{name}: no parts", 1.0, 0.0, False)
    if not axes:  # a single point: covered once (overlaps were refused above)
        return Check(name, 0.0, 0.0, True)

    def volume(b) -> Fraction:
        out = Fraction(1)
        for i in axes:
            out *= b[i][1] - b[i][0]
        return out

    gap = 1 - sum((volume(b) for b in boxes), Fraction(0)) / volume(f)
    return Check(name, float(gap), 0.0, gap == 0)

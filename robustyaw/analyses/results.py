"""Typed results shared by the robustness checks (Kharitonov, vertex/edge, value set).

Every check returns a :class:`RobustnessResult`: the theorem applied, whether each of
its assumptions held (by name), a :class:`Verdict`, the worst member found with its
roots and, for an unstable member, the destabilising witness.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Verdict", "RobustnessResult", "TIME_STOP"]

#: How a result cut short by an opt-in wall-clock (or CPU-time) limit says so: what it
#: certifies then depends on the machine and its load. Budgets that decide what is
#: certified are work (boxes, cells, solves) by default.
TIME_STOP = "stopped by time: machine-dependent"


class Verdict(enum.Enum):
    """Outcome of a robustness check.

    ``CERTIFIED_STABLE``: the theorem's assumptions held and its test passed, so every
    member is stable (a proof). ``NOT_CERTIFIED``: the test could not prove stability
    (an assumption failed or the sufficient test was inconclusive). ``UNSTABLE_MEMBER``:
    an unstable member was found (a counter-example; see ``witness``).
    """

    CERTIFIED_STABLE = "certified stable"
    NOT_CERTIFIED = "not certified"
    UNSTABLE_MEMBER = "unstable member found"


@dataclass(frozen=True)
class RobustnessResult:
    """Result of one robustness check on a polynomial family.

    Attributes
    ----------
    theorem : str
        Name of the theorem applied (e.g. "Kharitonov (1978)").
    assumptions : dict[str, bool]
        Each assumption of the theorem by name and whether it held.
    verdict : Verdict
    worst_member : dict[str, float]
        Parameters of the least stable member examined (largest spectral abscissa).
    worst_roots : numpy.ndarray
        Roots of that member.
    witness : dict[str, float] or None
        For ``UNSTABLE_MEMBER``: parameters of a destabilising member.
    details : dict
        Check-specific numbers (margins, frequencies, counts).
    """

    theorem: str
    assumptions: dict[str, bool]
    verdict: Verdict
    worst_member: dict[str, float] = field(default_factory=dict)
    worst_roots: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=complex))
    witness: dict[str, float] | None = None
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def robustly_stable(self) -> bool:
        """True only for a certified verdict."""
        return self.verdict is Verdict.CERTIFIED_STABLE

    @property
    def assumptions_held(self) -> bool:
        """True when every assumption of the theorem held."""
        return all(self.assumptions.values())

    def summary(self) -> str:
        """A short human-readable account."""
        lines = [f"{self.theorem}: {self.verdict.value}"]
        for name, ok in self.assumptions.items():
            lines.append(f"  assumption {name}: {'held' if ok else 'FAILED'}")
        if self.worst_roots.size:
            lines.append(f"  worst spectral abscissa: {float(np.max(self.worst_roots.real)):.6g}")
        if self.witness is not None:
            lines.append(f"  witness: {self.witness}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "theorem": self.theorem,
            "assumptions": dict(self.assumptions),
            "verdict": self.verdict.value,
            "robustly_stable": self.robustly_stable,
            "worst_member": dict(self.worst_member),
            "worst_roots": [[float(r.real), float(r.imag)] for r in self.worst_roots],
            "witness": None if self.witness is None else dict(self.witness),
            "details": _jsonable(self.details),
        }


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    if isinstance(x, complex):
        return [x.real, x.imag]
    return x

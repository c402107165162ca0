"""Checks that a certificate covers the claim it is used for, not a smaller one.

A certificate proves a statement about a set (a box of parameters, a range and a rate
of a time-varying coefficient, a gain cell). Checking its inequalities from its own
numbers shows it proves *its* statement; the container that uses it for a claim must
also check that this statement covers the claim: every claimed interval inside the
certificate's, every claimed rate at most the certificate's, every margin strictly
positive. These helpers return :class:`~robustyaw.analyses.verification.Check`
objects, so NaN, infinities and inverted intervals fail instead of passing or
raising.

Examples
--------
>>> covers("tau1", (0.001, 0.01), (0.001, 0.005)).passed
True
>>> covers("tau1", (0.002, 0.01), (0.001, 0.005)).passed
False
>>> at_least("a_rate", 0.0, 23.6).passed, positive("eps", -1e12).passed
(False, False)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from robustyaw.analyses.verification import Check

__all__ = ["covers", "covers_box", "at_least", "positive", "interval_ok"]


def _pair(iv) -> tuple[float, float]:
    try:
        lo, hi = iv
        return float(lo), float(hi)
    except (TypeError, ValueError):
        return math.nan, math.nan


def interval_ok(iv) -> bool:
    """True for a pair of finite numbers ``lo <= hi``."""
    lo, hi = _pair(iv)
    return math.isfinite(lo) and math.isfinite(hi) and lo <= hi


def covers(name: str, have, want) -> Check:
    """``have`` (the certificate's interval) contains ``want`` (the claim's).

    The value is ``max(have_lo - want_lo, want_hi - have_hi)`` (``<= 0`` passes);
    a non-finite or inverted interval on either side fails.
    """
    (a, b), (c, d) = _pair(have), _pair(want)
    ok = interval_ok((a, b)) and interval_ok((c, d)) and a <= c and d <= b
    value = max(a - c, d - b)
    if not math.isfinite(value):
        value = math.inf
    if not ok and value <= 0.0:
        value = math.inf        # an inverted interval: no containment to speak of
    return Check(f"{name}: certified [{a:.17g}, {b:.17g}] contains the claimed "
                 f"[{c:.17g}, {d:.17g}]", value, 0.0, bool(ok))


def covers_box(name: str, have: Sequence, want: Sequence,
               labels: Sequence[str] | None = None) -> list[Check]:
    """One :func:`covers` check per interval; a box of another dimension fails."""
    have, want = tuple(have), tuple(want)
    if len(have) != len(want):
        return [Check(f"{name}: the certificate has {len(have)} intervals, the claim "
                      f"{len(want)}", math.inf, 0.0, False)]
    labels = labels or [f"{name}[{i}]" for i in range(len(want))]
    return [covers(lab, h, w) for lab, h, w in zip(labels, have, want, strict=True)]


def at_least(name: str, have: float, want: float) -> Check:
    """``have >= want`` (the certificate's rate bound is at least the claimed one)."""
    have, want = float(have), float(want)
    ok = math.isfinite(have) and math.isfinite(want) and have >= want
    value = want - have if math.isfinite(want - have) else math.inf
    return Check(f"{name}: certified {have:.17g} >= claimed {want:.17g}",
                 value if ok or value > 0 else math.inf, 0.0, bool(ok))


def positive(name: str, x: float) -> Check:
    """``x > 0`` and finite (a margin that makes a strict inequality strict)."""
    x = float(x)
    ok = math.isfinite(x) and x > 0.0
    return Check(f"{name} > 0 (got {x:.6g})", -x if ok else math.inf, 0.0, bool(ok))

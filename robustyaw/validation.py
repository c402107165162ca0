"""Validation helpers used at public boundaries. Messages name the parameter in backticks."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from robustyaw.errors import ModelError, PolynomialError

MAX_ECHO = 80
"""Longest text (characters) an error message quotes from a user's value."""


def brief(value: object) -> str:
    """A short description of ``value`` for an error message (never the whole of a big one).

    Strings longer than :data:`MAX_ECHO` are cut and their length given; arrays and
    long sequences show their shape and a few values (numpy's summarisation);
    anything else shows its ``repr`` cut to :data:`MAX_ECHO` characters.

    Examples
    --------
    >>> brief(0.5)
    '0.5'
    >>> brief("x" * 10**6)[-27:]
    '(str of 1000000 characters)'
    >>> brief(list(range(10**6)))
    'list of shape (1000000,): [     0      1      2 ... 999997 999998 999999]'
    """
    if isinstance(value, (str, bytes)):
        if len(value) <= MAX_ECHO:
            return repr(value)
        return f"{value[:MAX_ECHO]!r}... ({type(value).__name__} of {len(value)} characters)"
    if isinstance(value, np.ndarray) or (
        isinstance(value, Sequence) and len(value) > 6
    ):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):
            arr = None
        if arr is not None and arr.dtype != object:
            text = np.array2string(arr, threshold=6, edgeitems=3, max_line_width=MAX_ECHO * 4)
            return f"{type(value).__name__} of shape {arr.shape}: {text}"
        return f"{type(value).__name__} of length {len(value)}"
    text = repr(value)
    return text if len(text) <= MAX_ECHO else text[:MAX_ECHO] + f"... ({len(text)} characters)"


def finite_float(value: object, name: str, exc: type[Exception] = ModelError) -> float:
    """Return ``value`` as a finite float or raise ``exc`` naming ``name``.

    Strings, bytes, booleans and ``None`` are refused even when ``float()`` would take
    them: a scenario value ``"0.1"`` or ``true`` is a typing mistake, not a number.
    """
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise exc(f"`{name}` must be a number, got {type(value).__name__} {brief(value)}")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise exc(f"`{name}` must be a number, got {brief(value)}") from None
    if not math.isfinite(x):
        raise exc(f"`{name}` must be finite, got {x!r}")
    return x


def positive_float(value: object, name: str, exc: type[Exception] = ModelError) -> float:
    """Return ``value`` as a finite float > 0 or raise ``exc`` naming ``name``."""
    x = finite_float(value, name, exc)
    if x <= 0.0:
        raise exc(f"`{name}` must be > 0, got {x!r}")
    return x


def interval(
    value: object,
    name: str,
    exc: type[Exception] = ModelError,
    *,
    positive: bool = False,
    allow_degenerate: bool = True,
) -> tuple[float, float]:
    """Validate a closed interval ``(lo, hi)`` with ``lo <= hi``.

    Raises ``exc`` naming ``name`` for a wrong shape, NaN/inf, an inverted interval
    (``lo > hi``), a degenerate one when ``allow_degenerate`` is false, or a
    non-positive bound when ``positive`` is true.
    """
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence | np.ndarray):
        raise exc(f"`{name}` must be an interval (lo, hi), got {brief(value)}")
    if len(value) != 2:
        raise exc(
            f"`{name}` must have exactly two bounds (lo, hi), got {len(value)}: {brief(value)}"
        )
    lo = finite_float(value[0], f"{name}[0]", exc)
    hi = finite_float(value[1], f"{name}[1]", exc)
    if lo > hi:
        raise exc(f"`{name}` is inverted: lower bound {lo!r} > upper bound {hi!r}")
    if not allow_degenerate and lo == hi:
        raise exc(f"`{name}` is empty (zero width): ({lo!r}, {hi!r})")
    if positive and lo <= 0.0:
        raise exc(f"`{name}` must be positive, got lower bound {lo!r}")
    return lo, hi


def json_fields(data: object, keys: Sequence[str], what: str,
                exc: type[Exception] = ModelError) -> dict:
    """Return ``data`` when it is a JSON object holding every key of ``keys``.

    Otherwise raise ``exc`` saying that ``what`` must be a JSON object, or naming the
    first missing field.
    """
    if not isinstance(data, dict):
        raise exc(f"{what} must be a JSON object, got {type(data).__name__}")
    for key in keys:
        if key not in data:
            raise exc(f"{what} field `{key}` is missing")
    return data


def coefficients(value: object, name: str, *, allow_batch: bool = False) -> np.ndarray:
    """Return polynomial coefficients (highest power first) as a read-only float array.

    Raises :class:`PolynomialError` for empty, non-real or non-finite input.
    """
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise PolynomialError(
            f"`{name}` must be an array of real coefficients, got {brief(value)}"
        ) from None
    if arr.ndim == 0 or arr.shape[-1] == 0:
        raise PolynomialError(f"`{name}` must hold at least one coefficient, got {brief(value)}")
    if arr.ndim > 1 and not allow_batch:
        raise PolynomialError(f"`{name}` must be one-dimensional, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise PolynomialError(
            f"`{name}` contains NaN or infinite coefficients: {brief(arr)}"
        )
    arr.setflags(write=False)
    return arr


def scalar_or_array(out: np.ndarray) -> np.ndarray | bool:
    """A 0-d boolean result as a Python ``bool``, any other as the array itself.

    Scalar queries of the public API (``region.contains(1.33, 0.2)``) answer ``True``
    or ``False``, not ``array(True)``.

    Examples
    --------
    >>> scalar_or_array(np.array(True)), scalar_or_array(np.array([True])).tolist()
    (True, [True])
    """
    out = np.asarray(out)
    return bool(out) if out.ndim == 0 else out

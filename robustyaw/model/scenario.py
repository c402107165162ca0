"""The analysis scenario: actuator intervals, burn window, gain window, vehicle data.

A :class:`Scenario` is plain data. It is read from and written to TOML (never
evaluated), validated on construction, and carries a :meth:`Scenario.digest` so a
report can state exactly which inputs produced it.

Conventions (SI units):

- ``tau1``, ``tau2`` (s) and ``zeta`` (-) are closed intervals ``(lo, hi)`` with
  ``0 < lo <= hi``. A zero-width interval (``lo == hi``) is allowed and means a
  parameter known exactly (a fixed steering machine).
- ``t`` (s) is the burn window ``(t0, t1)``, a *continuous* interval inside the
  vehicle's coefficient fit window. A zero-width window (``t0 == t1``) is allowed
  and means a single frozen instant.
- ``kp_range`` and ``kd_range`` are the gain window to map; they must have
  positive width.
- ``a_rel_error`` ``e`` in ``[0, 1)`` is a relative error on ``a_psidelta``; since
  ``a < 0`` its range ``[a_min, a_max]`` widens to ``[a_min (1 + e), a_max (1 - e)]``.

Inverted intervals, NaN, non-positive time constants or damping, unknown keys and
wrong types raise :class:`~robustyaw.errors.ScenarioError` naming the key.

References
----------
Source paper, sections 3-5 (reduced steering machine eq. 11, eq. 15 fit on
[0.3, 0.7] s); docs/model.md.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from robustyaw.errors import ModelError, ScenarioError
from robustyaw.model.enclosure import scaled_up, widened
from robustyaw.model.published import PAPER_BOX, PAPER_BURN, PAPER_GAIN_WINDOW
from robustyaw.model.vehicle import Vehicle
from robustyaw.validation import brief, finite_float, interval

if sys.version_info >= (3, 11):  # pragma: no cover - depends on the interpreter
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Scenario", "MAX_NAME_LENGTH", "MAX_FILE_BYTES", "MAX_COEFFICIENTS"]

MAX_NAME_LENGTH = 200
"""Longest scenario or vehicle name (characters); it is laid out in the report."""
MAX_FILE_BYTES = 1_000_000
"""Largest scenario file (bytes) :meth:`Scenario.from_toml` reads."""
MAX_COEFFICIENTS = 64
"""Most coefficients of one vehicle polynomial (``vehicle.coefficients.*``)."""

_INTERVAL_KEYS = ("tau1", "tau2", "zeta", "t", "kp_range", "kd_range")
_KEYS = (*_INTERVAL_KEYS, "a_rel_error", "name", "vehicle")
_VEHICLE_KEYS = ("coefficients", "fit_window", "psi0", "psi_rate0", "delta_limit", "name")


def _number(value: object, key: str) -> float:
    """A finite real number that is not a string or a bool."""
    return finite_float(value, key, ScenarioError)


def _reject_unknown(data: dict, allowed: tuple[str, ...], prefix: str = "") -> None:
    """Raise naming every key of ``data`` not in ``allowed`` (and listing the allowed ones)."""
    unknown = sorted((str(k) for k in set(data) - set(allowed)), key=len)
    if unknown:
        shown = ", ".join(f"`{prefix}{brief(k)[1:-1] if len(k) <= 80 else brief(k)}`"
                          for k in unknown[:10])
        more = f" and {len(unknown) - 10} more" if len(unknown) > 10 else ""
        raise ScenarioError(f"unknown key(s) {shown}{more}; allowed: {list(allowed)}")


def _text(value: object, key: str) -> str:
    """A string of at most :data:`MAX_NAME_LENGTH` characters."""
    if not isinstance(value, str):
        raise ScenarioError(f"`{key}` must be a string, got {type(value).__name__} {brief(value)}")
    if len(value) > MAX_NAME_LENGTH:
        raise ScenarioError(
            f"`{key}` is too long: at most {MAX_NAME_LENGTH} characters, got {len(value)}"
        )
    return value


def _interval(value: object, key: str, *, positive: bool, degenerate: bool) -> tuple[float, float]:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ScenarioError(f"`{key}` must be an interval [lo, hi], got {brief(value)}")
    if len(value) != 2:  # type: ignore[arg-type]
        raise ScenarioError(
            f"`{key}` must have exactly two bounds [lo, hi], got {len(value)}: {brief(value)}"  # type: ignore[arg-type]
        )
    lo = _number(value[0], f"{key}[0]")  # type: ignore[index]
    hi = _number(value[1], f"{key}[1]")  # type: ignore[index]
    return interval((lo, hi), key, ScenarioError, positive=positive, allow_degenerate=degenerate)


@dataclass(frozen=True)
class Scenario:
    """One robust-analysis problem for the yaw PD loop.

    Parameters
    ----------
    tau1, tau2 : (float, float)
        Steering-machine time-constant intervals (s), eq. (11).
    zeta : (float, float)
        Steering-machine damping-ratio interval (-).
    t : (float, float)
        Burn window (s), a continuous interval (zero width = one instant).
    kp_range, kd_range : (float, float)
        Gain window (Kp in 1, Kd in s).
    a_rel_error : float
        Relative error ``e`` on ``a_psidelta``, ``0 <= e < 1``.
    vehicle : Vehicle
        Time-varying coefficients; default the paper's eq. (15).
    name : str
        A label for reports.

    Examples
    --------
    >>> sc = Scenario.paper()
    >>> [round(x, 3) for x in sc.a_range]      # docs/model.md: [-2.791, -1.003]
    [-2.791, -1.003]
    >>> Scenario.from_dict(sc.to_dict()) == sc
    True
    """

    tau1: tuple[float, float]
    tau2: tuple[float, float]
    zeta: tuple[float, float]
    t: tuple[float, float]
    kp_range: tuple[float, float] = (0.0, 70.0)
    kd_range: tuple[float, float] = (0.0, 3.0)
    a_rel_error: float = 0.0
    vehicle: Vehicle = field(default_factory=Vehicle.paper)
    name: str = "custom scenario"

    def __post_init__(self) -> None:
        for key in ("tau1", "tau2", "zeta"):
            object.__setattr__(
                self, key, _interval(getattr(self, key), key, positive=True, degenerate=True)
            )
        t = _interval(self.t, "t", positive=False, degenerate=True)
        object.__setattr__(self, "t", t)
        for key in ("kp_range", "kd_range"):
            object.__setattr__(
                self, key, _interval(getattr(self, key), key, positive=False, degenerate=False)
            )
        e = _number(self.a_rel_error, "a_rel_error")
        if not 0.0 <= e < 1.0:
            raise ScenarioError(f"`a_rel_error` must be in [0, 1), got {e!r}")
        object.__setattr__(self, "a_rel_error", e)
        _text(self.name, "name")
        if not isinstance(self.vehicle, Vehicle):
            raise ScenarioError(f"`vehicle` must be a Vehicle, got {type(self.vehicle).__name__}")
        _text(self.vehicle.name, "vehicle.name")
        try:
            self.vehicle.check_window(t, "t")
        except ModelError as exc:
            raise ScenarioError(str(exc)) from None
        lo, hi = self.vehicle.coefficient_range("a_psidelta", t)
        if hi >= 0.0:
            raise ScenarioError(
                f"`t` = {t} s: a_psidelta must stay negative over the burn window "
                f"(control effectiveness), but reaches {hi!r}"
            )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def paper(cls) -> Scenario:
        """The embedded default problem (the source paper's vehicle and actuator box).

        tau1 in [0.001, 0.01] s, tau2 in [0.01, 0.03] s, zeta in [0.1, 0.4],
        t in [0.3, 0.7] s (continuous), Kp in [0, 70], Kd in [0, 3]
        (:mod:`robustyaw.model.published`).
        """
        (t1, t2, z), (kp, kd) = PAPER_BOX, PAPER_GAIN_WINDOW
        return cls(tau1=t1, tau2=t2, zeta=z, t=PAPER_BURN, kp_range=kp, kd_range=kd,
                   name="paper: Cyclone-4-like third stage, the paper's actuator box")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scenario:
        """Build a scenario from plain data (as read from TOML or JSON).

        Keys: ``tau1``, ``tau2``, ``zeta``, ``t`` (required), ``kp_range``,
        ``kd_range``, ``a_rel_error``, ``name``, ``vehicle`` (a table with any of
        ``coefficients``, ``fit_window``, ``psi0``, ``psi_rate0``, ``delta_limit``,
        ``name``; missing entries take the paper's values).
        """
        if not isinstance(data, dict):
            raise ScenarioError(f"`scenario` must be a table of keys, got {type(data).__name__}")
        _reject_unknown(data, _KEYS)
        missing = [k for k in ("tau1", "tau2", "zeta", "t") if k not in data]
        if missing:
            raise ScenarioError(f"missing key(s) {', '.join(f'`{k}`' for k in missing)}")
        kwargs: dict[str, Any] = {k: data[k] for k in _KEYS if k in data and k != "vehicle"}
        if "vehicle" in data:
            kwargs["vehicle"] = _vehicle_from_dict(data["vehicle"])
        return cls(**kwargs)

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read a scenario file (TOML data; nothing in it is executed).

        Raises
        ------
        ScenarioError
            For a file over :data:`MAX_FILE_BYTES` bytes (checked before parsing),
            invalid TOML, or invalid content.
        """
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
            if len(raw) > MAX_FILE_BYTES:
                size = Path(path).stat().st_size
                raise ScenarioError(
                    f"`path` {brief(str(path))}: scenario file too large: at most "
                    f"{MAX_FILE_BYTES} bytes, got {size}"
                )
        try:
            data = tomllib.loads(raw.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ScenarioError(
                f"`path` {brief(str(path))} is not valid TOML: {brief(str(exc))}"
            ) from None
        return cls.from_dict(data)

    # ------------------------------------------------------------------ serialisation
    def to_dict(self) -> dict[str, Any]:
        """JSON- and TOML-ready plain data; ``Scenario.from_dict`` inverts it."""
        v = self.vehicle
        return {
            "name": self.name,
            **{k: list(getattr(self, k)) for k in _INTERVAL_KEYS},
            "a_rel_error": self.a_rel_error,
            "vehicle": {
                "name": v.name,
                "fit_window": list(v.fit_window),
                "psi0": v.psi0,
                "psi_rate0": v.psi_rate0,
                "delta_limit": v.delta_limit,
                "coefficients": {k: list(c) for k, c in sorted(v.coefficients.items())},
            },
        }

    def to_toml(self, path: str | Path) -> None:
        """Write the scenario as TOML (round-trips through :meth:`from_toml`)."""
        import tomli_w

        with open(path, "wb") as fh:
            tomli_w.dump(self.to_dict(), fh)

    def digest(self) -> str:
        """SHA-256 hex digest of a canonical JSON serialisation (sorted keys, repr floats).

        Examples
        --------
        >>> Scenario.paper().digest() == Scenario.paper().digest()
        True
        >>> len(Scenario.paper().digest())
        64
        """
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    # ------------------------------------------------------------------ derived data
    @property
    def a_range(self) -> tuple[float, float]:
        """Exact range ``(a_min, a_max)`` of a_psidelta over the window, widened by ``e``.

        Both bounds are negative; ``a_min (1 + e) <= a <= a_max (1 - e)``.
        """
        lo, hi = self.vehicle.coefficient_range("a_psidelta", self.t)
        return widened(lo, hi, self.a_rel_error)         # outer bounds, rounded outward

    @property
    def b_range(self) -> tuple[float, float]:
        """Range of ``b = -a_psidelta > 0`` (the control effectiveness), ``(b_min, b_max)``."""
        lo, hi = self.a_range
        return -hi, -lo

    @property
    def a_rate_bound(self) -> float:
        """Bound on ``|d a_psidelta / dt|`` over the window (1/s^3), times ``1 + e``."""
        return scaled_up(self.vehicle.coefficient_rate_bound("a_psidelta", self.t),
                         1.0 + self.a_rel_error)

    @property
    def actuator_box(self) -> tuple[tuple[float, float], ...]:
        """``(tau1, tau2, zeta)`` intervals."""
        return (self.tau1, self.tau2, self.zeta)

    def summary(self) -> str:
        """One-paragraph description."""
        a0, a1 = self.a_range
        return (
            f"Scenario {self.name!r}: tau1 in {list(self.tau1)} s, tau2 in {list(self.tau2)} s, "
            f"zeta in {list(self.zeta)}, t in {list(self.t)} s (a_psidelta in "
            f"[{a0:.4g}, {a1:.4g}] 1/s^2, rel. error {self.a_rel_error:g}); gain window "
            f"Kp {list(self.kp_range)}, Kd {list(self.kd_range)} s; digest {self.digest()[:12]}"
        )


def _vehicle_from_dict(data: object) -> Vehicle:
    if not isinstance(data, dict):
        raise ScenarioError(f"`vehicle` must be a table, got {type(data).__name__}")
    _reject_unknown(data, _VEHICLE_KEYS, prefix="vehicle.")
    kwargs: dict[str, Any] = {}
    if "coefficients" in data:
        coeffs = data["coefficients"]
        if not isinstance(coeffs, dict):
            raise ScenarioError("`vehicle.coefficients` must be a table of arrays")
        clean = {}
        for k, c in coeffs.items():
            if isinstance(c, (str, bytes)) or not hasattr(c, "__len__"):
                raise ScenarioError(
                    f"`vehicle.coefficients.{brief(k)}` must be an array of numbers, "
                    f"got {brief(c)}")
            if len(c) > MAX_COEFFICIENTS:
                raise ScenarioError(
                    f"`vehicle.coefficients.{brief(k)}` is too long: at most "
                    f"{MAX_COEFFICIENTS} coefficients, got {len(c)}")
            clean[k] = tuple(_number(x, f"vehicle.coefficients.{k}[{i}]") for i, x in enumerate(c))
        kwargs["coefficients"] = clean
    if "fit_window" in data:
        kwargs["fit_window"] = _interval(
            data["fit_window"], "vehicle.fit_window", positive=False, degenerate=False
        )
    for key in ("psi0", "psi_rate0", "delta_limit"):
        if key in data:
            kwargs[key] = _number(data[key], f"vehicle.{key}")
    if "name" in data:
        kwargs["name"] = _text(data["name"], "vehicle.name")
    try:
        return Vehicle(**kwargs)
    except ModelError as exc:
        raise ScenarioError(f"`vehicle`: {exc}") from None

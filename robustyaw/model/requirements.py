"""What the engineer requires of the gains: the scenario's ``[requirements]`` table.

A :class:`Requirements` is plain data, validated on construction. Each field is one
requirement on the closed loop over the whole actuator box and the burn window; the
design (:mod:`robustyaw.design.recommend`) picks the gains that best meet them and the
report checks each one, pass or fail, with the member that is worst.

Fields (the TOML keys of ``[requirements]``; the suffix is the unit):

==============================  =========  ==============================================
key                             default    requirement
==============================  =========  ==============================================
``delta_limit_rad``             vehicle    peak ``|delta(t)|`` over the burn (rad); default
                                           the vehicle's ``delta_limit``
``delta_backoff_rad``           limit/10   margin kept from the limit: the design asks
                                           ``peak |delta| <= limit - backoff``
``delta_rate_limit_rad_per_s``  none       peak ``|delta'(t)|`` (rad/s)
``phase_margin_min_deg``        30         worst phase margin over the frozen family (deg)
``gain_margin_min_db``          6          worst upper gain margin (dB)
``disk_margin_min``             none       worst balanced disk margin ``alpha`` (-)
``damping_min``                 0.1        worst dominant yaw-mode damping ratio (-),
                                           certified at the checked gains
``psi_ratio_max``               none       attitude target ``|psi(t1)| / |psi(t0)|`` (-)
                                           at the end of the simulated span
==============================  =========  ==============================================

"none" means not required (0 has the same effect for the margins and the damping): the
figure is still computed and reported, but no gain pair is refused for it. The attitude
target is a ratio (dimensionless) so that it reads the same for any initial error: 0.5
asks that half of the initial yaw error be corrected by the end of the burn.

References
----------
Seiler, Packard and Gahinet, "An introduction to disk margins", IEEE Control Systems
Magazine 40(5), 2020 (disk margin alpha); docs/scenario.md.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from robustyaw.errors import ScenarioError
from robustyaw.validation import brief, finite_float

__all__ = ["Requirements", "REQUIREMENT_KEYS", "DEFAULT_BACKOFF_FRACTION"]

#: Default back-off from the deflection limit, as a fraction of the limit.
DEFAULT_BACKOFF_FRACTION = 0.10


@dataclass(frozen=True)
class Requirements:
    """The requirements of the ``[requirements]`` table (see the module docstring).

    Examples
    --------
    >>> r = Requirements()
    >>> r.phase_margin_min_deg, r.damping_min, r.delta_limit_rad is None
    (30.0, 0.1, True)
    >>> round(r.backoff(0.0873), 6)          # 10 % of the limit by default
    0.00873
    >>> Requirements.from_dict({"phase_margin_min_deg": -1})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    robustyaw.errors.ScenarioError: `requirements.phase_margin_min_deg` must be in [0, 180] ...
    """

    delta_limit_rad: float | None = None
    delta_backoff_rad: float | None = None
    delta_rate_limit_rad_per_s: float | None = None
    phase_margin_min_deg: float | None = 30.0
    gain_margin_min_db: float | None = 6.0
    disk_margin_min: float | None = None
    damping_min: float | None = 0.1
    psi_ratio_max: float | None = None

    def __post_init__(self) -> None:
        p = "requirements."
        for f in fields(self):
            v = getattr(self, f.name)
            if v is not None:
                object.__setattr__(self, f.name, finite_float(v, p + f.name, ScenarioError))
        checks = {
            "delta_limit_rad": (lambda x: x > 0, "> 0 rad"),
            "delta_backoff_rad": (lambda x: x >= 0, ">= 0 rad"),
            "delta_rate_limit_rad_per_s": (lambda x: x > 0, "> 0 rad/s"),
            "phase_margin_min_deg": (lambda x: 0 <= x <= 180, "in [0, 180] deg"),
            "gain_margin_min_db": (lambda x: x >= 0, ">= 0 dB"),
            "disk_margin_min": (lambda x: 0 <= x <= 2, "in [0, 2]"),
            "damping_min": (lambda x: 0 <= x <= 1, "in [0, 1]"),
            "psi_ratio_max": (lambda x: x > 0, "> 0"),
        }
        for key, (ok, text) in checks.items():
            v = getattr(self, key)
            if v is not None and not ok(v):
                raise ScenarioError(f"`{p}{key}` must be {text}, got {v!r}")
        lim, back = self.delta_limit_rad, self.delta_backoff_rad
        if lim is not None and back is not None and back >= lim:
            raise ScenarioError(f"`{p}delta_backoff_rad` must be below `{p}delta_limit_rad` = "
                                f"{lim!r}, got {back!r}")

    @classmethod
    def from_dict(cls, data: object) -> Requirements:
        """From the ``[requirements]`` table (unknown keys refused)."""
        if not isinstance(data, dict):
            raise ScenarioError(f"`requirements` must be a table, got {type(data).__name__}")
        unknown = sorted(str(k) for k in set(data) - set(REQUIREMENT_KEYS))
        if unknown:
            shown = ", ".join(f"`requirements.{brief(k)[1:-1]}`" for k in unknown[:10])
            raise ScenarioError(f"unknown key(s) {shown}; allowed: {list(REQUIREMENT_KEYS)}")
        return cls(**data)

    def to_dict(self) -> dict[str, Any]:
        """The stated requirements (``None`` fields omitted, so it round-trips via TOML)."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) is not None}

    def limit(self, vehicle_limit: float) -> float:
        """The deflection limit (rad): the stated one, else the vehicle's."""
        return float(vehicle_limit if self.delta_limit_rad is None else self.delta_limit_rad)

    def backoff(self, vehicle_limit: float) -> float:
        """The back-off (rad): the stated one, else 10 % of the limit."""
        lim = self.limit(vehicle_limit)
        b = DEFAULT_BACKOFF_FRACTION * lim if self.delta_backoff_rad is None \
            else self.delta_backoff_rad
        if b >= lim:
            raise ScenarioError(f"`requirements.delta_backoff_rad` = {b!r} must be below the "
                                f"deflection limit {lim!r} rad")
        return float(b)

    def gain_margin_min(self) -> float | None:
        """The gain-margin requirement as a ratio (``10 ** (dB / 20)``), or None."""
        g = self.gain_margin_min_db
        return None if g is None else float(10.0 ** (g / 20.0))

    def summary(self) -> str:
        """One line per stated requirement."""
        parts = [f"{k} = {v:g}" for k, v in self.to_dict().items()]
        return "requirements: " + (", ".join(parts) if parts else "none stated")


#: The keys of ``[requirements]``, in display order.
REQUIREMENT_KEYS = tuple(f.name for f in fields(Requirements))

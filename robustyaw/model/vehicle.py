"""The third stage's yaw-plane data: time-varying coefficients of the source paper.

All numbers live here, each with its source. SI units: seconds, radians.

References
----------
Source paper, section 4, eqs. (12)-(17) and the fitted polynomials eq. (15);
docs/model.md section 1 for the reading of the scan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.model.enclosure import derivative_bound, polynomial_range
from robustyaw.validation import finite_float, interval

__all__ = ["Vehicle", "PAPER_COEFFICIENTS"]

#: Eq. (15) of the paper, powers of t ascending (t in seconds), fitted on [0.3, 0.7] s.
#: a_zpsi and a_zdelta are printed with identical polynomials in the paper (and the
#: paper states a_zpsi(0.3) = a_zdelta(0.3) = -0.084); we keep them identical.
PAPER_COEFFICIENTS: dict[str, tuple[float, ...]] = {
    "a_zpsi": (-2.047, 19.027, -67.266, 103.296, -59.254),
    "a_zdelta": (-2.047, 19.027, -67.266, 103.296, -59.254),
    "a_psidelta": (-33.285, 299.319, -1003.0, 1437.0, -751.562),
    "F_z": (6.679e-3, -0.062, 0.218, -0.333, 0.19),
    "M_z": (0.216, -2.009, 6.912, -10.246, 5.594),
}


@dataclass(frozen=True)
class Vehicle:
    """Time-varying yaw-plane coefficients of a launch-vehicle stage.

    Model (paper eqs. 14, 17; aerodynamic terms neglected for the third stage)::

        z''   = a_zpsi(t) psi + a_zdelta(t) delta + F_z(t)
        psi'' = a_psidelta(t) delta + M_z(t)

    Parameters
    ----------
    coefficients : dict
        Polynomial coefficients in ascending powers of t (s) for the keys
        ``a_zpsi``, ``a_zdelta``, ``a_psidelta`` (1/s^2), ``F_z`` (m/s^2),
        ``M_z`` (rad/s^2).
    fit_window : (float, float)
        Interval of t (s) on which the polynomials were fitted: frozen-time analyses
        must stay inside it.
    psi0, psi_rate0 : float
        Initial yaw angle (rad) and rate (rad/s) of the paper's simulation (section 6:
        2.5 deg = 0.044 rad and 0.044 rad/s).
    delta_limit : float
        Engine deflection limit (rad), 5 deg.
    name : str
        A label for reports.

    Examples
    --------
    >>> v = Vehicle.paper()
    >>> round(v.a_psidelta(0.3), 3)      # published in section 5: -1.048
    -1.048
    """

    coefficients: dict[str, tuple[float, ...]] = field(
        default_factory=lambda: dict(PAPER_COEFFICIENTS)
    )
    fit_window: tuple[float, float] = (0.3, 0.7)
    psi0: float = 0.044
    psi_rate0: float = 0.044
    delta_limit: float = math.radians(5.0)
    name: str = "Cyclone-4-like third stage (paper eq. 15)"

    def __post_init__(self) -> None:
        keys = set(PAPER_COEFFICIENTS)
        got = set(self.coefficients)
        if got != keys:
            raise ModelError(
                f"`coefficients` must have exactly the keys {sorted(keys)}, got {sorted(got)}"
            )
        clean = {}
        for k, v in self.coefficients.items():
            vals = tuple(finite_float(x, f"coefficients[{k!r}]") for x in v)
            if not vals:
                raise ModelError(f"`coefficients[{k!r}]` must hold at least one coefficient")
            clean[k] = vals
        object.__setattr__(self, "coefficients", clean)
        object.__setattr__(self, "fit_window", interval(self.fit_window, "fit_window"))
        for name in ("psi0", "psi_rate0"):
            object.__setattr__(self, name, finite_float(getattr(self, name), name))
        if finite_float(self.delta_limit, "delta_limit") <= 0:
            raise ModelError(f"`delta_limit` must be > 0 rad, got {self.delta_limit!r}")

    @classmethod
    def paper(cls) -> Vehicle:
        """The paper's vehicle (eq. 15, section 6 initial values)."""
        return cls()

    def _eval(self, key: str, t: float | np.ndarray) -> float | np.ndarray:
        val = np.polynomial.polynomial.polyval(np.asarray(t, dtype=float), self.coefficients[key])
        return float(val) if np.ndim(val) == 0 else val

    def a_zpsi(self, t):  # noqa: D102 - documented in the class docstring
        return self._eval("a_zpsi", t)

    def a_zdelta(self, t):  # noqa: D102
        return self._eval("a_zdelta", t)

    def a_psidelta(self, t):  # noqa: D102
        return self._eval("a_psidelta", t)

    def F_z(self, t):  # noqa: D102, N802
        return self._eval("F_z", t)

    def M_z(self, t):  # noqa: D102, N802
        return self._eval("M_z", t)

    def coefficient_range(self, key: str, window: tuple[float, float]) -> tuple[float, float]:
        """Outer bounds (min, max) of a coefficient over a time window inside the fit.

        Outward-rounded floats holding the exact range, for the coefficients and the
        window ends read as floats or as the decimals they were written as
        (:func:`robustyaw.model.enclosure.polynomial_range`).

        Examples
        --------
        >>> lo, hi = Vehicle.paper().coefficient_range("a_psidelta", (0.3, 0.7))
        >>> round(lo, 3), round(hi, 3)
        (-2.791, -1.003)
        """
        if key not in self.coefficients:
            raise ModelError(f"`key` must be one of {sorted(self.coefficients)}, got {key!r}")
        t0, t1 = self.check_window(window)
        return polynomial_range(self.coefficients[key], (t0, t1))

    def coefficient_rate_bound(self, key: str, window: tuple[float, float]) -> float:
        """Outer bound of max |d coefficient / dt| over a time window (1/s^3 for
        a_psidelta), rounded up (:func:`robustyaw.model.enclosure.derivative_bound`)."""
        if key not in self.coefficients:
            raise ModelError(f"`key` must be one of {sorted(self.coefficients)}, got {key!r}")
        t0, t1 = self.check_window(window)
        return derivative_bound(self.coefficients[key], (t0, t1))

    def check_window(
        self, window: tuple[float, float], name: str = "window"
    ) -> tuple[float, float]:
        """Validate that ``window`` is an interval inside :attr:`fit_window`."""
        t0, t1 = interval(window, name)
        f0, f1 = self.fit_window
        if t0 < f0 - 1e-12 or t1 > f1 + 1e-12:
            raise ModelError(
                f"`{name}` = ({t0}, {t1}) s leaves the coefficient fit window ({f0}, {f1}) s"
            )
        return t0, t1

"""One simulation run of the yaw plane (:class:`SimulationResult`), its state names and
the engine-limit label of the time-domain figures."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["STATES", "SimulationResult", "limit_label"]

STATES = ("z", "z_rate", "psi", "psi_rate", "delta", "delta_rate", "delta_acc")


def limit_label(delta_limit: float) -> str:
    """The legend of the engine-limit lines, from the limit itself.

    Examples
    --------
    >>> limit_label(0.1222)
    'engine limit +-7 deg'
    """
    return f"engine limit +-{np.degrees(delta_limit):.3g} deg"



@dataclass(frozen=True)
class SimulationResult:
    """One time-varying simulation run (paper eq. 20).

    Attributes
    ----------
    t : numpy.ndarray
        Time (s).
    x : numpy.ndarray, shape (7, n)
        States (z, z', psi, psi', delta, delta', delta'') in SI units (m, rad, s).
    params : dict
        kp, kd, tau1, tau2, zeta and the integrator settings.
    delta_limit : float
        Engine limit (rad) drawn on the plots.

    The span is ``(t[0], t[-1])`` (:attr:`t_span`).
    """

    t: np.ndarray
    x: np.ndarray
    params: dict[str, Any]
    delta_limit: float

    def __getattr__(self, name: str):
        if name in STATES:
            return self.x[STATES.index(name)]
        raise AttributeError(name)

    @property
    def t_span(self) -> tuple[float, float]:
        """Simulated span (s)."""
        return (float(self.t[0]), float(self.t[-1]))

    @property
    def delta_min(self) -> float:
        """Smallest engine deflection (rad)."""
        return float(self.x[4].min())

    @property
    def delta_max(self) -> float:
        """Largest engine deflection (rad)."""
        return float(self.x[4].max())

    @property
    def within_limit(self) -> bool:
        """True when |delta| stayed within the engine limit."""
        return float(np.abs(self.x[4]).max()) <= self.delta_limit

    def summary(self) -> str:
        """Short account of the run."""
        return (f"delta in [{self.delta_min:.4f}, {self.delta_max:.4f}] rad "
                f"(limit +-{self.delta_limit:.4f}); psi(end) = {self.x[2, -1]:.4g} rad, "
                f"psi'(end) = {self.x[3, -1]:.4g} rad/s")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary numbers."""
        return {
            "params": dict(self.params),
            "t_span_s": list(self.t_span),
            "delta_min": self.delta_min,
            "delta_max": self.delta_max,
            "delta_limit": self.delta_limit,
            "within_limit": self.within_limit,
            "psi_final": float(self.x[2, -1]),
            "psi_rate_final": float(self.x[3, -1]),
            "z_final": float(self.x[0, -1]),
        }

    def plot(self, fig=None):
        """Plot psi, psi', delta (with the engine limit) and z; returns the Figure."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(9, 6.5))
        axes = fig.subplots(2, 2, sharex=True)
        specs = [(2, "psi [rad]", "yaw angle"), (3, "psi' [rad/s]", "yaw rate"),
                 (4, "delta [rad]", "engine deflection"), (0, "z [m]", "lateral displacement")]
        for ax, (i, label, title) in zip(axes.flat, specs, strict=True):
            ax.plot(self.t, self.x[i], lw=1.5)
            ax.set_ylabel(label)
            ax.set_title(title, fontsize=10)
            ax.grid(alpha=0.3)
            if i == 4:
                for s in (1, -1):
                    ax.axhline(s * self.delta_limit, color="C3", ls="--", lw=1,
                               label=limit_label(self.delta_limit) if s == 1 else None)
                ax.legend(loc="best", fontsize=8)
        for ax in axes[1]:
            ax.set_xlabel("t [s]")
        p = self.params
        fig.suptitle(f"Time-varying simulation, Kp={p['kp']:.3g}, Kd={p['kd']:.3g}, "
                     f"tau1={p['tau1']:.3g} s, tau2={p['tau2']:.3g} s, zeta={p['zeta']:.3g}",
                     fontsize=10)
        fig.tight_layout()
        return fig

"""Monte Carlo verification by time-varying simulation over the steering-machine box.

Sampled evidence, never a proof: a Monte Carlo run can find a bad actuator but cannot
show that none exists. The box corners are always included.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.sim.delayed import loop_delay_of
from robustyaw.sim.integrate import STATES, limit_label, simulate_batch
from robustyaw.validation import interval

__all__ = ["MonteCarloResult", "monte_carlo", "box_draws"]


def box_draws(tau1, tau2, zeta, n: int, seed: int = 0) -> np.ndarray:
    """``n`` actuator samples (tau1, tau2, zeta): the 8 box corners first, then uniform draws.

    Examples
    --------
    >>> d = box_draws((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), 20, seed=1)
    >>> d.shape, bool((d[:8] == [0.001, 0.01, 0.1]).all(axis=1).any())
    ((20, 3), True)
    """
    boxes = [interval(b, name, ModelError, positive=True)
             for b, name in ((tau1, "tau1"), (tau2, "tau2"), (zeta, "zeta"))]
    if int(n) < 8:
        raise ModelError(f"`n` must be >= 8 so that the 8 box corners are included, got {n}")
    corners = np.array(list(itertools.product(*boxes)), dtype=float)
    rng = np.random.default_rng(seed)
    lo = np.array([b[0] for b in boxes])
    hi = np.array([b[1] for b in boxes])
    rand = lo + rng.random((int(n) - 8, 3)) * (hi - lo)
    return np.vstack([corners, rand])


@dataclass(frozen=True)
class MonteCarloResult:
    """Envelope of many time-varying runs for one gain pair (sampled evidence).

    Attributes
    ----------
    t : numpy.ndarray
        Time grid (s).
    lower, upper : numpy.ndarray, shape (7, n_t)
        Pointwise envelope of the states (z, z', psi, psi', delta, delta', delta'').
    delta_abs_max_per_run : numpy.ndarray, shape (n_runs,)
        max_t |delta| of each run (rad).
    samples : numpy.ndarray, shape (n_runs, 3)
        (tau1, tau2, zeta) of each run; the first 8 are the box corners.
    kp, kd : float
    delta_limit : float
    seed : int
    delta_rate_abs_max_per_run : numpy.ndarray, shape (n_runs,)
        max_t |delta'| of each run (rad/s).

    The simulated span is :attr:`t_span` (the scenario's ``simulation_span``).
    """

    t: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    delta_abs_max_per_run: np.ndarray
    psi_abs_final_per_run: np.ndarray
    samples: np.ndarray
    kp: float
    kd: float
    delta_limit: float
    seed: int
    info: dict[str, Any]
    delta_rate_abs_max_per_run: np.ndarray | None = None

    @property
    def t_span(self) -> tuple[float, float]:
        """Simulated span (s)."""
        return (float(self.t[0]), float(self.t[-1]))

    @property
    def delta_abs_max(self) -> float:
        """Worst engine deflection over all runs (rad)."""
        return float(self.delta_abs_max_per_run.max())

    @property
    def worst_index(self) -> int:
        """Index of the run with the largest |delta|."""
        return int(np.argmax(self.delta_abs_max_per_run))

    @property
    def worst_params(self) -> dict[str, float]:
        """(tau1, tau2, zeta) of the worst run."""
        t1, t2, z = self.samples[self.worst_index]
        return {"tau1": float(t1), "tau2": float(t2), "zeta": float(z)}

    @property
    def fraction_within_limit(self) -> float:
        """Share of runs with |delta| <= limit throughout."""
        return float(np.mean(self.delta_abs_max_per_run <= self.delta_limit))

    def summary(self) -> str:
        """Short account."""
        return (f"Monte Carlo ({len(self.samples)} runs, seed {self.seed}, corners included), "
                f"Kp={self.kp:.4g}, Kd={self.kd:.4g}: max|delta| = {self.delta_abs_max:.4f} rad "
                f"(limit {self.delta_limit:.4f}); {100 * self.fraction_within_limit:.1f} % of "
                f"runs within the limit; worst actuator {self.worst_params} [sampled evidence]")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready numbers."""
        return {
            "kind": "sampled evidence (Monte Carlo, time-varying simulation)",
            "n_runs": int(len(self.samples)),
            "seed": self.seed,
            "corners_included": True,
            "kp": self.kp,
            "kd": self.kd,
            "delta_abs_max": self.delta_abs_max,
            "delta_limit": self.delta_limit,
            "fraction_within_limit": self.fraction_within_limit,
            "worst_params": self.worst_params,
            "psi_abs_final_max": float(self.psi_abs_final_per_run.max()),
            "t_span_s": list(self.t_span),
            **{k: v for k, v in self.info.items() if isinstance(v, (int, float, str, bool))},
        }

    def plot(self, fig=None):
        """Envelope of psi, psi' and delta (engine limit drawn); returns the Figure."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(10, 3.6))
        axes = fig.subplots(1, 3)
        for ax, i, label in zip(axes, (2, 3, 4), ("psi [rad]", "psi' [rad/s]", "delta [rad]"),
                                strict=True):
            ax.fill_between(self.t, self.lower[i], self.upper[i], alpha=0.35,
                            label=f"envelope of {len(self.samples)} runs")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            if STATES[i] == "delta":
                for s in (1, -1):
                    ax.axhline(s * self.delta_limit, color="C3", ls="--", lw=1,
                               label=limit_label(self.delta_limit) if s == 1 else None)
            ax.legend(fontsize=7, loc="best")
        t0, t1 = self.t_span
        fig.suptitle(f"Monte Carlo envelope over the actuator box (sampled evidence), "
                     f"Kp={self.kp:.3g}, Kd={self.kd:.3g}, t in [{t0:g}, {t1:g}] s",
                     fontsize=10)
        fig.tight_layout()
        return fig


def monte_carlo(
    kp: float,
    kd: float,
    scenario,
    *,
    n: int = 1000,
    seed: int = 0,
    dt: float = 1e-4,
    progress=None,
) -> MonteCarloResult:
    """Monte Carlo of the time-varying model (eq. 20) over the scenario's actuator box.

    Parameters
    ----------
    kp, kd : float
        Gain pair.
    scenario : Scenario
        Supplies the box (``tau1``, ``tau2``, ``zeta``), the vehicle (its initial state
        applied at the span's start), the span (``simulation_span``: the burn window
        unless the scenario states another), the deflection limit and, with a
        ``loop_delay``, the worst latency (its upper end: the command applied that late).
    n : int
        Number of runs, box corners included (>= 8).
    seed : int
        Seed of the uniform draws.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> mc = monte_carlo(1.33, 0.2, Scenario.paper(), n=8, dt=5e-4)
    >>> mc.samples.shape, mc.t_span
    ((8, 3), (0.3, 0.7))
    """
    t0, t1 = scenario.simulation_span
    draws = box_draws(scenario.tau1, scenario.tau2, scenario.zeta, n, seed)
    sim = simulate_batch(kp, kd, draws[:, 0], draws[:, 1], draws[:, 2],
                         vehicle=scenario.vehicle, t0=t0, t_final=t1, dt=dt,
                         progress=progress, loop_delay=loop_delay_of(scenario))
    x = sim.x
    return MonteCarloResult(
        t=sim.t,
        lower=x.min(axis=0),
        upper=x.max(axis=0),
        delta_abs_max_per_run=np.abs(x[:, 4, :]).max(axis=1),
        psi_abs_final_per_run=np.abs(x[:, 2, -1]),
        samples=draws,
        kp=float(kp),
        kd=float(kd),
        delta_limit=float(scenario.delta_limit),
        seed=int(seed),
        info={"integrator": sim.info["integrator"], "dt": sim.info["dt"],
              "loop_delay_s": sim.info["loop_delay"]},
        delta_rate_abs_max_per_run=np.abs(x[:, 5, :]).max(axis=1),
    )

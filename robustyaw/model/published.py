"""Numbers published in the source paper that robustyaw uses as defaults (one place).

See ``docs/model.md`` for the paper, its equations and how unreadable values of the
scan were inferred.
"""

from __future__ import annotations

__all__ = ["PAPER_GAINS", "PAPER_ACTUATOR", "PAPER_BOX", "PAPER_BURN", "PAPER_GAIN_WINDOW",
           "ENGINE_LIMIT_RAD", "PAPER_INITIAL_STATE"]

#: The paper's chosen PD gains (section 6): Kp = 1.33 (-), Kd = 0.2 s.
PAPER_GAINS: tuple[float, float] = (1.33, 0.2)
#: The actuator the gains were chosen for (section 6): tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4.
PAPER_ACTUATOR: tuple[float, float, float] = (0.001, 0.02, 0.4)
#: Steering-machine box of the default scenario: tau1 (s), tau2 (s), zeta (-).
PAPER_BOX: tuple[tuple[float, float], ...] = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))
#: Burn window of the fitted coefficient polynomials (eq. 15), s.
PAPER_BURN: tuple[float, float] = (0.3, 0.7)
#: Default gain window: Kp (-), Kd (s).
PAPER_GAIN_WINDOW: tuple[tuple[float, float], tuple[float, float]] = ((0.0, 70.0), (0.0, 3.0))
#: Engine deflection limit |delta| <= 5 deg, in rad.
ENGINE_LIMIT_RAD: float = 0.0873
#: Initial state of the paper's simulation (eq. 20): psi = 2.5 deg = 0.044 rad,
#: psi' = 0.044 rad/s, z = z' = 0, delta and its derivatives 0.
PAPER_INITIAL_STATE: dict[str, float] = {"psi": 0.044, "psi_rate": 0.044}

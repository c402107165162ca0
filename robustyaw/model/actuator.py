"""Steering-machine (electro-hydraulic actuator) models: detailed 6th order and reduced 3rd order.

References
----------
Source paper, section 3: eqs. (1)-(6) and Table 1 (detailed model), eqs. (8)-(9)
(characteristic equation), eqs. (10)-(11) (reduced model);
docs/model.md section 4 for the decoding of the damaged Table 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.validation import finite_float, positive_float

if TYPE_CHECKING:  # python-control is imported where it is used (it is slow to import)
    import control

__all__ = ["DetailedSteeringMachine", "ReducedSteeringMachine", "PUBLISHED_ROOTS"]

#: Characteristic roots printed in the paper (section 3, after eq. 9), in 1/s.
PUBLISHED_ROOTS = {
    "open_loop": [
        complex(-388.889, 1621.0),
        complex(-388.889, -1621.0),
        complex(-100.014, -0.027),
        complex(-99.986, 0.027),
        complex(-10.0, 99.499),
        complex(-10.0, -99.499),
    ],
    "closed_loop": [
        complex(-388.889, 1621.0),
        complex(-388.889, -1621.0),
        complex(-102.387, 0.0),
        complex(-97.615, 0.0),
        complex(-9.999, 99.527),
        complex(-9.999, -99.527),
    ],
}


@dataclass(frozen=True)
class DetailedSteeringMachine:
    """Detailed electro-hydraulic steering machine (paper eqs. 1-6, Table 1).

    Blocks, from voltage ``u`` (V) to piston displacement ``y`` (m, equal to the
    engine angle in rad with the 1 m lever ``r'``)::

        T1 I' + I = k1 u                      RL circuit            (eq. 1)
        m1 h'' + b1 h' + C1 h = k2 I          steel rod (flapper)   (eqs. 2-3)
        T3 x' + x = h                         piston spool          (eq. 4)
        m4 y'' + b4 y' + C4 y = A4 k4 x       actuator piston       (eqs. 5-6)

    Closed loop (section 3): ``u = U + feedback_sign * ks * y``.

    Parameters
    ----------
    T1 : float
        RL time constant L/R (s). Table 1: 0.01 s.
    k1 : float
        Circuit gain 1/R (1/Ohm). Table 1: 0.005.
    m1, b1, C1, k2 : float
        Rod mass (kg), damping (kg/s), stiffness (N/m), force gain (N/A).
        Table 1: b1 = 3.5, C1 = 12500, k2 = 12.5. ``m1 = 4.5e-3`` kg is
        **inferred** (the scan prints "4500kg"; b1/(2 m1) = 388.889 reproduces the
        published roots -388.889 +- 1621i).
    T3 : float
        Spool time constant (s). **Inferred** 0.01 s: the published double root near
        -100 needs 1/T3 = 1/T1.
    m4, b4, C4, A4 : float
        Piston mass (kg), damping (kg/s), stiffness (N/m), area (m^2). Table 1:
        m4 = 1, C4 = 1e4, A4 = 1e-4. ``b4 = 20`` kg/s is **inferred** from the
        published roots -10 +- 99.499i (b4/(2 m4) = 10).
    k4 : float
        Flow gain (N/m^3 per m of spool travel). The scan's "2000" gives a normalised
        loop gain k1*ks*K2*K4 = 2e-7, which leaves the closed-loop roots unmoved; the
        published closed-loop roots need 1e-3, i.e. ``k4 = 1e7`` (**inferred**, the
        default).
    ks : float
        Position feedback gain (V/m). Table 1: 2e3.
    feedback_sign : {+1, -1}
        +1 (default, **inferred**) closes the loop as the scan writes it, positive at
        DC; this is the sign that splits the double root near -100 into two real
        roots as published. -1 is ordinary negative feedback.
    U : float
        Step amplitude (V) of the paper's open-loop experiment: 20 V.

    Notes
    -----
    With the defaults the closed-loop characteristic polynomial in normalised form is
    ``(T1 s + 1)(T2^2 s^2 + T2' s + 1)(T3 s + 1)(T4^2 s^2 + 2 zeta4 T4 s + 1) - 1e-3``.
    Its roots are -388.889 +- 1620.66i, -102.359, -97.585, -10.028 +- 99.502i; the
    paper prints -388.889 +- 1621i, -102.387, -97.615, -9.999 +- 99.527i. The
    split of the double root (+-2.39) agrees to 0.03 %, the lightly damped piston pair
    differs by 0.03 % of its magnitude but moves in the opposite direction (real part
    -10.028 vs -9.999). No single real loop gain reproduces all printed digits: the
    paper's roots come from its own state-space realisation and root finder (its
    open-loop double root is already split by 0.027i numerically), so we reproduce the
    structure and report the differences instead of tuning the model to them.

    Examples
    --------
    >>> sm = DetailedSteeringMachine()
    >>> np.round(np.sort_complex(sm.open_loop_roots())[:2], 2)
    array([-388.89-1620.66j, -388.89+1620.66j])
    """

    T1: float = 0.01
    k1: float = 0.005
    m1: float = 4.5e-3
    b1: float = 3.5
    C1: float = 12500.0
    k2: float = 12.5
    T3: float = 0.01
    m4: float = 1.0
    b4: float = 20.0
    C4: float = 1e4
    A4: float = 1e-4
    k4: float = 1e7
    ks: float = 2e3
    feedback_sign: int = 1
    U: float = 20.0

    def __post_init__(self) -> None:
        for name in ("T1", "k1", "m1", "b1", "C1", "k2", "T3", "m4", "b4", "C4", "A4", "k4"):
            object.__setattr__(self, name, positive_float(getattr(self, name), name))
        object.__setattr__(self, "ks", finite_float(self.ks, "ks"))
        object.__setattr__(self, "U", finite_float(self.U, "U"))
        if self.feedback_sign not in (1, -1):
            raise ModelError(f"`feedback_sign` must be +1 or -1, got {self.feedback_sign!r}")

    # derived constants (Table 1 normalisation, eqs. 3 and 6)
    @property
    def T2(self) -> float:
        """Rod time constant sqrt(m1/C1) (s)."""
        return math.sqrt(self.m1 / self.C1)

    @property
    def T2p(self) -> float:
        """Rod damping time b1/C1 (s)."""
        return self.b1 / self.C1

    @property
    def K2(self) -> float:
        """Rod gain k2/C1 (m/A)."""
        return self.k2 / self.C1

    @property
    def T4(self) -> float:
        """Piston time constant sqrt(m4/C4) (s)."""
        return math.sqrt(self.m4 / self.C4)

    @property
    def zeta4(self) -> float:
        """Piston damping ratio b4/(2 sqrt(m4 C4))."""
        return self.b4 / (2.0 * math.sqrt(self.m4 * self.C4))

    @property
    def K4(self) -> float:
        """Piston gain A4 k4 / C4."""
        return self.A4 * self.k4 / self.C4

    @property
    def loop_gain(self) -> float:
        """Normalised loop term L in ``N(s) + L = 0``: ``-feedback_sign * k1 ks K2 K4``."""
        return -self.feedback_sign * self.k1 * self.ks * self.K2 * self.K4

    def normalised_denominator(self) -> np.ndarray:
        """N(s) = (T1 s+1)(T2^2 s^2+T2' s+1)(T3 s+1)(T4^2 s^2+2 zeta4 T4 s+1), highest first."""
        n = np.polymul([self.T1, 1.0], [self.T2**2, self.T2p, 1.0])
        n = np.polymul(n, [self.T3, 1.0])
        return np.polymul(n, [self.T4**2, 2 * self.zeta4 * self.T4, 1.0])

    def open_loop_roots(self) -> np.ndarray:
        """Roots of the open-loop characteristic equation N(s) = 0 (eq. 8), 1/s."""
        return np.roots(self.normalised_denominator())

    def closed_loop_roots(self) -> np.ndarray:
        """Roots of N(s) + L = 0 (eq. 9), 1/s."""
        n = self.normalised_denominator().copy()
        n[-1] += self.loop_gain
        return np.roots(n)

    def state_space(self, closed_loop: bool = False) -> control.StateSpace:
        """State space with state (I, h, h', x, y, y'), input u (or U) in V, output y in m."""
        A = np.zeros((6, 6))
        B = np.zeros((6, 1))
        A[0, 0] = -1.0 / self.T1
        B[0, 0] = self.k1 / self.T1
        A[1, 2] = 1.0
        A[2, :3] = [self.k2 / self.m1, -self.C1 / self.m1, -self.b1 / self.m1]
        A[3, 1] = 1.0 / self.T3
        A[3, 3] = -1.0 / self.T3
        A[4, 5] = 1.0
        A[5, 3:] = [self.A4 * self.k4 / self.m4, -self.C4 / self.m4, -self.b4 / self.m4]
        C = np.zeros((1, 6))
        C[0, 4] = 1.0
        if closed_loop:
            A = A + self.feedback_sign * self.ks * B @ C
        import control

        return control.ss(A, B, C, np.zeros((1, 1)))

    def step_response(self, closed_loop: bool = False, t_final: float = 0.5, n: int = 2001):
        """Response of y (m) to the paper's U-volt step (Figs. 7-8)."""
        t = np.linspace(0.0, t_final, n)
        import control

        return control.step_response(self.U * self.state_space(closed_loop), T=t)

    def reduced(self) -> ReducedSteeringMachine:
        """The 3rd-order model obtained by dropping the rod and spool stages (eq. 11)."""
        return ReducedSteeringMachine(self.T1, self.T4, self.zeta4)

    def approximation_error(self, bandwidth: float, n: int = 2000) -> dict[str, float]:
        """Frequency-response error of :meth:`reduced` against the unit-DC-gain detailed chain.

        Compares ``1/N(jw)`` with the reduced ``1/D(jw)`` for ``w`` in ``(0, bandwidth]``
        rad/s and returns the largest relative magnitude error and phase error (deg).
        """
        bw = positive_float(bandwidth, "bandwidth")
        w = np.linspace(bw / n, bw, n)
        gd = 1.0 / np.polyval(self.normalised_denominator(), 1j * w)
        gr = 1.0 / np.polyval(self.reduced().denominator(), 1j * w)
        rel = np.abs(gd - gr) / np.abs(gr)
        ph = np.degrees(np.abs(np.angle(gd / gr)))
        return {"bandwidth": bw, "max_relative_error": float(rel.max()),
                "max_phase_error_deg": float(ph.max())}


@dataclass(frozen=True)
class ReducedSteeringMachine:
    """Reduced 3rd-order steering machine (paper eq. 11), unit DC gain::

        (tau1 s + 1)(tau2^2 s^2 + 2 zeta tau2 s + 1) delta = u_c

    Parameters
    ----------
    tau1, tau2 : float
        Time constants (s), > 0.
    zeta : float
        Damping ratio of the second-order factor, > 0.

    Examples
    --------
    >>> ReducedSteeringMachine(0.01, 0.01, 0.1).denominator()
    array([1.0e-06, 1.2e-04, 1.2e-02, 1.0e+00])
    """

    tau1: float
    tau2: float
    zeta: float

    def __post_init__(self) -> None:
        for name in ("tau1", "tau2", "zeta"):
            object.__setattr__(self, name, positive_float(getattr(self, name), name))

    def denominator(self) -> np.ndarray:
        """D(s) = tau1 tau2^2 s^3 + (2 zeta tau1 tau2 + tau2^2) s^2 + (tau1 + 2 zeta tau2) s + 1."""
        t1, t2, z = self.tau1, self.tau2, self.zeta
        return np.array([t1 * t2**2, 2 * z * t1 * t2 + t2**2, t1 + 2 * z * t2, 1.0])

    def transfer_function(self) -> control.TransferFunction:
        """delta(s)/u_c(s) = 1/D(s)."""
        import control

        return control.tf([1.0], self.denominator())

    def poles(self) -> np.ndarray:
        """Poles of 1/D(s), 1/s."""
        return np.roots(self.denominator())

"""Polytopic embedding of the closed yaw/steering-machine loop for LMI analyses.

Cascade realisation of the loop (paper eqs. 11, 14, 17), state
``x = (psi, psi', delta, delta', e)``::

    u_c = Kp psi + Kd psi'
    tau1 e' + e = u_c                                  (first-order stage)
    tau2^2 delta'' + 2 zeta tau2 delta' + delta = e    (second-order stage)
    psi'' = a delta,   a = a_psidelta(t) < 0

Its state matrix is affine in the derived parameters

    theta = (1/tau1, 1/tau2^2, 2 zeta/tau2, a):   A(theta) = A0 + sum_i theta_i A_i,

so the box of theta that contains the scenario gives a polytope of 16 vertex
matrices. It is the same closed loop as :func:`robustyaw.family.frozen.closed_loop_matrix`
(a different realisation: the eigenvalues are the roots of
``s^2 D(s) - a (Kp + Kd s)``).

Over-bounding: ``1/tau2^2`` and ``2 zeta/tau2`` are treated as independent, so the
theta box also contains second-order stages that no (tau2, zeta) in the scenario
produces (e.g. ``1/tau2^2 = 1e4`` with ``2 zeta/tau2 = 6.7``: natural frequency
100 rad/s with damping 0.033, below the scenario's 0.1). Subdividing the actuator
box shrinks this gap (:func:`robustyaw.timevarying.certify.time_varying_certificate`).
``1/tau1`` and ``a`` enter exactly.

The entries span 1 to 1e4 (``1/tau2^2``), which makes LMI solvers fail; the
embedding therefore provides a diagonal balancing ``T`` computed on the box's
centre member, and :meth:`YawEmbedding.scaled_terms` returns ``T^-1 A_i T``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from robustyaw.errors import ModelError
from robustyaw.validation import finite_float, interval

__all__ = [
    "THETA_NAMES",
    "CASCADE_STATES",
    "OVERBOUNDING",
    "cascade_terms",
    "cascade_matrix",
    "theta_of",
    "theta_box",
    "YawEmbedding",
]

THETA_NAMES = ("1/tau1", "1/tau2^2", "2 zeta/tau2", "a")
CASCADE_STATES = ("psi", "psi_rate", "delta", "delta_rate", "e")
OVERBOUNDING = (
    "1/tau2^2 and 2 zeta/tau2 are bounded independently (a box in theta), so the "
    "polytope contains second-order actuator stages outside the (tau2, zeta) box"
)


def cascade_terms(kp: float, kd: float) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """``A0`` and ``(A1, A2, A3, A4)`` of ``A(theta) = A0 + sum theta_i A_i``.

    ``theta = (1/tau1, 1/tau2^2, 2 zeta/tau2, a)``; state ``(psi, psi', delta, delta', e)``.

    Examples
    --------
    >>> A0, terms = cascade_terms(1.33, 0.2)
    >>> terms[0][4].tolist()  # e' = (Kp psi + Kd psi' - e) / tau1
    [1.33, 0.2, 0.0, 0.0, -1.0]
    """
    kp = finite_float(kp, "kp")
    kd = finite_float(kd, "kd")
    A0 = np.zeros((5, 5))
    A0[0, 1] = 1.0
    A0[2, 3] = 1.0
    A1 = np.zeros((5, 5))
    A1[4, 0], A1[4, 1], A1[4, 4] = kp, kd, -1.0
    A2 = np.zeros((5, 5))
    A2[3, 4], A2[3, 2] = 1.0, -1.0
    A3 = np.zeros((5, 5))
    A3[3, 3] = -1.0
    A4 = np.zeros((5, 5))
    A4[1, 2] = 1.0
    return A0, (A1, A2, A3, A4)


def theta_of(tau1, tau2, zeta, a) -> np.ndarray:
    """Derived parameters ``(1/tau1, 1/tau2^2, 2 zeta/tau2, a)``, shape ``(..., 4)``."""
    tau1, tau2, zeta, a = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                for x in (tau1, tau2, zeta, a)))
    if np.any(tau1 <= 0) or np.any(tau2 <= 0) or np.any(zeta <= 0):
        raise ModelError("`tau1`, `tau2` and `zeta` must be > 0")
    return np.stack([1.0 / tau1, 1.0 / tau2**2, 2.0 * zeta / tau2, a], axis=-1)


def cascade_matrix(tau1, tau2, zeta, a, kp: float, kd: float) -> np.ndarray:
    """Cascade-realisation state matrix at physical parameters, shape ``(..., 5, 5)``.

    Examples
    --------
    >>> A = cascade_matrix(0.001, 0.02, 0.4, -1.4, 5.0, 1.0)
    >>> bool(np.all(np.linalg.eigvals(A).real < 0))
    True
    """
    A0, terms = cascade_terms(kp, kd)
    th = theta_of(tau1, tau2, zeta, a)
    return A0 + np.einsum("...i,ijk->...jk", th, np.stack(terms))


def theta_box(tau1, tau2, zeta, a_range) -> tuple[tuple[float, float], ...]:
    """Box of theta containing every (tau1, tau2, zeta, a) of the given intervals.

    Examples
    --------
    >>> [tuple(round(x, 3) for x in b) for b in theta_box((0.001, 0.01), (0.01, 0.03),
    ...                                                   (0.1, 0.4), (-2.791, -1.003))]
    [(100.0, 1000.0), (1111.111, 10000.0), (6.667, 80.0), (-2.791, -1.003)]
    """
    t1 = interval(tau1, "tau1", positive=True)
    t2 = interval(tau2, "tau2", positive=True)
    z = interval(zeta, "zeta", positive=True)
    a = interval(a_range, "a_range")
    return (
        (1.0 / t1[1], 1.0 / t1[0]),
        (1.0 / t2[1] ** 2, 1.0 / t2[0] ** 2),
        (2.0 * z[0] / t2[1], 2.0 * z[1] / t2[0]),
        a,
    )


@dataclass(frozen=True)
class YawEmbedding:
    """Polytopic embedding of the yaw loop for one gain pair and one actuator box.

    Attributes
    ----------
    kp, kd : float
        PD gains.
    tau1, tau2, zeta : (float, float)
        Steering-machine intervals (s, s, -).
    a_range : (float, float)
        Range of a_psidelta over the burn window (1/s^2).
    a_rate : float
        Bound on |da/dt| over the window (1/s^3); only the rate-bounded PDLF uses it.

    Examples
    --------
    >>> emb = YawEmbedding(5.0, 1.0, (0.001, 0.01), (0.01, 0.03), (0.1, 0.4),
    ...                    (-2.791, -1.003), 23.63)
    >>> len(emb.vertices()), emb.scaling.shape
    (16, (5,))
    """

    kp: float
    kd: float
    tau1: tuple[float, float]
    tau2: tuple[float, float]
    zeta: tuple[float, float]
    a_range: tuple[float, float]
    a_rate: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", finite_float(self.kp, "kp"))
        object.__setattr__(self, "kd", finite_float(self.kd, "kd"))
        for name in ("tau1", "tau2", "zeta"):
            object.__setattr__(self, name, interval(getattr(self, name), name, positive=True))
        object.__setattr__(self, "a_range", interval(self.a_range, "a_range"))
        rate = finite_float(self.a_rate, "a_rate")
        if rate < 0:
            raise ModelError(f"`a_rate` must be >= 0, got {rate!r}")
        object.__setattr__(self, "a_rate", rate)

    @property
    def theta_box(self) -> tuple[tuple[float, float], ...]:
        """Box of ``(1/tau1, 1/tau2^2, 2 zeta/tau2, a)``."""
        return theta_box(self.tau1, self.tau2, self.zeta, self.a_range)

    @property
    def rate_box(self) -> tuple[tuple[float, float], ...]:
        """Rates of theta: actuator parameters constant, ``|a'| <= a_rate``."""
        return ((0.0, 0.0),) * 3 + ((-self.a_rate, self.a_rate),)

    @property
    def centre(self) -> tuple[float, float, float, float]:
        """Centre member (tau1, tau2, zeta, a) of the physical box."""
        return tuple(0.5 * (lo + hi) for lo, hi in (self.tau1, self.tau2, self.zeta,
                                                      self.a_range))

    @property
    def scaling(self) -> np.ndarray:
        """Diagonal balancing ``T`` of the centre member (powers of two)."""
        A = cascade_matrix(*self.centre, self.kp, self.kd)
        _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        return np.asarray(scale, dtype=float)

    def terms(self) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Unscaled ``A0, (A1..A4)``."""
        return cascade_terms(self.kp, self.kd)

    def scaled_terms(self) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """``T^-1 A0 T`` and ``T^-1 A_i T`` with ``T = diag(scaling)``."""
        A0, terms = self.terms()
        t = self.scaling
        scaled = [(m / t[:, None]) * t[None, :] for m in (A0, *terms)]
        return scaled[0], tuple(scaled[1:])

    def vertices(self, scaled: bool = True) -> tuple[np.ndarray, ...]:
        """The 16 vertex matrices of the theta box (scaled by default)."""
        A0, terms = self.scaled_terms() if scaled else self.terms()
        out = []
        for v in itertools.product(*self.theta_box):
            out.append(A0 + sum(t * m for t, m in zip(v, terms, strict=True)))
        return tuple(out)

    def physical_vertices(self) -> np.ndarray:
        """Cascade matrices at the 16 corners of the physical box, shape ``(16, 5, 5)``.

        These are members of the loop (unlike the theta-box vertices, which may not be).
        """
        corners = np.array(list(itertools.product(self.tau1, self.tau2, self.zeta,
                                                   self.a_range)))
        return cascade_matrix(*corners.T, self.kp, self.kd)

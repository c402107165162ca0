"""Frozen-time LTI family of the yaw/steering-machine loop, as arrays.

Freezing t in the time-varying model (paper eqs. 14-17) and closing the PD law
``u_c = Kp psi + Kd psi'`` gives, for every instant t and steering-machine sample
(tau1, tau2, zeta), the characteristic polynomial (paper eq. 18; the polynomial
itself is written once, in :mod:`robustyaw.family.yaw`)::

    p(s) = s^2 D(s) - a (Kp + Kd s) = p0(s) + Kp p1(s) + Kd p2(s),
    D(s) = tau1 tau2^2 s^3 + (2 zeta tau1 tau2 + tau2^2) s^2 + (tau1 + 2 zeta tau2) s + 1,

with ``a = a_psidelta(t) < 0``. Everything here is computed for the whole family at
once: arrays of shape ``(n_t, n_p, ...)``.

State of the psi-delta loop: ``x = (psi, psi', delta, delta', delta'')``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.family.yaw import yaw_polynomials
from robustyaw.model.vehicle import Vehicle
from robustyaw.validation import interval

if TYPE_CHECKING:  # python-control is imported where it is used (it is slow to import)
    import control

__all__ = [
    "actuator_coefficients",
    "characteristic_coefficients",
    "closed_loop_matrix",
    "closed_loop_matrix_of",
    "actuator_samples",
    "FrozenFamily",
    "build_family",
    "STATE_NAMES",
]

STATE_NAMES = ("psi", "psi_rate", "delta", "delta_rate", "delta_acc")
SampleKind = Literal["vertices", "grid", "random", "edges"]


def check_actuator_arrays(tau1, tau2, zeta):
    """``tau1, tau2, zeta`` as float arrays, finite and > 0 (a ModelError naming one)."""
    tau1, tau2, zeta = (np.asarray(x, dtype=float) for x in (tau1, tau2, zeta))
    for name, x in (("tau1", tau1), ("tau2", tau2), ("zeta", zeta)):
        if not np.all(np.isfinite(x)):
            raise ModelError(f"`{name}` must be finite, got NaN or inf")
        if np.any(x <= 0):
            raise ModelError(f"`{name}` must be > 0 (s for time constants), got min {x.min()!r}")
    return tau1, tau2, zeta


def actuator_coefficients(tau1, tau2, zeta):
    """Coefficients (q3, q2, q1) of D(s) = q3 s^3 + q2 s^2 + q1 s + 1 (paper eq. 11).

    Examples
    --------
    >>> [round(float(q), 8) for q in actuator_coefficients(0.001, 0.02, 0.4)]
    [4e-07, 0.000416, 0.017]
    """
    tau1, tau2, zeta = check_actuator_arrays(tau1, tau2, zeta)
    p0, _, _ = yaw_polynomials(tau1, tau2, zeta, 1.0)
    return p0[..., 0], p0[..., 1], p0[..., 2]


def characteristic_coefficients(tau1, tau2, zeta, a):
    """Coefficients (highest power first) of p0, p1, p2 with p = p0 + Kp p1 + Kd p2.

    Parameters
    ----------
    tau1, tau2 : array_like
        Steering-machine time constants (s), > 0.
    zeta : array_like
        Steering-machine damping ratio, > 0.
    a : array_like
        a_psidelta(t) (1/s^2); arrays broadcast together.

    Returns
    -------
    p0, p1, p2 : numpy.ndarray, shape (..., 6)

    Examples
    --------
    >>> p0, p1, p2 = characteristic_coefficients(0.001, 0.02, 0.4, -1.0)
    >>> p0.round(8).tolist()
    [4e-07, 0.000416, 0.017, 1.0, 0.0, 0.0]
    >>> p1.tolist(), p2.tolist()
    ([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    """
    tau1, tau2, zeta = check_actuator_arrays(tau1, tau2, zeta)
    a = np.asarray(a, dtype=float)
    p0, p1, p2 = yaw_polynomials(tau1, tau2, zeta, -a)
    return p0, p1, p2


def closed_loop_matrix(tau1, tau2, zeta, a, kp, kd) -> np.ndarray:
    """Closed-loop state matrix of the psi-delta loop, shape ``broadcast(...) + (5, 5)``.

    ``x = (psi, psi', delta, delta', delta'')``; ``psi'' = a delta``;
    ``tau1 tau2^2 delta''' + (2 zeta tau1 tau2 + tau2^2) delta'' + (tau1 + 2 zeta tau2)
    delta' + delta = Kp psi + Kd psi'`` (paper eqs. 11, 14, 17).

    Examples
    --------
    >>> A = closed_loop_matrix(0.001, 0.02, 0.4, -1.4, 1.33, 0.2)
    >>> bool(np.all(np.linalg.eigvals(A).real < 0))
    True
    """
    return closed_loop_matrix_of(actuator_coefficients(tau1, tau2, zeta), a, kp, kd)


def closed_loop_matrix_of(q, a, kp, kd) -> np.ndarray:
    """:func:`closed_loop_matrix` from the actuator coefficients ``q = (q3, q2, q1)`` of
    :func:`actuator_coefficients` (computed once by a caller that needs many instants).

    Examples
    --------
    >>> q = actuator_coefficients(0.001, 0.02, 0.4)
    >>> bool(np.array_equal(closed_loop_matrix_of(q, -1.4, 1.33, 0.2),
    ...                     closed_loop_matrix(0.001, 0.02, 0.4, -1.4, 1.33, 0.2)))
    True
    """
    q3, q2, q1 = (np.asarray(x, dtype=float) for x in q)
    a, kp, kd = (np.asarray(x, dtype=float) for x in (a, kp, kd))
    shape = np.broadcast_shapes(q3.shape, a.shape, kp.shape, kd.shape)
    A = np.zeros(shape + (5, 5))
    A[..., 0, 1] = 1.0
    A[..., 1, 2] = a
    A[..., 2, 3] = 1.0
    A[..., 3, 4] = 1.0
    A[..., 4, 0] = kp / q3
    A[..., 4, 1] = kd / q3
    A[..., 4, 2] = -1.0 / q3
    A[..., 4, 3] = -q1 / q3
    A[..., 4, 4] = -q2 / q3
    return A


def actuator_samples(
    tau1: tuple[float, float],
    tau2: tuple[float, float],
    zeta: tuple[float, float],
    kind: SampleKind = "vertices",
    n: int = 5,
    seed: int = 0,
) -> np.ndarray:
    """Samples of the steering-machine box, shape ``(n_p, 3)`` with columns (tau1, tau2, zeta).

    Parameters
    ----------
    tau1, tau2, zeta : (float, float)
        Intervals (s, s, -); positive, not inverted.
    kind : {"vertices", "grid", "edges", "random"}
        ``vertices``: the 8 corners; ``grid``: ``n`` values per parameter (``n**3``
        points, corners included); ``edges``: ``n`` points along each of the 12 box
        edges (corners once); ``random``: ``n`` uniform draws seeded by ``seed``.

    Examples
    --------
    >>> actuator_samples((0.001, 0.01), (0.01, 0.03), (0.1, 0.4)).shape
    (8, 3)
    """
    boxes = [
        interval(tau1, "tau1", ModelError, positive=True),
        interval(tau2, "tau2", ModelError, positive=True),
        interval(zeta, "zeta", ModelError, positive=True),
    ]
    if kind == "vertices":
        pts = list(itertools.product(*boxes))
    elif kind == "grid":
        if n < 2:
            raise ModelError(f"`n` must be >= 2 for a grid, got {n}")
        axes = [np.linspace(lo, hi, n) for lo, hi in boxes]
        pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        return np.unique(pts, axis=0)
    elif kind == "edges":
        if n < 2:
            raise ModelError(f"`n` must be >= 2 for edges, got {n}")
        pts = []
        lin = np.linspace(0.0, 1.0, n)
        for axis in range(3):
            others = [b for i, b in enumerate(boxes) if i != axis]
            lo, hi = boxes[axis]
            for corner in itertools.product(*others):
                for u in lin:
                    p = list(corner)
                    p.insert(axis, lo + u * (hi - lo))
                    pts.append(p)
        return np.unique(np.array(pts), axis=0)
    elif kind == "random":
        rng = np.random.default_rng(seed)
        lo = np.array([b[0] for b in boxes])
        hi = np.array([b[1] for b in boxes])
        return lo + rng.random((n, 3)) * (hi - lo)
    else:
        raise ModelError(
            f"`kind` must be one of 'vertices', 'grid', 'edges', 'random', got {kind!r}"
        )
    return np.array(pts, dtype=float)


@dataclass(frozen=True)
class FrozenFamily:
    """The frozen-time LTI family over a time grid and steering-machine samples.

    Attributes
    ----------
    times : numpy.ndarray, shape (n_t,)
        Frozen instants (s).
    a_psidelta : numpy.ndarray, shape (n_t,)
        a_psidelta at those instants (1/s^2).
    params : numpy.ndarray, shape (n_p, 3)
        Steering-machine samples (tau1 [s], tau2 [s], zeta).
    p0, p1, p2 : numpy.ndarray, shape (n_t, n_p, 6)
        Characteristic polynomial ``p = p0 + Kp p1 + Kd p2`` per member, highest power
        first.
    """

    times: np.ndarray
    a_psidelta: np.ndarray
    params: np.ndarray
    p0: np.ndarray
    p1: np.ndarray
    p2: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """(n_t, n_p)."""
        return self.p0.shape[:2]

    def polynomials(self, kp, kd) -> np.ndarray:
        """Closed-loop polynomials for gains ``kp``, ``kd`` (arrays broadcast together).

        Returns shape ``gains_shape + (n_t, n_p, 6)``.
        """
        kp = np.asarray(kp, dtype=float)[..., None, None, None]
        kd = np.asarray(kd, dtype=float)[..., None, None, None]
        return self.p0 + kp * self.p1 + kd * self.p2

    def state_matrices(self, kp: float, kd: float) -> np.ndarray:
        """Closed-loop A matrices for one gain pair, shape ``(n_t, n_p, 5, 5)``."""
        tau1, tau2, zeta = (self.params[:, i][None, :] for i in range(3))
        return closed_loop_matrix(tau1, tau2, zeta, self.a_psidelta[:, None], kp, kd)

    def _check_index(self, i_t: int, i_p: int) -> None:
        n_t, n_p = self.shape
        if not (0 <= i_t < n_t):
            raise IndexError(f"`i_t` must be in [0, {n_t}), got {i_t}")
        if not (0 <= i_p < n_p):
            raise IndexError(f"`i_p` must be in [0, {n_p}), got {i_p}")

    def state_space(self, i_t: int, i_p: int, kp: float, kd: float) -> control.StateSpace:
        """Member (i_t, i_p) as a closed-loop python-control ``StateSpace``.

        Input: the disturbance moment M_z (rad/s^2); outputs: psi (rad) and delta (rad).
        """
        self._check_index(i_t, i_p)
        A = self.state_matrices(kp, kd)[i_t, i_p]
        B = np.zeros((5, 1))
        B[1, 0] = 1.0
        C = np.zeros((2, 5))
        C[0, 0] = 1.0
        C[1, 2] = 1.0
        import control

        return control.ss(A, B, C, np.zeros((2, 1)), states=list(STATE_NAMES),
                          inputs=["M_z"], outputs=["psi", "delta"])

    def transfer_function(self, i_t: int, i_p: int) -> control.TransferFunction:
        """Open-loop plant of member (i_t, i_p) from u_c to psi: ``a / (s^2 D(s))``."""
        self._check_index(i_t, i_p)
        import control

        return control.tf([self.p1[i_t, i_p, -1] * -1.0], self.p0[i_t, i_p, :4].tolist() + [0, 0])

    def closed_loop_tf(self, i_t: int, i_p: int, kp: float, kd: float):
        """Closed-loop transfer function from M_z to psi of member (i_t, i_p)."""
        self._check_index(i_t, i_p)
        den = self.polynomials(kp, kd)[i_t, i_p]
        num = np.concatenate([[0.0, 0.0], self.p0[i_t, i_p, :4]])
        import control

        return control.tf(np.trim_zeros(num, "f"), den)


def build_family(vehicle: Vehicle, times, params) -> FrozenFamily:
    """Build the frozen-time family for instants ``times`` and actuator samples ``params``.

    Parameters
    ----------
    vehicle : Vehicle
        Supplies a_psidelta(t).
    times : array_like, shape (n_t,)
        Instants (s) inside ``vehicle.fit_window``.
    params : array_like, shape (n_p, 3)
        (tau1, tau2, zeta) rows, e.g. from :func:`actuator_samples`.

    Examples
    --------
    >>> v = Vehicle.paper()
    >>> fam = build_family(v, [0.3, 0.6], actuator_samples((0.001, 0.01), (0.01, 0.03), (0.1, 0.4)))
    >>> fam.shape
    (2, 8)
    """
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if times.ndim != 1 or times.size == 0:
        raise ModelError(f"`times` must be a non-empty 1-D array, got shape {times.shape}")
    if not np.all(np.isfinite(times)):
        raise ModelError("`times` must be finite")
    vehicle.check_window((float(times.min()), float(times.max())), "times")
    params = np.atleast_2d(np.asarray(params, dtype=float))
    if params.ndim != 2 or params.shape[1] != 3:
        raise ModelError(f"`params` must have shape (n_p, 3), got {params.shape}")
    a = np.asarray(vehicle.a_psidelta(times), dtype=float)
    p0, p1, p2 = characteristic_coefficients(
        params[None, :, 0], params[None, :, 1], params[None, :, 2], a[:, None]
    )
    arrs = [times, a, params, p0, p1, p2]
    for x in arrs:
        x.setflags(write=False)
    return FrozenFamily(*arrs)

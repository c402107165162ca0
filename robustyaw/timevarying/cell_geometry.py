"""Geometry of a gain cell: state coordinates, cell parameters and vertex matrices.

A cell is a box of gains (Kp, Kd) times the actuator box, with ``a`` in the burn's
range. In the coordinates of :class:`Coordinates` the closed-loop matrix is
multi-affine in the cell parameters q and affine in a (:func:`cell_matrix`), so its
values at the vertices of the q box, and the differences along each coordinate, are
exact (:class:`CellGeometry`); the LMIs of :mod:`robustyaw.timevarying.gain_cell` and
:mod:`robustyaw.timevarying.finite_burn` and their re-checks are built from them.
"""

from __future__ import annotations

import enum
import itertools
from dataclasses import dataclass

import numpy as np

from robustyaw.timevarying.embedding import cascade_terms, theta_box

__all__ = ["Coordinates", "CellGeometry", "q_box", "cell_matrix", "unique",
           "N_STATES", "ACTUATOR_COORDS"]

N_STATES = 5
ACTUATOR_COORDS = (2, 3, 4)


class Coordinates(enum.Enum):
    """State coordinates and cell parameters of the LMIs.

    ``CASCADE``: state ``(psi, psi', delta, delta', e)`` of the embedding, parameters
    ``q = (Kp, Kd, 1/tau1, 1/tau2^2, 2 zeta/tau2)``: the gains enter as ``Kp/tau1``
    (up to 1000 Kp) and the last two parameters are over-bounded by a box.
    ``TRACKING``: the last state replaced by the first-stage tracking error
    ``epsilon = e - Kp psi - Kd psi'`` (a similarity that depends on the constant gains
    only): ``epsilon' = -epsilon/tau1 - Kp psi' - Kd a delta``; same parameters.
    ``NATURAL``: tracking error and ``w = tau2 delta'`` (time-scaled by the actuator's
    natural frequency ``omega = 1/tau2``), parameters ``q = (Kp, Kd, 1/tau1, omega,
    zeta)``: ``delta' = omega w``, ``w' = omega (epsilon + Kp psi + Kd psi' - delta) -
    2 zeta omega w``. Multi-affine in q, and the q box is exactly the image of the
    actuator box: no over-bounding at all.
    """

    CASCADE = "cascade"
    TRACKING = "tracking"
    NATURAL = "natural"

    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the cell parameters q."""
        if self is Coordinates.NATURAL:
            return ("Kp", "Kd", "1/tau1", "1/tau2", "zeta")
        return ("Kp", "Kd", "1/tau1", "1/tau2^2", "2 zeta/tau2")


def q_box(kp, kd, box, coords: Coordinates) -> tuple[tuple[float, float], ...]:
    """Box of the cell parameters ``q`` (see :class:`Coordinates`)."""
    if coords is Coordinates.NATURAL:
        (t1a, t1b), (t2a, t2b), z = box
        act = ((1.0 / t1b, 1.0 / t1a), (1.0 / t2b, 1.0 / t2a), tuple(z))
    else:
        act = tuple(theta_box(*box, (0.0, 0.0))[:3])
    return ((kp[0], kp[1]), (kd[0], kd[1])) + act


def cell_matrix(q, a: float, coords: Coordinates) -> np.ndarray:
    """Closed-loop matrix in ``coords`` at parameters ``q`` and ``a`` (unscaled).

    Examples
    --------
    >>> q = (1.33, 0.2, 1000.0, 50.0, 0.4)          # tau1 = 0.001 s, tau2 = 0.02 s
    >>> ev = np.sort_complex(np.linalg.eigvals(cell_matrix(q, -1.4, Coordinates.NATURAL)))
    >>> ref = np.sort_complex(np.linalg.eigvals(cell_matrix(
    ...     (1.33, 0.2, 1000.0, 2500.0, 40.0), -1.4, Coordinates.CASCADE)))
    >>> bool(np.allclose(ev, ref))
    True
    """
    kp, kd, t1, p2, p3 = (float(x) for x in q)
    if coords is Coordinates.NATURAL:
        A = np.zeros((N_STATES, N_STATES))
        A[0, 1] = 1.0
        A[1, 2] = a
        A[2, 3] = p2
        A[3, :] = (p2 * kp, p2 * kd, -p2, -2.0 * p3 * p2, p2)
        A[4, :] = (0.0, -kp, -kd * a, 0.0, -t1)
        return A
    A0, (A1, A2, A3, A4) = cascade_terms(kp, kd)
    A = A0 + t1 * A1 + p2 * A2 + p3 * A3 + a * A4
    if coords is Coordinates.TRACKING:
        T = np.eye(N_STATES)
        T[4, 0], T[4, 1] = -kp, -kd
        A = T @ A @ np.linalg.inv(T)
    return A


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class CellGeometry:
    """Vertex data of a cell: everything the LMIs and their re-check need.

    Built from ``kp``, ``kd`` (intervals), the actuator ``box``, the a nodes, the
    coordinates and the ``scaling`` alone; degenerate coordinates (zero width)
    contribute one value. ``A(q, a)`` is multi-affine in q and affine in a, so its
    values at the vertices, and the differences below, are exact.

    Attributes
    ----------
    signs : numpy.ndarray, shape (n_v, 5)
        Normalised coordinates (-1, 0 or 1) of each vertex of the q box.
    A : numpy.ndarray, shape (n_nodes, n_v, 5, 5)
        Scaled ``A(q_v, a_node)``.
    Aa : numpy.ndarray, shape (n_v, 5, 5)
        ``dA/da`` at each vertex (depends on Kd in tracking coordinates).
    grads : dict of int to numpy.ndarray
        For each varying coordinate i: ``dA/dd_i`` at every node and vertex,
        shape (n_nodes, n_v, 5, 5).
    """

    signs: np.ndarray
    A: np.ndarray
    Aa: np.ndarray
    grads: dict[int, np.ndarray]

    @classmethod
    def build(cls, kp, kd, box, nodes, scaling, coords: Coordinates) -> CellGeometry:
        """Vertex matrices of the cell (scaled by ``diag(scaling)``)."""
        qb = q_box(kp, kd, box, coords)
        t = np.asarray(scaling, dtype=float)

        def mat(q, a):
            return cell_matrix(q, a, coords) / t[:, None] * t[None, :]

        axes = [(-1.0, 1.0) if hi > lo else (0.0,) for lo, hi in qb]
        signs = np.array(list(itertools.product(*axes)))
        centre = np.array([0.5 * (lo + hi) for lo, hi in qb])
        radius = np.array([0.5 * (hi - lo) for lo, hi in qb])
        qs = centre + radius * signs
        A = np.array([[mat(q, a) for q in qs] for a in nodes])
        Aa = np.array([mat(q, 1.0) - mat(q, 0.0) for q in qs])
        grads = {}
        for i in np.flatnonzero(radius > 0):
            e = np.zeros(5)
            e[i] = radius[i]
            grads[int(i)] = np.array([[0.5 * (mat(q + e * (1 - s[i]), a)
                                              - mat(q - e * (1 + s[i]), a))
                                       for q, s in zip(qs, signs, strict=True)] for a in nodes])
        return cls(signs, A, Aa, grads)

    def depends(self, gains: bool = True) -> tuple[int, ...]:
        """Varying coordinates P depends on: the actuator's, and the gains' if ``gains``."""
        coords = range(5) if gains else ACTUATOR_COORDS
        return tuple(i for i in coords if i in self.grads)

def unique(mats: np.ndarray) -> np.ndarray:
    """Distinct matrices (up to rounding at 1e-12 of the largest entry)."""
    scale = 1.0 + float(np.abs(mats).max(initial=0.0))
    _, idx = np.unique(np.round(mats.reshape(len(mats), -1) / scale, 12), axis=0,
                       return_index=True)
    return mats[np.sort(idx)]



"""The checks behind the burn envelope: log-norm bounds and norms of the weight, float and balls.

Both the search (:func:`robustyaw.timevarying.envelope.burn_envelope`) and the
re-check (:meth:`EnvelopeCertificate.verify
<robustyaw.timevarying.envelope.EnvelopeCertificate.verify>`) need, for the weight
``T`` (``|v|_P = |T v|_2``, ``P = T'T``):

- the log-norm bound ``mu`` of every box and segment: ``A'P + PA <= 2 (mu - eps) P`` at
  the 16 vertices of the box of ``(1/tau1, 1/tau2, zeta, a)`` (vertices suffice: the
  largest eigenvalue of a multi-affine symmetric matrix function is convex along each
  coordinate);
- upper bounds of ``|e_i|_P^* = |T^-T e_i|_2`` and of ``|T A_k T^-1|_2`` (Frobenius) for
  the derivatives ``A_k`` of the loop matrix in ``1/tau1``, ``1/tau2``, ``zeta`` and the
  mixed one in ``(1/tau2, zeta)``.

In floating point they use numpy eigenvalues; with ``rigorous=True`` the vertex
inequalities are proven by the LDL' test of :func:`robustyaw.analyses.balls.proven_definite`
and the norms are enclosed in python-flint balls (``arb``).

References
----------
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in System
and Control Theory*, SIAM, 1994, section 5.1 (quadratic stability, decay rate).
S. M. Rump, "Verification methods: rigorous results using floating-point arithmetic",
Acta Numerica 19, 2010, section 10.8.
"""

from __future__ import annotations

import itertools
import math

import flint
import numpy as np

from robustyaw.analyses.balls import precision, proven_definite, symmetrised
from robustyaw.timevarying.cell_balls import ball_cell_matrix
from robustyaw.timevarying.cell_geometry import Coordinates
from robustyaw.timevarying.envelope_core import UP, BoxSet, vertex_matrices

__all__ = ["log_norms", "mu_check", "weight_norms", "ball_vertices"]


def ball_vertices(kp: float, kd: float, boxes: BoxSet, a_lo, a_hi, b: int, s: int):
    """The 16 vertex matrices of box ``b`` and segment ``s`` in balls (exact products).

    Same order as :func:`robustyaw.timevarying.envelope_core.vertex_matrices`; built by
    :func:`robustyaw.timevarying.cell_balls.ball_cell_matrix` (natural coordinates) from
    the float vertex coordinates, so no product of parameters is rounded.
    """
    out = []
    for sg, sw, sz, sa in itertools.product((0, 1), repeat=4):
        q = [float((boxes.q_lo, boxes.q_hi)[sel][b, k]) for k, sel in enumerate((sg, sw, sz))]
        a = float((a_lo, a_hi)[sa][s])
        out.append(ball_cell_matrix((kp, kd, q[0], q[1], q[2]), a, Coordinates.NATURAL))
    return out


def _sensitivity_matrices(kp: float, kd: float, q_c: np.ndarray) -> list[np.ndarray]:
    B = len(q_c)
    Ag = np.zeros((B, 5, 5))
    Ag[:, 4, 4] = -1.0
    Aw = np.zeros((B, 5, 5))
    Aw[:, 2, 3] = 1.0
    Aw[:, 3, :] = np.stack([np.full(B, kp), np.full(B, kd), -np.ones(B), -2.0 * q_c[:, 2],
                            np.ones(B)], axis=1)
    Az = np.zeros((B, 5, 5))
    Az[:, 3, 3] = -2.0 * q_c[:, 1]
    Awz = np.zeros((B, 5, 5))
    Awz[:, 3, 3] = -2.0
    return [Ag, Aw, Az, Awz]


def log_norms(kp: float, kd: float, boxes: BoxSet, T: np.ndarray, a_lo, a_hi) -> np.ndarray:
    """Float ``max_vertex lambda_max(sym(T A T^-1))`` per box and segment, (B, n_seg)."""
    Ti = np.linalg.inv(T)
    V = vertex_matrices(kp, kd, boxes, a_lo, a_hi)
    M = np.einsum("ij,bsvjk,kl->bsvil", T, V, Ti)
    return np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, -1, -2)))[..., -1].max(axis=2)


def mu_check(kp: float, kd: float, boxes: BoxSet, T: np.ndarray, a_lo, a_hi, mu: np.ndarray,
             eps: float, rigorous: bool) -> tuple[float, tuple[int, int] | None]:
    """Check ``A'P + PA <= 2 (mu - eps) P`` at every vertex.

    Returns the largest violation ``lambda_max(sym(T A T^-1)) - (mu - eps)`` in floats
    (<= 0 passes) and, with ``rigorous``, the first (box, segment) not proven (or None).
    """
    worst = float((log_norms(kp, kd, boxes, T, a_lo, a_hi) - (mu - eps)).max())
    if not rigorous:
        return worst, None
    with precision():
        Tb = flint.arb_mat(T.tolist())
        P = Tb.transpose() * Tb
        for b in range(len(boxes)):
            for s in range(len(a_lo)):
                two_mu = 2 * (flint.arb(float(mu[b, s])) - flint.arb(float(eps)))
                for A in ball_vertices(kp, kd, boxes, a_lo, a_hi, b, s):
                    X = P * two_mu - symmetrised(A.transpose() * P) * 2
                    if not proven_definite(X):
                        return worst, (b, s)
    return worst, None


def _arb_upper(x: flint.arb) -> float:
    """A float >= every point of the ball ``x``."""
    u = float(x.mid()) + float(x.rad())
    return float(np.nextafter(u * UP, np.inf)) if math.isfinite(u) else math.inf


def weight_norms(kp: float, kd: float, boxes: BoxSet, T: np.ndarray,
                 rigorous: bool) -> dict[str, np.ndarray]:
    """The norms :func:`robustyaw.timevarying.envelope_core.propagate` needs (upper bounds)."""
    B = len(boxes)
    Ti = np.linalg.inv(T)
    sens = _sensitivity_matrices(kp, kd, boxes.q_c)
    if not rigorous:
        cstar = np.array([np.linalg.norm(Ti[:, i]) for i in (2, 3, 0)]) * (1 + 1e-9)
        dinv = np.linalg.norm(Ti, axis=1) * (1 + 1e-9)
        nA = np.stack([np.linalg.norm(T @ Ak @ Ti, axis=(1, 2)) for Ak in sens], axis=1)
        return {"absT": np.broadcast_to(np.abs(T), (B, 5, 5)),
                "cstar": np.broadcast_to(cstar, (B, 3)), "dinv": np.broadcast_to(dinv, (B, 5)),
                "nA": nA * (1 + 1e-9)}
    with precision():
        Tb = flint.arb_mat(T.tolist())
        Tib = Tb.inv()                      # a ball enclosure of the exact inverse
        col_up = []
        for i in range(5):
            s = sum((Tib[j, i] ** 2 for j in range(5)), flint.arb(0))
            col_up.append(_arb_upper(s.sqrt()))
        cols = col_up                      # |T^-T e_i|_2 = |column i of T^-1|
        rows = []
        for i in range(5):
            s = sum((Tib[i, j] ** 2 for j in range(5)), flint.arb(0))
            rows.append(_arb_upper(s.sqrt()))   # sqrt(P^-1_ii) = |row i of T^-1|
        nA = np.empty((B, len(sens)))
        for b in range(B):
            for k, Ak in enumerate(sens):
                X = Tb * flint.arb_mat(Ak[b].tolist()) * Tib
                s = sum((X[i, j] ** 2 for i in range(5) for j in range(5)), flint.arb(0))
                nA[b, k] = _arb_upper(s.sqrt())
    cstar = np.array([cols[2], cols[3], cols[0]])
    return {"absT": np.broadcast_to(np.abs(T), (B, 5, 5)),
            "cstar": np.broadcast_to(cstar, (B, 3)),
            "dinv": np.broadcast_to(np.array(rows), (B, 5)), "nA": nA}

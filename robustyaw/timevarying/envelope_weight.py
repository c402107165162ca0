"""The weight of the envelope's norm: one quadratic form for the whole box and window.

:func:`common_weight` looks for ``P = T'T`` with the smallest ``mu`` such that
``A'P + PA <= 2 mu P`` at the 16 vertices of the box of ``(1/tau1, 1/tau2, zeta, a)``
(the whole actuator box, the whole a range of the window), by bisection on ``mu`` of
an LMI feasibility problem (Clarabel through :class:`robustyaw.timevarying.sdp.SDP`), in
the balanced coordinates of the centre member with ``I <= P <= kappa I``. It is only a
hint: the envelope re-derives ``mu`` per sub-box and time segment at their own
vertices, and the verifier checks it.
A weight from the Lyapunov equation of the centre member would do, but its log-norm
over a wide box is hundreds of 1/s (the lightly damped actuator makes it
ill-conditioned); the optimised one stays near the decay rate of the slowest mode.

References
----------
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in System
and Control Theory*, SIAM, 1994, section 5.1.1 (decay rate, a generalised eigenvalue
problem solved by bisection).
"""

from __future__ import annotations

import math

import flint
import numpy as np

from robustyaw.analyses.balls import precision
from robustyaw.analyses.certificate import SolverStatus
from robustyaw.analyses.lmi import balancing_scaling
from robustyaw.timevarying.envelope_core import UP, BoxSet, loop_matrix, vertex_matrices
from robustyaw.timevarying.sdp import SDP

__all__ = ["common_weight", "exp_upper"]

KAPPA = 1e6
BISECTIONS = 8


def _feasible(Vs: np.ndarray, mu: float):
    """``P`` with ``I <= P <= KAPPA I`` and ``A'P + PA <= 2 mu P`` at every vertex, or None."""
    eye = np.eye(5)
    prog = SDP()
    P = prog.matrix(5)
    prog.lmi([(P, 0.5, eye, eye)], -eye)
    prog.lmi([(P, 0.5, eye, eye)], -KAPPA * eye, sign=-1.0)
    for A in Vs:
        prog.lmi([(P, 1.0, eye, A), (P, -mu, eye, eye)], None, sign=-1.0)
    status, x = prog.solve({"presolve_enable": False, "chordal_decomposition_enable": False})
    if status is not SolverStatus.OPTIMAL or x is None:
        return None
    return SDP.value(x, P)


def common_weight(kp: float, kd: float, whole: BoxSet, a_lo: float, a_hi: float):
    """``(T, reason)``: a weight for the whole box (``T`` None with the reason when none)."""
    V = vertex_matrices(kp, kd, whole, np.array([a_lo]), np.array([a_hi]))[0, 0]
    s = balancing_scaling(loop_matrix(kp, kd, whole.q_c[0], 0.5 * (a_lo + a_hi)))
    Vs = V / s[None, :, None] * s[None, None, :]
    lo, hi, best = -1.0, 16.0, None
    while best is None and hi < 1e4:
        best = _feasible(Vs, hi)
        if best is None:
            lo, hi = hi, 8.0 * hi
    if best is None:
        return None, ("not certified: no quadratic weight with a log-norm below 1e4 1/s "
                      "was found for the box")
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        P = _feasible(Vs, mid)
        if P is None:
            lo = mid
        else:
            hi, best = mid, P
    Pphys = best / s[:, None] / s[None, :]
    try:
        L = np.linalg.cholesky(Pphys)
    except np.linalg.LinAlgError:
        return None, "not certified: the weight found is not positive definite"
    T = L.T
    T = T / np.abs(T).max()
    return T, ""


def exp_upper(x: np.ndarray) -> np.ndarray:
    """Proven upper bounds of ``exp(x)`` (python-flint balls), elementwise."""
    flat = np.asarray(x, dtype=float).ravel()
    out = np.empty_like(flat)
    cache: dict[float, float] = {}
    with precision():
        for i, v in enumerate(flat):
            if v not in cache:
                e = flint.arb(float(v)).exp()
                u = float(e.mid()) + float(e.rad())
                cache[v] = float(np.nextafter(u * UP, np.inf)) if math.isfinite(u) else math.inf
            out[i] = cache[v]
    return out.reshape(np.shape(x))

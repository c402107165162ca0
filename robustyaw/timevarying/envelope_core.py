"""Validated reachability of the burn for boxes of steering machines (the envelope's core).

For one gain pair and a box ``Q`` of steering machines, this module bounds, at every
instant of the burn window, the engine deflection, its rate and the yaw attitude of
every member of ``Q`` along the vehicle's ``a_psidelta(t)`` (within its relative error
band), from the initial state at the window's start, with the disturbance ``M_z(t)``.

Model, in the natural coordinates ``z = (psi, psi', delta, w = tau2 delta', eps = e - Kp
psi - Kd psi')`` of :class:`robustyaw.timevarying.cell_geometry.Coordinates` and the
parameters ``q = (g, omega, zeta) = (1/tau1, 1/tau2, zeta)``::

    z' = A(q, a(t)) z + M_z(t) b,    b = (0, 1, 0, 0, -Kd),
    z(t0) = (psi0, psi'0, 0, 0, -Kp psi0 - Kd psi'0)

(``e`` is the first actuator stage, zero with ``delta = delta' = delta'' = 0``). ``A`` is
multi-affine in ``(g, omega, zeta, a)``: ``A = A(q_c) + sum_k dq_k A_k + d_omega d_zeta
A_oz`` exactly.

Bound, for ``q = q_c + dq``, ``|dq_k| <= r_k`` (a first-order Taylor model in q with a
rigorous remainder):

1. ``x_c`` (the centre member along the nominal ``a(t)``) and its sensitivities
   ``s_k = dx/dq_k`` solve one linear system of 20 states. It is integrated by a Taylor
   series method of degree ``m`` on a fixed grid; on each step the polynomial ``p(s)``
   has a defect ``r = p' - A p - g`` computed exactly from its coefficients (the
   shifted coefficients of ``a`` and ``M_z`` are exact rationals enclosed in balls; the
   rounding of every float sum carries Higham's a-priori bound ``gamma_K``). The error
   ``x - p`` obeys ``e' = A e - r`` and is bounded by Gronwall's lemma in the weighted
   norm ``|v|_P = |T v|_2`` (``P = T'T``), with a log-norm bound ``mu`` such that
   ``A'P + PA <= 2 mu P`` on each time segment.
2. The remainder ``R = x - x_c - sum dq_k s_k`` obeys
   ``R' = A(q, a) R + d_omega d_zeta A_oz x_c + dA_q sum_k dq_k s_k + (a - a_nom) E_a
   (x_c + sum_k dq_k s_k)``: second order in the box's width (plus the a band). It is
   bounded by a comparison system of block norms in the modal coordinates of the centre
   member (:mod:`robustyaw.timevarying.envelope_modal`), whose Metzler matrix is
   certified at the 16 vertices of the box of ``(g, omega, zeta, a)`` of each segment
   (the largest eigenvalue and the norm of a multi-affine matrix function are convex
   along each coordinate, so their maxima over the box are at vertices); a forcing on
   the fast first actuator stage then decays at its own rate ``1/tau1``.
3. An output ``y = c(q) z`` (delta, w times omega, psi) is bounded on each step by the
   first-order model evaluated exactly at ``S + 1`` points of the step, plus
   ``(spacing^2 / 8) sup |y''|`` (between two samples a smooth function exceeds the
   nearer sample by at most that at an interior extremum), plus ``|c(q)|_P^*`` times the
   nominal error bound and the block norms of the remainder times those of ``c W^-1``.

Every quantity that enters a bound is a non-negative sum of products, rounded upward
(the factor :data:`UP`, far above the ``gamma`` of the few operations involved).

References
----------
W. Tucker, *Validated Numerics: A Short Introduction to Rigorous Computations*,
Princeton University Press, 2011, ch. 6 (validated ODE solvers, Taylor methods,
a-posteriori defect bounds). N. J. Higham, *Accuracy and Stability of Numerical
Algorithms*, 2nd ed., SIAM, 2002, Lemma 3.1 and section 3.1 (``gamma_n``).
G. Soderlind, "The logarithmic norm. History and modern theory", BIT 46, 631-652, 2006.
M. Althoff, "Reachability analysis of large linear systems with uncertain inputs in
the Krylov subspace", IEEE TAC 65(2), 2020 (and his thesis, TU Munich 2010, on
reachable sets of linear systems with uncertain parameters).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

__all__ = ["EnvelopeGrid", "BoxSet", "make_grid", "make_boxes", "propagate", "vertex_matrices",
           "loop_matrix", "round_up", "UP", "N_STATES"]

N_STATES = 5
N_BLOCKS = 4                         # x_c and the three sensitivities
_U = 2.0**-53
GAMMA = 256 * _U                     # >= gamma_K for every K <= 200 operations
UP = 1.0 + 2.0**-40                  # upward rounding of a non-negative computed quantity
B_DIST = (0.0, 1.0, 0.0, 0.0)        # disturbance direction, last entry -Kd
D_IDX = np.array([2, 7, 12, 17])     # delta in each block of the 20 states
P_IDX = D_IDX - 1                    # psi'' = a delta
E_IDX = D_IDX + 2                    # eps' = ... - Kd a delta


def _up(x):
    return np.nextafter(np.asarray(x, dtype=float) * UP, np.inf)


def round_up(x) -> np.ndarray:
    """An upper bound of a non-negative computed quantity (factor :data:`UP`, one ulp)."""
    return _up(x)


def _fr_up(x: Fraction) -> float:
    f = float(x)
    return f if Fraction(f) >= x else float(np.nextafter(f, np.inf))


def _fr_down(x: Fraction) -> float:
    f = float(x)
    return f if Fraction(f) <= x else float(np.nextafter(f, -np.inf))


def _shift(coeffs: tuple[float, ...], t: Fraction) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of ``p(t + s)`` in ``s`` (exact rationals), as floats and radii."""
    c = [Fraction(x) for x in coeffs]
    n = len(c)
    out = []
    for j in range(n):
        acc = Fraction(0)
        for k in range(j, n):
            acc += c[k] * math.comb(k, j) * t ** (k - j)
        out.append(acc)
    mid = np.array([float(x) for x in out])
    rad = np.array([_fr_up(abs(Fraction(m) - x)) for m, x in zip(mid, out, strict=True)])
    return mid, rad


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class EnvelopeGrid:
    """Time grid shared by every box, and the exact data of ``a`` and ``M_z`` on it.

    Attributes
    ----------
    nodes : numpy.ndarray, shape (n + 1,)
        ``t_0 = t0 < ... < t_n = t1`` (floats).
    h, h_up, dh : numpy.ndarray, shape (n,)
        Float step, an upper bound of the exact step ``t_{i+1} - t_i`` and of its
        difference from ``h``.
    alpha, alpha_rad : numpy.ndarray, shape (n, deg_a + 1)
        Coefficients of ``a_nom(t_i + s)`` in ``s`` and their radii.
    mz, mz_rad : numpy.ndarray, shape (n, deg_m + 1)
        The same for ``M_z``.
    segment : numpy.ndarray of int, shape (n,)
        Segment of each step (``mu`` is constant on a segment).
    a_lo, a_hi : numpy.ndarray, shape (n_seg,)
        Enclosure of ``a_nom`` on each segment, widened by the relative error band.
    a_abs : numpy.ndarray, shape (n,)
        Upper bound of ``|a_nom|`` on each step.
    band : numpy.ndarray, shape (n,)
        ``e sup |a_nom|`` on each step (``e`` the relative error of ``a``).
    """

    nodes: np.ndarray
    h: np.ndarray
    h_up: np.ndarray
    dh: np.ndarray
    alpha: np.ndarray
    alpha_rad: np.ndarray
    mz: np.ndarray
    mz_rad: np.ndarray
    segment: np.ndarray
    a_lo: np.ndarray
    a_hi: np.ndarray
    a_abs: np.ndarray
    band: np.ndarray

    @property
    def n_steps(self) -> int:
        """Number of steps."""
        return len(self.h)


def make_grid(window, n_seg: int, per_seg: int, a_coeffs, mz_coeffs, a_rel_error: float,
              disturbance: bool = True) -> EnvelopeGrid:
    """The grid of ``n_seg * per_seg`` equal steps over ``window`` with its exact data."""
    t0, t1 = (Fraction(float(x)) for x in window)
    n = n_seg * per_seg
    nodes_fr = [t0 + (t1 - t0) * Fraction(i, n) for i in range(n + 1)]
    nodes = np.array([float(x) for x in nodes_fr])
    nodes[0], nodes[-1] = float(t0), float(t1)
    exact = [Fraction(x) for x in nodes]
    h = np.diff(nodes)
    steps = [b - a for a, b in zip(exact[:-1], exact[1:], strict=True)]
    h_up = np.array([max(float(hh), _fr_up(s)) for hh, s in zip(h, steps, strict=True)])
    dh = np.array([_fr_up(abs(Fraction(float(hh)) - s)) for hh, s in zip(h, steps, strict=True)])
    al, alr, mz, mzr = [], [], [], []
    for t in exact[:-1]:
        m, r = _shift(tuple(a_coeffs), t)
        al.append(m)
        alr.append(r)
        if disturbance:
            m, r = _shift(tuple(mz_coeffs), t)
        else:
            m, r = np.zeros(1), np.zeros(1)
        mz.append(m)
        mzr.append(r)
    alpha, alpha_rad = np.array(al), np.array(alr)
    mzc, mz_rad = np.array(mz), np.array(mzr)
    # enclosure of a_nom on each step: a0 + a1 [0, h] + sum_{j>=2} |a_j| h^j [-1, 1]
    hp = h_up[:, None] ** np.arange(alpha.shape[1])[None, :]
    rest = _up((np.abs(alpha[:, 2:]) * hp[:, 2:]).sum(axis=1) + (alpha_rad * hp).sum(axis=1))
    lin = alpha[:, 1] * h_up if alpha.shape[1] > 1 else np.zeros(n)
    lo = np.nextafter(alpha[:, 0] + np.minimum(lin, 0.0), -np.inf) - rest
    hi = np.nextafter(alpha[:, 0] + np.maximum(lin, 0.0), np.inf) + rest
    lo, hi = np.nextafter(lo, -np.inf), np.nextafter(hi, np.inf)
    a_abs = _up(np.maximum(np.abs(lo), np.abs(hi)))
    segment = np.repeat(np.arange(n_seg), per_seg)
    e = float(a_rel_error)
    seg_lo = np.array([lo[segment == k].min() for k in range(n_seg)])
    seg_hi = np.array([hi[segment == k].max() for k in range(n_seg)])
    # a band: |a - a_nom| <= e |a_nom|; widen both ends by e |a| (a may have either sign)
    seg_abs = np.maximum(np.abs(seg_lo), np.abs(seg_hi))
    a_lo = np.nextafter(seg_lo - _up(e * seg_abs), -np.inf)
    a_hi = np.nextafter(seg_hi + _up(e * seg_abs), np.inf)
    return EnvelopeGrid(nodes, h, h_up, dh, alpha, alpha_rad, mzc, mz_rad, segment,
                        a_lo, a_hi, a_abs, _up(e * a_abs))


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class BoxSet:
    """Boxes of steering machines, as enclosing boxes of ``q = (1/tau1, 1/tau2, zeta)``.

    ``q_c`` is a float centre, ``r`` a half-width such that ``[q_c - r, q_c + r]``
    contains the exact image of the tau box; ``q_lo``, ``q_hi`` are float vertices
    outside (or on) that enclosure.
    """

    tau: np.ndarray      # (B, 3, 2) tau1, tau2, zeta intervals
    q_c: np.ndarray      # (B, 3)
    r: np.ndarray        # (B, 3)
    q_lo: np.ndarray     # (B, 3)
    q_hi: np.ndarray     # (B, 3)

    def __len__(self) -> int:
        return len(self.tau)


def make_boxes(tau: np.ndarray) -> BoxSet:
    """The enclosing q boxes of ``tau`` (shape (B, 3, 2)), rounded outward."""
    tau = np.asarray(tau, dtype=float).reshape(-1, 3, 2)
    lo = np.empty((len(tau), 3))
    hi = np.empty((len(tau), 3))
    for k in (0, 1):   # 1/tau is correctly rounded: one ulp outward encloses it
        lo[:, k] = np.nextafter(1.0 / tau[:, k, 1], -np.inf)
        hi[:, k] = np.nextafter(1.0 / tau[:, k, 0], np.inf)
    lo[:, 2], hi[:, 2] = tau[:, 2, 0], tau[:, 2, 1]
    degenerate = tau[:, :, 0] == tau[:, :, 1]
    q_c = 0.5 * (lo + hi)
    r = _up(np.maximum(hi - q_c, q_c - lo))
    # a degenerate zeta stays exact; a degenerate tau keeps its enclosure
    r[:, 2] = np.where(degenerate[:, 2], 0.0, r[:, 2])
    q_c[:, 2] = np.where(degenerate[:, 2], tau[:, 2, 0], q_c[:, 2])
    q_lo = np.nextafter(q_c - r, -np.inf)
    q_hi = np.nextafter(q_c + r, np.inf)
    q_lo[:, 2] = np.where(degenerate[:, 2], q_c[:, 2], q_lo[:, 2])
    q_hi[:, 2] = np.where(degenerate[:, 2], q_c[:, 2], q_hi[:, 2])
    return BoxSet(tau, q_c, r, q_lo, q_hi)


def loop_matrix(kp: float, kd: float, q, a) -> np.ndarray:
    """``A(q, a)`` of the natural coordinates, broadcast over leading axes of ``q`` and ``a``."""
    q = np.asarray(q, dtype=float)
    a = np.asarray(a, dtype=float)
    g, w, z = q[..., 0], q[..., 1], q[..., 2]
    shape = np.broadcast_shapes(g.shape, a.shape)
    A = np.zeros(shape + (5, 5))
    A[..., 0, 1] = 1.0
    A[..., 1, 2] = a
    A[..., 2, 3] = w
    A[..., 3, 0] = w * kp
    A[..., 3, 1] = w * kd
    A[..., 3, 2] = -w
    A[..., 3, 3] = -2.0 * z * w
    A[..., 3, 4] = w
    A[..., 4, 1] = -kp
    A[..., 4, 2] = -kd * a
    A[..., 4, 4] = -g
    return A


def vertex_matrices(kp: float, kd: float, boxes: BoxSet, a_lo, a_hi) -> np.ndarray:
    """``A`` at the 16 vertices of every box times every segment: (B, n_seg, 16, 5, 5)."""
    verts = []
    for sg, sw, sz, sa in itertools.product((0, 1), repeat=4):
        q = np.stack([(boxes.q_lo, boxes.q_hi)[s][:, k] for k, s in enumerate((sg, sw, sz))],
                     axis=-1)
        a = (a_lo, a_hi)[sa]
        verts.append(loop_matrix(kp, kd, q[:, None, :], a[None, :]))
    return np.stack(verts, axis=2)


def _block_apply(A0: np.ndarray, Y: np.ndarray, kp: float, kd: float, q_c: np.ndarray,
                 absolute: bool = False) -> np.ndarray:
    """The a-free part of the 20-state matrix applied to ``Y`` (..., B, 20).

    Four diagonal blocks ``A(q_c, 0)`` (``A0``, (B, 5, 5)) and the couplings
    ``s_k' += A_k x``: ``A_g x = -x4 e4``, ``A_w x = x3 e2 + (kp x0 + kd x1 - x2 - 2 zeta
    x3 + x4) e3``, ``A_z x = -2 omega x3 e3``. With ``absolute`` the same sums with every
    term in absolute value (``|A| |Y|``, for the rounding bounds).
    """
    Yb = Y.reshape(Y.shape[:-1] + (N_BLOCKS, 5))
    out = np.einsum("bij,...bkj->...bki", A0, Yb)
    x = Yb[..., 0, :]
    z, w = q_c[:, 2], q_c[:, 1]
    if absolute:
        out[..., 1, 4] += x[..., 4]
        out[..., 2, 2] += x[..., 3]
        out[..., 2, 3] += (abs(kp) * x[..., 0] + abs(kd) * x[..., 1] + x[..., 2]
                           + 2.0 * z * x[..., 3] + x[..., 4])
        out[..., 3, 3] += 2.0 * w * x[..., 3]
    else:
        out[..., 1, 4] -= x[..., 4]
        out[..., 2, 2] += x[..., 3]
        out[..., 2, 3] += kp * x[..., 0] + kd * x[..., 1] - x[..., 2] - 2.0 * z * x[..., 3] \
            + x[..., 4]
        out[..., 3, 3] -= 2.0 * w * x[..., 3]
    return out.reshape(Y.shape)


def _abs_apply(name: str, V: np.ndarray, kp: float, kd: float, q_c: np.ndarray) -> np.ndarray:
    """``|M| V`` for the structured matrices ``M`` of the remainder (V: (B, ..., 5))."""
    out = np.zeros_like(V)
    if name == "g":
        out[..., 4] = V[..., 4]
    elif name == "w":
        zc = q_c[:, 2].reshape((-1,) + (1,) * (V.ndim - 2))
        out[..., 2] = V[..., 3]
        out[..., 3] = abs(kp) * V[..., 0] + abs(kd) * V[..., 1] + V[..., 2] + 2 * zc * V[..., 3] \
            + V[..., 4]
    elif name == "z":
        wc = q_c[:, 1].reshape((-1,) + (1,) * (V.ndim - 2))
        out[..., 3] = 2 * wc * V[..., 3]
    elif name == "wz":
        out[..., 3] = 2 * V[..., 3]
    elif name == "a":
        out[..., 1] = V[..., 2]
        out[..., 4] = abs(kd) * V[..., 2]
    return _up(out)


def _pnorm(absT: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Upper bound of ``|v|_P = |T v|_2`` for ``|v| <= V`` componentwise; V (B, ..., 5)."""
    W = np.einsum("bij,b...j->b...i", absT, V)
    return _up(np.sqrt(_up(np.einsum("b...i,b...i->b...", W, W))))


def propagate(kp: float, kd: float, z0: np.ndarray, grid: EnvelopeGrid, boxes: BoxSet,
              norms: dict[str, np.ndarray], mu: np.ndarray, *, degree: int,
              samples: int, modal: dict[str, np.ndarray],
              phi_table: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Bounds of delta, delta', psi over every step for every box (see the module docstring).

    Parameters
    ----------
    kp, kd : float
        Gains.
    z0 : numpy.ndarray, shape (5,)
        ``(psi0, psi'0, 0, 0, 0)``: the last state is formed here (with its rounding).
    grid, boxes : EnvelopeGrid, BoxSet
    norms : dict
        Per box: ``absT`` (B, 5, 5) ``|T|``; ``cstar`` (B, 3): upper bounds of
        ``|e_2|_P^*``, ``|e_3|_P^*``, ``|e_0|_P^*``; ``dinv`` (B, 5): upper bounds of
        ``sqrt(P^-1_ii)``; ``nA`` (B, 3): upper bounds of ``|T A_k T^-1|_2``.
    mu : numpy.ndarray, shape (B, n_seg)
        Certified log-norm bounds.
    degree, samples : int
        Taylor degree ``m`` and samples per step ``S``.
    modal : dict
        The remainder's comparison system (:mod:`robustyaw.timevarying.envelope_modal`):
        ``Wabs`` (B, 5, 5) ``|W|``, ``onehot`` (B, 5, 5) state-to-block map, ``oc`` (B, 3, 5)
        output norms per block, ``Eh`` (B, n_seg, n_h, 5, 5) bounds of ``exp(M h)`` for the
        distinct exact steps ``hidx`` (n,), ``Phi1`` and ``Ssup`` (B, n_seg, 5, 5) bounds of
        ``int_0^h exp(M u) du`` and ``sup_{s <= h} exp(M s)``.
    phi_table : numpy.ndarray, shape (B, n), optional
        Upper bounds of ``exp(mu h_up)`` per box and step (proven ones, from balls);
        default numpy's ``exp`` rounded up by :data:`UP`.

    Returns
    -------
    dict
        ``delta`` and ``rate`` (B, n) bounds per step, ``psi_t1`` (B,), the centre
        member's sampled values ``lower`` (B, 3), the first-order model's maximum over
        the box ``predicted`` (B, 3; an estimate, not a bound) and the contribution of
        each parameter (first order plus its share of the remainder) ``contrib``
        (B, 3 outputs, 3 parameters), for the choice of the bisection.
    """
    B = len(boxes)
    m = int(degree)
    S = int(samples)
    q_c, r = boxes.q_c, boxes.r
    A0 = loop_matrix(kp, kd, q_c, np.zeros(B))
    unit = np.broadcast_to(np.eye(20)[:, None, :], (20, B, 20))
    M = np.ascontiguousarray(np.transpose(_block_apply(A0, unit, kp, kd, q_c), (1, 2, 0)))
    absM = np.ascontiguousarray(np.transpose(
        _block_apply(np.abs(A0), unit, kp, kd, q_c, absolute=True), (1, 2, 0)))
    absT, cstar, dinv, nA = norms["absT"], norms["cstar"], norms["dinv"], norms["nA"]
    Y = np.zeros((B, 20))
    Y[:, :5] = z0
    Y[:, 4] = -kp * z0[0] - kd * z0[1]
    err0 = np.zeros((B, 5))
    err0[:, 4] = _up(GAMMA * (abs(kp * z0[0]) + abs(kd * z0[1])))
    E = np.zeros((B, N_BLOCKS))
    E[:, 0] = _pnorm(absT, err0)
    rho = np.zeros((B, 5))
    rho_k = np.zeros((B, 3, 5))       # split heuristic: remainder per parameter
    share = np.zeros((B, 3, 3))
    Wabs, onehot, oc = modal["Wabs"], modal["onehot"], modal["oc"]
    Eh, hidx, Phi1, Ssup = modal["Eh"], modal["hidx"], modal["Phi1"], modal["Ssup"]
    n = grid.n_steps
    out_delta = np.empty((B, n))
    out_rate = np.empty((B, n))
    lower = np.zeros((B, 3))
    contrib = np.zeros((B, 3, 3))
    predicted = np.zeros((B, 3))
    n_def = m + max(grid.alpha.shape[1], grid.mz.shape[1])
    pw = np.arange(n_def + 1, dtype=float)
    frac = np.linspace(0.0, 1.0, S + 1)
    wc = q_c[:, 1]
    rw = r[:, 1]
    for i in range(n):
        h, hu = grid.h[i], grid.h_up[i]
        al, alr = grid.alpha[i], grid.alpha_rad[i]
        mz, mzr = grid.mz[i], grid.mz_rad[i]
        coef = np.zeros((n_def + 2, B, 20))
        coef[0] = Y
        na = len(al)
        for k in range(m):
            acc = np.einsum("bij,bj->bi", M, coef[k])
            conv = al[0] * coef[k][:, D_IDX]
            for j in range(1, min(k, na - 1) + 1):
                conv = conv + al[j] * coef[k - j][:, D_IDX]
            acc[:, P_IDX] += conv
            acc[:, E_IDX] -= kd * conv
            if k < len(mz):
                acc[:, 1] += mz[k]
                acc[:, 4] -= kd * mz[k]
            coef[k + 1] = acc / (k + 1)
        # defect coefficients r_k = (k+1) Y_{k+1} - (A Y)_k - g_k, all k at once, with the
        # rounding of their float evaluation (gamma times the same sums in absolute value)
        # and the radii of the exact data (a and M_z coefficients)
        cf = coef[:n_def + 1]
        acf = np.abs(cf)
        acc = np.einsum("bij,kbj->kbi", M, cf)
        mag = np.einsum("bij,kbj->kbi", absM, acf)
        conv = np.zeros((n_def + 1, B, 4))
        aconv = np.zeros((n_def + 1, B, 4))
        radconv = np.zeros((n_def + 1, B, 4))
        for j in range(na):
            conv[j:] += al[j] * cf[:n_def + 1 - j][:, :, D_IDX]
            aconv[j:] += (abs(al[j]) + alr[j]) * acf[:n_def + 1 - j][:, :, D_IDX]
            radconv[j:] += alr[j] * acf[:n_def + 1 - j][:, :, D_IDX]
        acc[:, :, P_IDX] += conv
        acc[:, :, E_IDX] -= kd * conv
        mag[:, :, P_IDX] += aconv
        mag[:, :, E_IDX] += abs(kd) * aconv
        rad = np.zeros_like(mag)
        rad[:, :, P_IDX] = radconv
        rad[:, :, E_IDX] = abs(kd) * radconv
        nm_ = len(mz)
        acc[:nm_, :, 1] += mz[:, None]
        acc[:nm_, :, 4] -= kd * mz[:, None]
        mag[:nm_, :, 1] += (np.abs(mz) + mzr)[:, None]
        mag[:nm_, :, 4] += abs(kd) * (np.abs(mz) + mzr)[:, None]
        rad[:nm_, :, 1] += mzr[:, None]
        rad[:nm_, :, 4] += abs(kd) * mzr[:, None]
        kk = np.arange(1, n_def + 2, dtype=float)[:, None, None]
        nxt = coef[1:n_def + 2]
        res = np.abs(kk * nxt - acc)
        mag_def = GAMMA * (kk * np.abs(nxt) + mag) + rad
        hp = hu ** pw
        D = _up(np.einsum("k,kbi->bi", hp, _up(res + mag_def)))          # sup |r| (B, 20)
        C = coef[:m + 1]
        absC = np.abs(C)
        d1 = _up(np.einsum("k,kbi->bi", pw[1:m + 1] * hp[:m], absC[1:]))   # sup |p'|
        d2 = _up(np.einsum("k,kbi->bi", pw[2:m + 1] * pw[1:m] * hp[:m - 1], absC[2:]))
        # outputs at the samples
        sp = (frac * h)[:, None] ** pw[None, :m + 1]                     # (S+1, m+1)
        vals = np.einsum("jk,kbi->jbi", sp, C)                            # (S+1, B, 20)
        verr = _up(GAMMA * np.einsum("jk,kbi->jbi", sp, absC) + grid.dh[i] * d1[None])
        av = _up(np.abs(vals) + verr)
        # sup on the step: within half a sample spacing of a sample, |p'| at most d1
        Vsup = _up(av.max(axis=0) + (0.5 * hu / S) * d1)
        # nominal error (P-norm per block), Gronwall on the step
        mu_i = mu[:, grid.segment[i]]
        phi = _up(np.exp(mu_i * hu)) if phi_table is None else phi_table[:, i]
        phip = np.maximum(1.0, phi)
        Db = _pnorm(absT, D.reshape(B, N_BLOCKS, 5))
        Es = np.empty_like(E)
        En = np.empty_like(E)
        Es[:, 0] = _up(phip * (E[:, 0] + hu * Db[:, 0]))
        En[:, 0] = _up(phi * E[:, 0] + phip * hu * Db[:, 0])
        for k in range(1, N_BLOCKS):
            f = _up(Db[:, k] + nA[:, k - 1] * Es[:, 0])
            Es[:, k] = _up(phip * (E[:, k] + hu * f))
            En[:, k] = _up(phi * E[:, k] + phip * hu * f)
        # componentwise sup of x_c and s_k on the step
        Xs = _up(Vsup.reshape(B, N_BLOCKS, 5) + dinv[:, None, :] * Es[:, :, None])
        X, Sk = Xs[:, 0], Xs[:, 1:]
        rz = r[:, 2]
        # |dA_q| applied to each |s_k| (k: the sensitivity, j: the matrix A_j), vectorised:
        # |A_g| v = v4 e4; |A_w| v = v3 e2 + (|kp| v0 + |kd| v1 + v2 + 2 zeta v3 + v4) e3;
        # |A_z| v = 2 omega v3 e3; |A_wz| v = 2 v3 e3
        zc, w2 = q_c[:, 2, None], 2.0 * q_c[:, 1, None]
        s3 = Sk[..., 3]
        lin = (abs(kp) * Sk[..., 0] + abs(kd) * Sk[..., 1] + Sk[..., 2] + 2.0 * zc * s3
               + Sk[..., 4])
        pj = np.zeros((B, 3, 3, 5))        # [b, k, j]: r_j |A_j| s_k (A_wz with j = zeta)
        pj[:, :, 0, 4] = r[:, 0, None] * Sk[..., 4]
        pj[:, :, 1, 2] = rw[:, None] * s3
        pj[:, :, 1, 3] = rw[:, None] * lin
        pj[:, :, 2, 3] = rz[:, None] * (w2 + 2.0 * rw[:, None]) * s3
        pj = _up(pj)
        wz_x = np.zeros((B, 5))
        wz_x[:, 3] = _up(2.0 * rw * rz * X[:, 3])
        rk = r[:, :, None, None] * pj      # the forcing r_k r_j |A_j| s_k
        F = _up(wz_x + _up(rk.sum(axis=(1, 2))))
        Fk = 0.5 * (rk.sum(axis=2) + rk.sum(axis=1))      # attributed to each parameter
        Fk[:, 1] += 0.5 * wz_x
        Fk[:, 2] += 0.5 * wz_x
        beta = float(grid.band[i])
        if beta > 0:
            band = _abs_apply("a", X, kp, kd, q_c)
            for k in range(3):
                band = band + r[:, k, None] * _abs_apply("a", Sk[:, k], kp, kd, q_c)
            F = _up(F + beta * _up(band))
        G = _up(np.einsum("bij,bj->bi", Wabs, F))
        phib = _up(np.sqrt(_up(np.einsum("bi,bik->bk", G * G, onehot))))
        sg = grid.segment[i]
        forced = np.einsum("bij,bj->bi", Phi1[:, sg], phib)
        rho_s = _up(np.einsum("bij,bj->bi", Ssup[:, sg], rho) + forced)
        rho_n = _up(np.einsum("bij,bj->bi", Eh[:, sg, hidx[i]], rho) + forced)
        rem_s = _up(np.einsum("bok,bk->bo", oc, rho_s))
        rem_n = _up(np.einsum("bok,bk->bo", oc, rho_n))
        Gk = np.einsum("bij,bkj->bki", Wabs, Fk)
        phik = np.sqrt(np.einsum("bki,bil->bkl", Gk * Gk, onehot))
        fk = np.einsum("bij,bkj->bki", Phi1[:, sg], phik)
        rho_k_s = np.einsum("bij,bkj->bki", Ssup[:, sg], rho_k) + fk
        rho_k = np.einsum("bij,bkj->bki", Eh[:, sg, hidx[i]], rho_k) + fk
        share = np.maximum(share, np.einsum("bol,bkl->bok", oc, rho_k_s))
        x = av[..., 0:5]
        s = [av[..., 5 * k:5 * k + 5] for k in (1, 2, 3)]
        tail = _up(Es[:, 0] + (r * Es[:, 1:]).sum(axis=1))   # (B,)
        spacing = hu / S
        curv = spacing**2 / 8.0
        dd = d2.reshape(B, N_BLOCKS, 5)
        # delta = z2
        yd = x[..., 2] + sum(r[:, k] * s[k][..., 2] for k in range(3))
        yd2 = dd[:, 0, 2] + sum(r[:, k] * dd[:, k + 1, 2] for k in range(3))
        out_delta[:, i] = _up(yd.max(axis=0) + curv * yd2 + cstar[:, 0] * tail + rem_s[:, 0])
        predicted[:, 0] = np.maximum(predicted[:, 0], yd.max(axis=0))
        # delta' = omega w, omega = wc + dw
        xw = x[..., 3]
        sw = [s[k][..., 3] for k in range(3)]
        yr = (wc * xw + r[:, 0] * wc * sw[0] + r[:, 1] * (wc * sw[1] + xw) + r[:, 2] * wc * sw[2]
              + rw * sum(r[:, k] * sw[k] for k in range(3)))
        ddw = [dd[:, k, 3] for k in range(4)]
        yr2 = (wc + rw) * (ddw[0] + sum(r[:, k] * ddw[k + 1] for k in range(3)))
        predicted[:, 1] = np.maximum(predicted[:, 1], yr.max(axis=0))
        out_rate[:, i] = _up(yr.max(axis=0) + curv * yr2
                             + (wc + rw) * (cstar[:, 1] * tail + rem_s[:, 1]))
        # psi(t1) at the last node
        if i == n - 1:
            yp = x[-1, :, 0] + sum(r[:, k] * s[k][-1, :, 0] for k in range(3))
            psi_t1 = _up(yp + cstar[:, 2] * _up(En[:, 0] + (r * En[:, 1:]).sum(axis=1))
                         + rem_n[:, 2])
            lower[:, 2] = np.abs(vals[-1, :, 0])
            predicted[:, 2] = yp
        lower[:, 0] = np.maximum(lower[:, 0], np.abs(vals[..., 2]).max(axis=0))
        lower[:, 1] = np.maximum(lower[:, 1], np.abs(wc * vals[..., 3]).max(axis=0))
        for k in range(3):
            contrib[:, 0, k] = np.maximum(contrib[:, 0, k], r[:, k] * s[k][..., 2].max(axis=0))
            contrib[:, 1, k] = np.maximum(contrib[:, 1, k],
                                          r[:, k] * wc * s[k][..., 3].max(axis=0))
            if i == n - 1:
                contrib[:, 2, k] = r[:, k] * s[k][-1, :, 0]
        # next node: the polynomial at h, with its rounding and the step's mismatch
        Ynext = np.einsum("k,kbi->bi", h ** pw[:m + 1], C)
        jump = _up(GAMMA * np.einsum("k,kbi->bi", hp[:m + 1], absC) + grid.dh[i] * d1)
        Jb = _pnorm(absT, jump.reshape(B, N_BLOCKS, 5))
        E = _up(En + Jb)
        rho = rho_n
        Y = Ynext
    share[:, 1] *= (wc + rw)[:, None]
    return {"delta": out_delta, "rate": out_rate, "psi_t1": psi_t1, "lower": lower,
            "predicted": predicted, "contrib": contrib + share}

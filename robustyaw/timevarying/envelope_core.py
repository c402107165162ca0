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

Bound, for ``q = q_c + dq``, ``|dq_k| <= r_k`` (a second-order Taylor model in q with
a rigorous third-order remainder):

1. ``x_c`` (the centre member along the nominal ``a(t)``), its sensitivities
   ``s_k = dx/dq_k`` (``s_k' = A s_k + A_k x_c``) and its second derivatives
   ``u_kl = d2x/dq_k dq_l`` (``u_kl' = A u_kl + A_k s_l + A_l s_k``, plus ``A_oz x_c`` for
   the pair ``(omega, zeta)``; six pairs) solve one linear system of 50 states. It is
   integrated by a Taylor series method of degree ``m`` on a fixed grid; on each step
   the polynomial ``p(s)`` has a defect ``r = p' - A p - g`` computed exactly from its
   coefficients (the shifted coefficients of ``a`` and ``M_z`` are exact rationals
   enclosed in balls; the rounding of every float sum carries Higham's a-priori bound
   ``gamma_K``). The error ``x - p`` obeys ``e' = A e - r`` and is bounded by Gronwall's
   lemma in the weighted norm ``|v|_P = |T v|_2`` (``P = T'T``), with a log-norm bound
   ``mu`` such that ``A'P + PA <= 2 mu P`` on each time segment (block by block: the
   error of a block is forced by those of the blocks it is coupled to).
2. The remainder ``R = x - x_c - sum_k dq_k s_k - Q2``, ``Q2 = (1/2) sum_kl dq_k dq_l
   u_kl``, obeys ``R' = A(q, a) R + (A(q) - A(q_c)) Q2 + d_omega d_zeta A_oz sum_k dq_k
   s_k + (a - a_nom) E_a (x_c + sum_k dq_k s_k + Q2)``: third order in the box's width
   (plus the a band). The second-order terms are integrated with their signs, so the
   cancellations of the true response are kept; only the third-order forcing is taken
   in absolute value. ``R`` is bounded by a comparison system of block norms in the
   modal coordinates of the centre member
   (:mod:`robustyaw.timevarying.envelope_modal`), whose Metzler matrix is certified at
   the 16 vertices of the box of ``(g, omega, zeta, a)`` of each segment (the largest
   eigenvalue and the norm of a multi-affine matrix function are convex along each
   coordinate, so their maxima over the box are at vertices); a forcing on the fast
   first actuator stage then decays at its own rate ``1/tau1``.
3. An output ``y = c(q) z`` (delta, w times omega, psi) is bounded on each step by the
   Taylor model (``|c x_c| + sum_k r_k |c s_k| + sum_kl c_kl r_k r_l |c u_kl|``) evaluated
   exactly at ``S + 1`` points of the step, plus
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
from dataclasses import dataclass

import numpy as np

from robustyaw.timevarying.envelope_grid import UP, EnvelopeGrid, _up, make_grid, round_up

__all__ = ["EnvelopeGrid", "BoxSet", "make_grid", "make_boxes", "propagate", "vertex_matrices",
           "loop_matrix", "round_up", "UP", "N_STATES"]

N_STATES = 5
PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))   # second-order sensitivities
PAIR_C = np.array([0.5 if k == l else 1.0 for k, l in PAIRS])  # their Taylor factors
N_BLOCKS = 10                        # x_c, the three sensitivities s_k and the six u_kl
# share of a third-order term r_j r_k r_l (j: the matrix, (k, l): the pair) per parameter m
_ATTRIBUTE = np.array([[[((m == j) + (m == k) + (m == l)) / 3.0 for k, l in PAIRS]
                        for j in range(3)] for m in range(3)])
_U = 2.0**-53
GAMMA = 256 * _U                     # >= gamma_K for every K <= 200 operations
B_DIST = (0.0, 1.0, 0.0, 0.0)        # disturbance direction, last entry -Kd
D_IDX = 2 + 5 * np.arange(N_BLOCKS)  # delta in each block of the 50 states
P_IDX = D_IDX - 1                    # psi'' = a delta
E_IDX = D_IDX + 2                    # eps' = ... - Kd a delta
# the same indices as strided slices (views, not gathered copies, in the stepping loop)
D_SL, P_SL, E_SL = slice(2, None, 5), slice(1, None, 5), slice(4, None, 5)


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


def _couple(k: int, v: np.ndarray, kp: float, kd: float, q_c: np.ndarray,
            absolute: bool) -> np.ndarray:
    """``A_k v`` (or ``|A_k| v`` with ``absolute``) for ``k`` in g, omega, zeta, omega-zeta.

    ``A_g v = -v4 e4``, ``A_w v = v3 e2 + (kp v0 + kd v1 - v2 - 2 zeta v3 + v4) e3``,
    ``A_z v = -2 omega v3 e3``, ``A_wz v = -2 v3 e3`` (``v``: (..., B, 5)).
    """
    out = np.zeros_like(v)
    z, w = q_c[:, 2], q_c[:, 1]
    if k == 0:
        out[..., 4] = v[..., 4] if absolute else -v[..., 4]
    elif k == 1:
        out[..., 2] = v[..., 3]
        if absolute:
            out[..., 3] = (abs(kp) * v[..., 0] + abs(kd) * v[..., 1] + v[..., 2]
                           + 2.0 * z * v[..., 3] + v[..., 4])
        else:
            out[..., 3] = kp * v[..., 0] + kd * v[..., 1] - v[..., 2] - 2.0 * z * v[..., 3] \
                + v[..., 4]
    elif k == 2:
        out[..., 3] = (2.0 if absolute else -2.0) * w * v[..., 3]
    else:
        out[..., 3] = (2.0 if absolute else -2.0) * v[..., 3]
    return out


def _block_apply(A0: np.ndarray, Y: np.ndarray, kp: float, kd: float, q_c: np.ndarray,
                 absolute: bool = False) -> np.ndarray:
    """The a-free part of the 50-state matrix applied to ``Y`` (..., B, 50).

    Ten diagonal blocks ``A(q_c, 0)`` (``A0``, (B, 5, 5)) and the couplings of the
    sensitivities (:func:`_couple`): ``s_k' += A_k x`` and ``u_kl' += A_k s_l + A_l s_k
    (+ A_wz x for the pair omega, zeta)``. With ``absolute`` the same sums with every term
    in absolute value (``|A| |Y|``, for the rounding bounds).
    """
    Yb = Y.reshape(Y.shape[:-1] + (N_BLOCKS, 5))
    out = np.einsum("bij,...bkj->...bki", A0, Yb)
    for k in range(3):
        out[..., 1 + k, :] += _couple(k, Yb[..., 0, :], kp, kd, q_c, absolute)
    for p, (k, l) in enumerate(PAIRS):
        out[..., 4 + p, :] += _couple(k, Yb[..., 1 + l, :], kp, kd, q_c, absolute) \
            + _couple(l, Yb[..., 1 + k, :], kp, kd, q_c, absolute)
        if (k, l) == (1, 2):
            out[..., 4 + p, :] += _couple(3, Yb[..., 0, :], kp, kd, q_c, absolute)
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
        ``sqrt(P^-1_ii)``; ``nA`` (B, 4): upper bounds of ``|T A_k T^-1|_2`` (``A_g``,
        ``A_w``, ``A_z``, ``A_wz``).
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
        member's sampled values ``lower`` (B, 3), the Taylor model's maximum over
        the box ``predicted`` (B, 3; an estimate, not a bound), the contribution of
        each parameter (first order plus its share of the remainder) ``contrib``
        (B, 3 outputs, 3 parameters), for the choice of the bisection, and ``psi_parts``
        (B, 3): the ``psi(t1)`` bound split into Taylor model, nominal error, remainder.
    """
    B = len(boxes)
    m = int(degree)
    S = int(samples)
    q_c, r = boxes.q_c, boxes.r
    A0 = loop_matrix(kp, kd, q_c, np.zeros(B))
    ns = 5 * N_BLOCKS
    unit = np.broadcast_to(np.eye(ns)[:, None, :], (ns, B, ns))
    M = np.ascontiguousarray(np.transpose(_block_apply(A0, unit, kp, kd, q_c), (1, 2, 0)))
    absM = np.ascontiguousarray(np.transpose(
        _block_apply(np.abs(A0), unit, kp, kd, q_c, absolute=True), (1, 2, 0)))
    MT = np.ascontiguousarray(np.transpose(M, (0, 2, 1)))        # for the batched products
    absMT = np.ascontiguousarray(np.transpose(absM, (0, 2, 1)))
    absT, cstar, dinv, nA = norms["absT"], norms["cstar"], norms["dinv"], norms["nA"]
    Y = np.zeros((B, ns))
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
    rz = r[:, 2]
    zc, w2 = q_c[:, 2, None], 2.0 * q_c[:, 1, None]
    # weights of the blocks in an output: 1, r_k, c_kl r_k r_l (rounded up)
    rr = _up(PAIR_C * np.stack([r[:, k] * r[:, l] for k, l in PAIRS], axis=1))
    wt = np.concatenate([np.ones((B, 1)), r, rr], axis=1)
    for i in range(n):
        h, hu = grid.h[i], grid.h_up[i]
        al, alr = grid.alpha[i], grid.alpha_rad[i]
        mz, mzr = grid.mz[i], grid.mz_rad[i]
        coef = np.zeros((n_def + 2, B, ns))
        coef[0] = Y
        na = len(al)
        for k in range(m):
            acc = np.matmul(M, coef[k][..., None])[..., 0]
            conv = al[0] * coef[k][:, D_SL]
            for j in range(1, min(k, na - 1) + 1):
                conv = conv + al[j] * coef[k - j][:, D_SL]
            acc[:, P_SL] += conv
            acc[:, E_SL] -= kd * conv
            if k < len(mz):
                acc[:, 1] += mz[k]
                acc[:, 4] -= kd * mz[k]
            coef[k + 1] = acc / (k + 1)
        # defect coefficients r_k = (k+1) Y_{k+1} - (A Y)_k - g_k, all k at once, with the
        # rounding of their float evaluation (gamma times the same sums in absolute value)
        # and the radii of the exact data (a and M_z coefficients)
        cf = coef[:n_def + 1]
        acf = np.abs(cf)
        acc = np.matmul(cf.transpose(1, 0, 2), MT).transpose(1, 0, 2)
        mag = np.matmul(acf.transpose(1, 0, 2), absMT).transpose(1, 0, 2)
        conv = np.zeros((n_def + 1, B, N_BLOCKS))
        aconv = np.zeros((n_def + 1, B, N_BLOCKS))
        radconv = np.zeros((n_def + 1, B, N_BLOCKS))
        for j in range(na):
            conv[j:] += al[j] * cf[:n_def + 1 - j][:, :, D_SL]
            aconv[j:] += (abs(al[j]) + alr[j]) * acf[:n_def + 1 - j][:, :, D_SL]
            radconv[j:] += alr[j] * acf[:n_def + 1 - j][:, :, D_SL]
        acc[:, :, P_SL] += conv
        acc[:, :, E_SL] -= kd * conv
        mag[:, :, P_SL] += aconv
        mag[:, :, E_SL] += abs(kd) * aconv
        rad = np.zeros_like(mag)
        rad[:, :, P_SL] = radconv
        rad[:, :, E_SL] = abs(kd) * radconv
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
        D = _up(np.einsum("k,kbi->bi", hp, _up(res + mag_def)))          # sup |r| (B, 50)
        C = coef[:m + 1]
        absC = np.abs(C)
        d1 = _up(np.einsum("k,kbi->bi", pw[1:m + 1] * hp[:m], absC[1:]))   # sup |p'|
        d2 = _up(np.einsum("k,kbi->bi", pw[2:m + 1] * pw[1:m] * hp[:m - 1], absC[2:]))
        # outputs at the samples
        sp = (frac * h)[:, None] ** pw[None, :m + 1]                     # (S+1, m+1)
        vals = np.tensordot(sp, C, axes=1)                            # (S+1, B, 50)
        verr = _up(GAMMA * np.tensordot(sp, absC, axes=1) + grid.dh[i] * d1[None])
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
            if k < 4:      # s_k' = A s_k + A_k x_c
                f = _up(Db[:, k] + nA[:, k - 1] * Es[:, 0])
            else:          # u_kl' = A u_kl + A_k s_l + A_l s_k (+ A_wz x_c)
                a, c = PAIRS[k - 4]
                f = _up(Db[:, k] + nA[:, a] * Es[:, 1 + c] + nA[:, c] * Es[:, 1 + a]
                        + (nA[:, 3] * Es[:, 0] if (a, c) == (1, 2) else 0.0))
            Es[:, k] = _up(phip * (E[:, k] + hu * f))
            En[:, k] = _up(phi * E[:, k] + phip * hu * f)
        # componentwise sup of x_c, s_k and u_kl on the step
        Xs = _up(Vsup.reshape(B, N_BLOCKS, 5) + dinv[:, None, :] * Es[:, :, None])
        X, Sk = Xs[:, 0], Xs[:, 1:4]
        Up = _up(rr[:, :, None] * Xs[:, 4:])          # (B, 6, 5): |c_kl dq_k dq_l u_kl|
        Uq = _up(Up.sum(axis=1))                       # the second-order term, componentwise
        # the third-order forcing (A(q) - A_c) Q2 + d_omega d_zeta A_wz sum_k dq_k s_k, with
        # |A_g| v = v4 e4; |A_w| v = v3 e2 + (|kp| v0 + |kd| v1 + v2 + 2 zeta v3 + v4) e3;
        # |A_z + d_omega A_wz| v <= 2 (omega + r_omega) v3 e3; |A_wz| v = 2 v3 e3
        terms = np.zeros((B, 3, 6, 5))                 # [b, j, pair]: r_j |A_j| |pair term|
        terms[:, 0, :, 4] = r[:, 0, None] * Up[..., 4]
        terms[:, 1, :, 2] = rw[:, None] * Up[..., 3]
        terms[:, 1, :, 3] = rw[:, None] * (abs(kp) * Up[..., 0] + abs(kd) * Up[..., 1]
                                           + Up[..., 2] + 2.0 * zc * Up[..., 3] + Up[..., 4])
        terms[:, 2, :, 3] = rz[:, None] * (w2 + 2.0 * rw[:, None]) * Up[..., 3]
        terms = _up(terms)
        wz_s = _up(2.0 * (rw * rz)[:, None] * r * Sk[..., 3])      # (B, 3) on state 3
        F = _up(terms.sum(axis=(1, 2)))
        F[:, 3] = _up(F[:, 3] + _up(wz_s.sum(axis=1)))
        Fk = np.einsum("mjp,bjpi->bmi", _ATTRIBUTE, terms)        # attributed to each parameter
        Fk[:, :, 3] += (wz_s + wz_s.sum(axis=1, keepdims=True) * np.array([0.0, 1.0, 1.0])) / 3.0
        beta = float(grid.band[i])
        if beta > 0:
            band = _abs_apply("a", X, kp, kd, q_c) + _abs_apply("a", Uq, kp, kd, q_c)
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
        avb = av.reshape(S + 1, B, N_BLOCKS, 5)
        tail = _up((wt * Es).sum(axis=1))                 # (B,)
        spacing = hu / S
        curv = spacing**2 / 8.0
        dd = d2.reshape(B, N_BLOCKS, 5)
        # delta = z2
        yd = np.einsum("jbk,bk->jb", avb[..., 2], wt)
        yd2 = (wt * dd[:, :, 2]).sum(axis=1)
        out_delta[:, i] = _up(yd.max(axis=0) + curv * yd2 + cstar[:, 0] * tail + rem_s[:, 0])
        predicted[:, 0] = np.maximum(predicted[:, 0], yd.max(axis=0))
        # delta' = omega w, omega = wc + dw
        xw = avb[..., 0, 3]
        sw = [avb[..., 1 + k, 3] for k in range(3)]
        yr = (wc * xw + r[:, 0] * wc * sw[0] + r[:, 1] * (wc * sw[1] + xw) + r[:, 2] * wc * sw[2]
              + rw * sum(r[:, k] * sw[k] for k in range(3))
              + (wc + rw) * np.einsum("jbp,bp->jb", avb[..., 4:, 3], rr))
        yr2 = (wc + rw) * (wt * dd[:, :, 3]).sum(axis=1)
        predicted[:, 1] = np.maximum(predicted[:, 1], yr.max(axis=0))
        out_rate[:, i] = _up(yr.max(axis=0) + curv * yr2
                             + (wc + rw) * (cstar[:, 1] * tail + rem_s[:, 1]))
        # psi(t1) at the last node
        if i == n - 1:
            yp = (wt * avb[-1, :, :, 0]).sum(axis=1)
            psi_t1 = _up(yp + cstar[:, 2] * _up((wt * En).sum(axis=1)) + rem_n[:, 2])
            lower[:, 2] = np.abs(vals[-1, :, 0])
            predicted[:, 2] = yp
            psi_parts = np.stack([yp, psi_t1 - yp - rem_n[:, 2], rem_n[:, 2]], axis=1)
        lower[:, 0] = np.maximum(lower[:, 0], np.abs(vals[..., 2]).max(axis=0))
        lower[:, 1] = np.maximum(lower[:, 1], np.abs(wc * vals[..., 3]).max(axis=0))
        for k in range(3):
            contrib[:, 0, k] = np.maximum(contrib[:, 0, k],
                                          r[:, k] * avb[..., 1 + k, 2].max(axis=0))
            contrib[:, 1, k] = np.maximum(contrib[:, 1, k],
                                          r[:, k] * wc * avb[..., 1 + k, 3].max(axis=0))
            if i == n - 1:
                contrib[:, 2, k] = r[:, k] * avb[-1, :, 1 + k, 0]
        # next node: the polynomial at h, with its rounding and the step's mismatch
        Ynext = np.einsum("k,kbi->bi", h ** pw[:m + 1], C)
        jump = _up(GAMMA * np.einsum("k,kbi->bi", hp[:m + 1], absC) + grid.dh[i] * d1)
        Jb = _pnorm(absT, jump.reshape(B, N_BLOCKS, 5))
        E = _up(En + Jb)
        rho = rho_n
        Y = Ynext
    share[:, 1] *= (wc + rw)[:, None]
    return {"delta": out_delta, "rate": out_rate, "psi_t1": psi_t1, "lower": lower,
            "predicted": predicted, "contrib": contrib + share, "psi_parts": psi_parts}

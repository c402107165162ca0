"""The remainder's comparison system: block norms in modal coordinates (vector Lyapunov functions).

The remainder ``R`` of the envelope's Taylor model obeys ``R' = A(q, a(t)) R + F(t)``.
One quadratic norm cannot see that a forcing on the fast first actuator stage (rate
``1/tau1``, up to 1000 1/s) dies out in milliseconds: its log-norm is the slowest rate.
Here, per sub-box, ``y = W R`` with ``W`` the inverse of the real modal basis of the
centre member, split into blocks (one per real eigenvalue, one per complex pair). Each
block's Euclidean norm obeys (Dini derivative)

    d|y_k|/dt <= M_kk |y_k| + sum_{l != k} M_kl |y_l| + |(W F)_k|,

with ``M_kk >= lambda_max(sym(W A W^-1)_kk)`` and ``M_kl >= |(W A W^-1)_kl|_F`` over the
segment's box of ``(1/tau1, 1/tau2, zeta, a)`` (both convex in ``A``, ``A`` multi-affine:
the vertices suffice). ``M`` is Metzler, so ``rho' = M rho + phi`` with ``phi >= |(W F)_k|``
majorises the block norms (the comparison principle), and over a step
``rho(t_i + s) <= exp(M s) rho_i + int_0^s exp(M u) du phi``, all non-negative: the
step matrices are ``exp(M h)`` for the exact steps, ``int_0^h exp(M u) du`` (from the
exponential of ``[[M, I], [0, 0]] h``) and ``exp((max(D, 0) + N) h)`` (``M = D + N``
diagonal plus off-diagonal) for the supremum inside a step. In balls, every exponential
is python-flint's rigorous ``arb_mat.exp``.

References
----------
G. Soderlind, "The logarithmic norm. History and modern theory", BIT 46, 2006, section 4
(vector-valued norms and the comparison with a Metzler system). V. Lakshmikantham,
S. Leela, *Differential and Integral Inequalities*, vol. 1, Academic Press, 1969
(comparison principle for quasi-monotone systems).
"""

from __future__ import annotations

import math

import flint
import numpy as np
import scipy.linalg

from robustyaw.analyses.balls import precision, proven_definite
from robustyaw.timevarying.envelope_core import UP, BoxSet, loop_matrix, vertex_matrices

__all__ = ["modal_transform", "metzler", "metzler_check", "step_matrices", "modal_data"]

N = 5


def modal_transform(kp: float, kd: float, boxes: BoxSet, a_mid: float):
    """``(W, blk)``: inverse real modal basis of each centre member and the block of each state."""
    B = len(boxes)
    A = loop_matrix(kp, kd, boxes.q_c, np.full(B, a_mid))
    W = np.empty((B, N, N))
    blk = np.empty((B, N), dtype=int)
    for b in range(B):
        lam, vec = np.linalg.eig(A[b])
        order = np.argsort(lam.real + 1e-9 * lam.imag)
        cols, ids, used, k = [], [], set(), 0
        for i in order:
            if i in used:
                continue
            used.add(int(i))
            v = vec[:, i]
            if abs(lam[i].imag) > 1e-9 * (1.0 + abs(lam[i])):
                j = int(np.argmin(np.abs(lam - np.conj(lam[i])) + np.where(
                    np.arange(N) == i, np.inf, 0.0)))
                used.add(j)
                cols += [v.real / np.linalg.norm(v), v.imag / np.linalg.norm(v)]
                ids += [k, k]
            else:
                cols.append(v.real / np.linalg.norm(v.real))
                ids.append(k)
            k += 1
        V = np.array(cols).T
        W[b] = np.linalg.inv(V)
        blk[b] = ids
    return W, blk


def _blocks(blk_row) -> list[list[int]]:
    return [[i for i in range(N) if blk_row[i] == k] for k in range(N)]


def _block_bounds(At: np.ndarray, blocks: list[list[int]]) -> np.ndarray:
    """Metzler entries of the matrices ``At`` (..., 5, 5): (..., 5, 5) block-indexed."""
    out = np.zeros(At.shape[:-2] + (N, N))
    for k, bk in enumerate(blocks):
        if not bk:
            continue
        for m, bm in enumerate(blocks):
            if not bm:
                continue
            sub = At[..., bk, :][..., :, bm]
            if k == m:
                sym = 0.5 * (sub + np.swapaxes(sub, -1, -2))
                out[..., k, k] = np.linalg.eigvalsh(sym)[..., -1]
            else:
                out[..., k, m] = np.sqrt((sub**2).sum(axis=(-1, -2)))
    return out


def metzler(kp, kd, boxes: BoxSet, W, blk, a_lo, a_hi) -> np.ndarray:
    """Float vertex maxima of the Metzler entries, (B, n_seg, 5, 5)."""
    V = vertex_matrices(kp, kd, boxes, a_lo, a_hi)                 # (B, S, 16, 5, 5)
    Wi = np.linalg.inv(W)
    At = np.einsum("bij,bsvjk,bkl->bsvil", W, V, Wi)
    return np.stack([_block_bounds(At[b], _blocks(blk[b])).max(axis=1)
                     for b in range(len(boxes))])


def _upper(x: flint.arb) -> float:
    u = float(x.mid()) + float(x.rad())
    return float(np.nextafter(u * UP, np.inf)) if math.isfinite(u) else math.inf


def metzler_check(kp, kd, boxes: BoxSet, W, blk, a_lo, a_hi, M, rigorous: bool) -> float:
    """Largest violation (<= 0 passes) of the stored Metzler bounds ``M`` at the vertices.

    With ``rigorous``, every entry is proven in balls; an entry not proven counts as a
    violation of 1.
    """
    worst = float((metzler(kp, kd, boxes, W, blk, a_lo, a_hi) - M).max())
    if not rigorous or worst > 0:
        return worst
    from robustyaw.timevarying.envelope_checks import ball_vertices

    with precision():
        for b in range(len(boxes)):
            Wb = flint.arb_mat(W[b].tolist())
            Wi = Wb.inv()
            blocks = _blocks(blk[b])
            for s in range(len(a_lo)):
                for Av in ball_vertices(kp, kd, boxes, a_lo, a_hi, b, s):
                    At = Wb * Av * Wi
                    for k, bk in enumerate(blocks):
                        for m, bm in enumerate(blocks):
                            if not bk or not bm:
                                continue
                            bound = flint.arb(float(M[b, s, k, m]))
                            if k == m:
                                X = flint.arb_mat(len(bk), len(bk))
                                for i, ii in enumerate(bk):
                                    for j, jj in enumerate(bk):
                                        X[i, j] = -0.5 * (At[ii, jj] + At[jj, ii])
                                    X[i, i] += bound
                                ok = proven_definite(X)
                            else:
                                f = sum((At[ii, jj] ** 2 for ii in bk for jj in bm),
                                        flint.arb(0))
                                ok = bool(f <= bound * bound) and bound >= 0
                            if not ok:
                                return 1.0
    return worst


def _expm_upper(X: np.ndarray, scale: float, cols=None) -> np.ndarray:
    """Proven elementwise upper bounds of ``expm(X scale)`` (the product in balls too)."""
    with precision():
        e = (flint.arb_mat(X.tolist()) * flint.arb(float(scale))).exp()
        n = X.shape[0]
        cols = range(n) if cols is None else cols
        return np.array([[_upper(e[i, j]) for j in cols] for i in range(len(cols))])


def step_matrices(M: np.ndarray, grid, rigorous: bool):
    """``(Eh, hidx, Phi1, Ssup)`` of :func:`robustyaw.timevarying.envelope_core.propagate`."""
    B, S = M.shape[:2]
    nodes = grid.nodes
    if rigorous:
        with precision():
            exact = [flint.arb(float(nodes[i + 1])) - flint.arb(float(nodes[i]))
                     for i in range(len(nodes) - 1)]
        keys = [(float(e.mid()), float(e.rad())) for e in exact]
    else:
        keys = [(float(h), 0.0) for h in grid.h]
    distinct = sorted(set(keys))
    hidx = np.array([distinct.index(k) for k in keys])
    hmax = float(grid.h_up.max())
    Eh = np.empty((B, S, len(distinct), N, N))
    Phi1 = np.empty((B, S, N, N))
    Ssup = np.empty((B, S, N, N))
    D = np.diagonal(M, axis1=-2, axis2=-1)
    Mplus = M - np.einsum("bsi,ij->bsij", D, np.eye(N)) + np.einsum(
        "bsi,ij->bsij", np.maximum(D, 0.0), np.eye(N))
    aug = np.zeros((B, S, 2 * N, 2 * N))
    aug[..., :N, :N] = M * hmax
    aug[..., :N, N:] = np.eye(N) * hmax
    if not rigorous:
        for j, (h, _) in enumerate(distinct):
            Eh[:, :, j] = scipy.linalg.expm(M * h) * (1 + 1e-12)
        Phi1[:] = scipy.linalg.expm(aug)[..., :N, N:] * (1 + 1e-12)
        Ssup[:] = scipy.linalg.expm(Mplus * hmax) * (1 + 1e-12)
        return Eh, hidx, Phi1, Ssup
    with precision():
        # exact steps: difference of two doubles, exact at 128 bits
        hb = [exact[keys.index(k)] for k in distinct]
        for b in range(B):
            for s in range(S):
                Mb = flint.arb_mat(M[b, s].tolist())
                for j, h in enumerate(hb):
                    e = (Mb * h).exp()
                    Eh[b, s, j] = [[_upper(e[p, q]) for q in range(N)] for p in range(N)]
                unscaled = np.zeros((2 * N, 2 * N))
                unscaled[:N, :N] = M[b, s]
                unscaled[:N, N:] = np.eye(N)
                Phi1[b, s] = _expm_upper(unscaled, hmax, cols=range(N, 2 * N))[:N]
                Ssup[b, s] = _expm_upper(Mplus[b, s], hmax)
    return Eh, hidx, Phi1, Ssup


def modal_data(W, blk, M, grid, rigorous: bool) -> dict[str, np.ndarray]:
    """Everything the remainder of ``propagate`` needs, from ``W``, the blocks and ``M``."""
    B = len(W)
    onehot = np.zeros((B, N, N))
    onehot[np.arange(B)[:, None], np.arange(N)[None, :], blk] = 1.0
    oc = np.zeros((B, 3, N))
    for b in range(B):
        if rigorous:
            with precision():
                Wi = flint.arb_mat(W[b].tolist()).inv()
                for o, row in enumerate((2, 3, 0)):
                    for k in range(N):
                        idx = [i for i in range(N) if blk[b, i] == k]
                        if idx:
                            s2 = sum((Wi[row, i] ** 2 for i in idx), flint.arb(0))
                            oc[b, o, k] = _upper(s2.sqrt())
        else:
            Wi = np.linalg.inv(W[b])
            for o, row in enumerate((2, 3, 0)):
                for k in range(N):
                    idx = blk[b] == k
                    oc[b, o, k] = np.sqrt((Wi[row, idx] ** 2).sum()) * (1 + 1e-9)
    Eh, hidx, Phi1, Ssup = step_matrices(M, grid, rigorous)
    return {"Wabs": np.abs(W), "onehot": onehot, "oc": oc, "Eh": Eh, "hidx": hidx,
            "Phi1": Phi1, "Ssup": Ssup}

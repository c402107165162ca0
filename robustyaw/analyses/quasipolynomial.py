"""Numerical (sampled-evidence) tools for retarded quasi-polynomials.

A member of a delay family is ``p(s) = sum_i P_i(s) exp(-s tau_i)`` with ``P_0`` of
degree ``n`` and every other ``P_i`` of lower degree (retarded type). Two independent
numerical methods, both **evidence, not proof**:

- :func:`unstable_root_count`: the argument principle along the imaginary axis for
  ``f(s) = p(s) / (s + 1)^n``, analytic in the closed right half-plane and tending to
  the leading coefficient there (retarded type), so the number of roots with
  ``Re s > 0`` is ``-(1/pi)`` times the change of ``arg f(jw)`` over ``w in [0, inf)``
  (Stepan 1989). Vectorised over members; the frequency grid resolves the phase of
  every delay.
- :func:`spectral_roots`: the rightmost roots by Chebyshev collocation of the
  infinitesimal generator of the equivalent delay differential equation (companion
  form; Breda, Maset, Vermiglio 2005), spectrally accurate in the number of nodes.

References
----------
G. Stepan, *Retarded Dynamical Systems: Stability and Characteristic Functions*,
Longman 1989, ch. 2.
D. Breda, S. Maset, R. Vermiglio, SIAM J. Sci. Comput. 27 (2005) 482-495.
"""

from __future__ import annotations

import numpy as np

__all__ = ["unstable_root_count", "spectral_roots", "spectral_abscissa"]


def _dominance_frequency(coeffs, factor=2.0):
    """Per member: ``w`` beyond which ``|c_n| w^n > factor * sum_j A_j w^j``."""
    n = coeffs.shape[-1] - 1
    lead = np.abs(coeffs[:, 0, 0])
    A = np.abs(coeffs[:, :, 1:]).sum(axis=1)          # (K, n), highest (n-1) first
    j = np.arange(n - 1, -1, -1)
    m = np.maximum((A > 0).sum(axis=1), 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cand = (factor * m[:, None] * A / lead[:, None]) ** (1.0 / (n - j))[None, :]
    return np.where(A > 0, cand, 0.0).max(axis=1, initial=1.0)


def unstable_root_count(coeffs, delays, *, points_per_radian: float = 8.0,
                        max_points: int = 200_000, chunk: int = 4_000_000) -> np.ndarray:
    """Number of roots with ``Re s > 0`` per member (sampled evidence).

    Parameters
    ----------
    coeffs : array (K, n_terms, n+1)
        Coefficients, highest power first; term 0 undelayed, of degree ``n``.
    delays : array (K, n_terms)
        Each term's delay (>= 0).
    """
    coeffs = np.asarray(coeffs, dtype=float)
    delays = np.asarray(delays, dtype=float)
    K, nt, n1 = coeffs.shape
    if K == 0:
        return np.zeros(0, dtype=int)
    n = n1 - 1
    W = _dominance_frequency(coeffs)
    tmax = delays.max(axis=1)
    out = np.zeros(K, dtype=int)
    # grid per member: uniform on [0, 2W] fine enough for the fastest phase, then
    # geometric to 1e4 W (no phase ambiguity there: the principal term dominates)
    npts = np.clip(np.ceil(2 * W * np.maximum(tmax, 1.0 / np.maximum(W, 1e-300))
                           * points_per_radian), 800, max_points).astype(int)
    order = np.argsort(npts)
    for g in np.array_split(order, max(1, int(np.ceil(K * npts.max() / chunk)))):
        if not g.size:
            continue
        m = int(npts[g].max())
        u = np.linspace(0.0, 1.0, m)
        tail = np.geomspace(1.0, 1e4, 200)[1:]
        logu = np.geomspace(1e-7, 1.0, 1500)          # low frequencies, relative to 2W
        w = np.concatenate([2 * W[g, None] * np.sort(np.concatenate([u, logu]))[None, :],
                            2 * W[g, None] * tail[None, :]], axis=1)      # (k, G)
        s = 1j * w
        val = np.zeros(w.shape, complex)
        for i in range(nt):
            poly = np.zeros(w.shape, complex)
            for c in coeffs[g, i].T:
                poly = poly * s + c[:, None]
            val += poly * np.exp(-s * delays[g, i][:, None])
        f = val / (s + 1.0) ** n
        ph = np.unwrap(np.angle(f), axis=1)
        out[g] = np.rint(-(ph[:, -1] - ph[:, 0]) / np.pi).astype(int)
    return out


def spectral_roots(coeffs, delays, *, nodes: int = 40) -> np.ndarray:
    """Approximate rightmost roots of one member (Chebyshev collocation, evidence).

    ``coeffs (n_terms, n+1)`` highest power first, ``delays (n_terms,)``; returns the
    eigenvalues of the discretised generator sorted by decreasing real part (the
    rightmost ones are accurate; the far-left ones are discretisation artefacts).
    """
    coeffs = np.asarray(coeffs, dtype=float)
    delays = np.asarray(delays, dtype=float)
    n = coeffs.shape[1] - 1
    cn = coeffs[0, 0]
    asc = coeffs[:, ::-1] / cn                      # ascending, normalised
    tau = float(delays.max())
    if tau <= 0:
        r = np.roots(coeffs.sum(axis=0))
        return r[np.argsort(-r.real)]
    N = int(nodes)
    x = np.cos(np.pi * np.arange(N + 1) / N)        # 1 .. -1
    theta = tau * (x - 1.0) / 2.0                   # 0 .. -tau
    c = np.ones(N + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(N + 1)
    X = theta[:, None] - theta[None, :]
    D = np.outer(c, 1.0 / c) / (X + np.eye(N + 1))
    D -= np.diag(D.sum(axis=1))
    bw = (-1.0) ** np.arange(N + 1) * np.where((np.arange(N + 1) == 0)
                                               | (np.arange(N + 1) == N), 0.5, 1.0)

    def interp(t):
        d = t - theta
        hit = np.isclose(d, 0.0, atol=1e-14 * max(tau, 1.0))
        if hit.any():
            return hit.astype(float)
        v = bw / d
        return v / v.sum()

    A = np.zeros((n * (N + 1), n * (N + 1)))
    # rows of nodes 1..N: derivative of the interpolant
    A[n:, :] = np.kron(D[1:, :], np.eye(n))
    # row block 0: x'(0) = A0 x(0) + sum_i A_i x(-tau_i), companion form
    for i in range(coeffs.shape[0]):
        Ai = np.zeros((n, n))
        if i == 0:
            Ai[:-1, 1:] = np.eye(n - 1)
        Ai[-1, :] -= asc[i, :n]
        ell = interp(-delays[i])
        A[:n, :] += np.kron(ell[None, :], Ai)
    ev = np.linalg.eigvals(A)
    return ev[np.argsort(-ev.real)]


def spectral_abscissa(coeffs, delays, *, nodes: int = 40) -> float:
    """Largest real part of the member's roots (Chebyshev collocation; evidence)."""
    return float(spectral_roots(coeffs, delays, nodes=nodes)[0].real)

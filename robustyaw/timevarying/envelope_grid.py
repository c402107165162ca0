"""The envelope's time grid and the exact data of ``a_psidelta`` and ``M_z`` on it.

Every step of :func:`robustyaw.timevarying.envelope_core.propagate` needs the Taylor
coefficients of ``a_nom(t_i + s)`` and ``M_z(t_i + s)`` in ``s``: they are computed as
exact rationals from the float polynomial coefficients and the float nodes, and stored
as floats with radii (balls), with an enclosure of ``a_nom`` (widened by the relative
error band) on each segment.

References
----------
W. Tucker, *Validated Numerics*, Princeton University Press, 2011, ch. 6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

__all__ = ["EnvelopeGrid", "make_grid", "UP", "round_up"]

UP = 1.0 + 2.0**-40                  # upward rounding of a non-negative computed quantity


_FINITE_BITS = np.uint64(0x7FF0000000000000)   # bit pattern of +inf


def _up(x):
    y = np.asarray(x, dtype=float) * UP
    if isinstance(y, np.ndarray) and y.size > 256:
        # nextafter(y, inf) is the next bit pattern when every y is in [+0, max float]
        # (then the patterns, read as unsigned integers, are below +inf's); the same
        # result as numpy's nextafter, without its per-element library call
        u = y.view(np.uint64)
        if u.max() < _FINITE_BITS:
            return (u + np.uint64(1)).view(np.float64)
    return np.nextafter(y, np.inf)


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

"""Bound oracles of the certified engine: the generic Bernstein oracle and the protocol.

The engine (:mod:`robustyaw.region.engine`) proves zero exclusion on boxes of
``z = (w, k1, k2, q_1..q_m)``: a frequency interval times a gain cell times a
parameter sub-box. For a unit direction ``d`` it needs a *sound lower bound* of

    f_d(z) = Re(conj(d) p(jw; k, q))

over the box: ``f_d > 0`` on the box means ``p(jw) != 0`` there. An oracle supplies
that bound (and the other bounds the proof needs). Two implement the same protocol:

- :class:`BernsteinOracle` (any :class:`~robustyaw.family.parametric.ParametricFamily`):
  ``f_d`` is a polynomial in ``(w, k, q)``; the minimum Bernstein coefficient over
  the box is a lower bound (range enclosure; Garloff 1993), with no Lipschitz
  term, tight to second order in the box width.
- :class:`~robustyaw.region.yaw_oracle.YawOracle` (the yaw loop): the exact minimum
  over the actuator box at the interval's centre frequency minus a Lipschitz term.

Every float bound comes with ``mag``, a bound on the sum of the magnitudes of the
terms it was computed from; the engine accepts ``lb > GUARD * mag`` only, and the
rigorous methods re-evaluate the same bound in outward-rounded ball arithmetic
(python-flint ``arb``).
"""

from __future__ import annotations

from math import comb
from typing import Protocol

import numpy as np

from robustyaw.analyses.bernstein import bernstein_transform, grid_point
from robustyaw.family.parametric import ParametricFamily

__all__ = ["BoundOracle", "BernsteinOracle", "GUARD", "frequency_cutoff_from_bounds"]

#: Relative rounding guard: a float bound counts only when ``lb > GUARD * mag``.
GUARD = 1e-11


class BoundOracle(Protocol):
    """What the certified engine asks of a family (see the module docstring)."""

    family: ParametricFamily
    name: str
    chunk: int

    def prepare(self, zlo, zhi):
        """Direction-independent data of boxes ``(K, 3 + m)``."""

    def bound(self, d, ctx, idx):
        """``(lb, mag, support, raw)`` for boxes ``idx`` of a prepared context: a sound
        lower bound of ``Re(conj(d) p)``, the magnitude of its terms, the image of a
        (near-)minimiser at the centre frequency, and a lower bound at that frequency."""

    def modulus(self, ctx):
        """Normalised Rouche margin per box (> GUARD proves exclusion), or None."""

    def image(self, w, z):
        """``p(jw)`` at points ``z = (k1, k2, q...)``."""

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """Frequency beyond which no member of the box can have ``p(jw) = 0``."""

    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """Bool per box: ``lb > 0`` proven in ball arithmetic."""

    def rigorous_modulus(self, zlo, zhi) -> np.ndarray:
        """Bool per box: Rouche margin > 0 proven in ball arithmetic."""

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """Bool per box: ``W`` is at least a rigorously computed cut-off."""


def frequency_cutoff_from_bounds(clo: np.ndarray, chi: np.ndarray) -> np.ndarray:
    """Cut-off from coefficient ranges (ascending powers), per row.

    ``p(jw) = 0`` needs both the even part ``sum_{j even} (-1)^(j/2) c_j w^j`` and
    the odd part ``sum_{j odd} (-1)^((j-1)/2) c_j w^(j-1)`` to vanish. For a part
    whose highest non-identically-zero coefficient ``c_t`` keeps its sign on the box,
    ``|c_t| w^t > sum_k |c_k| w^k`` (so no zero) once ``w > (m |c_k|max / |c_t|min)
    ^(1/(t-k))`` for each of the ``m`` lower non-zero terms (Fujiwara/Cauchy type).
    The smaller of the two parts' bounds is returned (inf when neither applies).
    """
    K, n1 = clo.shape
    amax = np.maximum(np.abs(clo), np.abs(chi))
    out = np.full(K, np.inf)
    rows = np.arange(K)
    for parity in (0, 1):
        js = np.arange(parity, n1, 2)
        if not js.size:
            continue
        nz = amax[:, js] > 0
        has = nz.any(axis=1)
        top = js.size - 1 - np.argmax(nz[:, ::-1], axis=1)     # highest non-zero term
        t = js[top]
        lo, hi = clo[rows, t], chi[rows, t]
        ok = has & ~((lo <= 0) & (0 <= hi))
        lead = np.minimum(np.abs(lo), np.abs(hi))
        lower = nz & (np.arange(js.size)[None, :] < top[:, None])
        m = lower.sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            expo = 1.0 / (t[:, None] - js[None, :])
            cand = (m[:, None] * amax[:, js] / lead[:, None]) ** expo
        part = np.where(lower, cand, 0.0).max(axis=1, initial=0.0)
        out = np.minimum(out, np.where(ok, part, np.inf))
    return out


class BernsteinOracle:
    """Generic sound bounds for any :class:`ParametricFamily` (Bernstein enclosures)."""

    name = "bernstein"

    def __init__(self, family: ParametricFamily):
        self.family = family
        self._shape = (family.degree + 1, *family.tensor.shape[1:])

    @property
    def chunk(self) -> int:
        """Boxes per call (bounds the memory of the prepared Bernstein arrays)."""
        return int(max(100, 4_000_000 // (6 * int(np.prod(self._shape)))))

    def _parts(self):
        """Tensors ``R``, ``I`` with ``Re(conj(d) p) = d_r R + d_i I`` (ascending s)."""
        T = self.family.tensor
        j = np.arange(self.family.degree + 1)
        re = np.array([1.0, 0.0, -1.0, 0.0])[j % 4]
        im = np.array([0.0, 1.0, 0.0, -1.0])[j % 4]
        extra = (None,) * (T.ndim - 1)
        return re[(slice(None), *extra)] * T, im[(slice(None), *extra)] * T

    def prepare(self, zlo, zhi) -> dict:
        """Bernstein coefficients of ``R`` and ``I`` on every box (and at ``w_c``)."""
        R, I = self._parts()
        K = zlo.shape[0]
        lo2, hi2 = zlo.copy(), zhi.copy()
        wc = 0.5 * (zlo[:, 0] + zhi[:, 0])
        lo2[:, 0] = hi2[:, 0] = wc
        out = {"zlo": zlo, "zhi": zhi, "wc": wc}
        for key, T in (("R", R), ("I", I)):
            Tk = np.broadcast_to(T, (K, *T.shape))
            out[key] = bernstein_transform(Tk, zlo, zhi).reshape(K, -1)
            out[key + "abs"] = bernstein_transform(Tk, zlo, zhi, absolute=True).reshape(K, -1)
            out[key + "raw"] = bernstein_transform(Tk, lo2, hi2).reshape(K, -1)
        return out

    def bound(self, d, ctx, idx):
        """Bernstein lower bound of ``Re(conj(d) p(jw; z))`` over each box ``idx``."""
        dr, di = d.real[:, None], d.imag[:, None]
        b = dr * ctx["R"][idx] + di * ctx["I"][idx]
        i = np.argmin(b, axis=1)
        lb = b[np.arange(b.shape[0]), i]
        mag = (np.abs(dr) * ctx["Rabs"][idx] + np.abs(di) * ctx["Iabs"][idx]).max(axis=1)
        raw = (dr * ctx["Rraw"][idx] + di * ctx["Iraw"][idx]).min(axis=1)
        zc = grid_point(i, self._shape, ctx["zlo"][idx], ctx["zhi"][idx])
        support = self.family.image(ctx["wc"][idx], zc[:, 1:])
        return lb, mag, support, raw

    def image(self, w, z) -> np.ndarray:
        """``p(jw)`` at points ``z``."""
        return self.family.image(w, z)

    def modulus(self, ctx):
        """No Rouche test for a generic family."""
        return None

    def coefficient_bounds(self, zlo, zhi):
        """Coefficient ranges (ascending powers) over the (gain, parameter) part of boxes."""
        return self.family.coefficient_bounds(zlo[:, 3:], zhi[:, 3:], zlo[:, 1:3], zhi[:, 1:3])

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """Fujiwara-type cut-off from Bernstein coefficient ranges."""
        clo, chi = self.coefficient_bounds(zlo, zhi)
        return frequency_cutoff_from_bounds(clo, chi)

    # ------------------------------------------------------------- rigorous
    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """Bernstein coefficients in arb balls: True where every one is > 0."""
        import flint

        entries = self.family.exact_tensor_entries()
        shape = self._shape
        out = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            dr, di = flint.arb(float(d[r].real)), flint.arb(float(d[r].imag))
            rho = [dr, di, -dr, -di]
            F = {}
            for idx, c in entries:
                v = flint.arb(flint.fmpq(c.numerator, c.denominator)) * rho[idx[0] % 4]
                F[idx] = F.get(idx, flint.arb(0)) + v
            F = _dense(F, shape)
            for ax, size in enumerate(shape):
                if size > 1:
                    F = _transform_axis(F, shape, ax, _arb_matrix(
                        float(zlo[r, ax]), float(zhi[r, ax]), size - 1))
            out[r] = all(x > 0 for x in F)
        return out

    def rigorous_modulus(self, zlo, zhi) -> np.ndarray:
        """No Rouche test: nothing is proven this way."""
        return np.zeros(zlo.shape[0], dtype=bool)

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """Cut-off re-derived from arb Bernstein coefficient ranges (per box)."""
        import flint

        T_entries = self.family.exact_tensor_entries()
        shape = self.family.tensor.shape  # (n+1, 2, 2, ...)
        n = self.family.degree
        ok = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            lo_b, hi_b = [], []
            for j in range(n + 1):
                F = {}
                for idx, c in T_entries:
                    if idx[0] == j:
                        F[idx[1:]] = flint.arb(flint.fmpq(c.numerator, c.denominator))
                sub = shape[1:]
                Fd = _dense(F, sub)
                for ax, size in enumerate(sub):
                    if size > 1:
                        Fd = _transform_axis(Fd, sub, ax, _arb_matrix(
                            float(zlo[r, ax + 1]), float(zhi[r, ax + 1]), size - 1))
                lo_b.append(min((x.lower() for x in Fd), key=float))
                hi_b.append(max((x.upper() for x in Fd), key=float))
            ok[r] = _cutoff_arb(lo_b, hi_b, float(W[r]))
        return ok


def _dense(F: dict, shape) -> list:
    import flint

    size = int(np.prod(shape))
    out = [flint.arb(0)] * size
    strides = np.cumprod((1,) + tuple(shape[::-1]))[::-1][1:]
    for idx, v in F.items():
        out[int(np.dot(idx, strides))] = v
    return out


def _arb_matrix(lo: float, hi: float, n: int):
    """Ball version of :func:`robustyaw.analyses.bernstein.bernstein_matrices`."""
    import flint

    a, h = flint.arb(lo), flint.arb(hi) - flint.arb(lo)
    M = [[flint.arb(0)] * (n + 1) for _ in range(n + 1)]
    for k in range(n + 1):
        for i in range(n + 1):
            s = flint.arb(0)
            for l in range(min(k, i) + 1):
                s += comb(k, l) * a ** (k - l) * h ** l * flint.arb(
                    flint.fmpq(comb(i, l), comb(n, l)))
            M[k][i] = s
    return M


def _transform_axis(F: list, shape, ax: int, M) -> list:
    import flint

    shape = tuple(shape)
    n1 = shape[ax]
    outer = int(np.prod(shape[:ax]))
    inner = int(np.prod(shape[ax + 1:]))
    out = [flint.arb(0)] * len(F)
    for o in range(outer):
        for t in range(inner):
            base = o * n1 * inner + t
            col = [F[base + k * inner] for k in range(n1)]
            for i in range(n1):
                s = flint.arb(0)
                for k in range(n1):
                    s += col[k] * M[k][i]
                out[base + i * inner] = s
    return out


def _cutoff_arb(lo_b, hi_b, W: float) -> bool:
    """True when ``W`` is at least the Fujiwara-type cut-off, evaluated in balls.

    ``lo_b``/``hi_b`` are arb lower/upper bounds of the coefficients (ascending).
    Each part's bound is proven below ``W`` by checking ``m |c_k|max W^k <
    |c_t|min W^t`` for every lower term (equivalent to the root form for W > 0).
    """
    import flint

    Wb = flint.arb(W)
    n1 = len(lo_b)
    amax = [max(abs(lo_b[j]).upper(), abs(hi_b[j]).upper(), key=float) for j in range(n1)]
    for parity in (0, 1):
        js = [j for j in range(parity, n1, 2) if not (lo_b[j] == 0 and hi_b[j] == 0)]
        if not js:
            continue
        t = js[-1]
        if not (lo_b[t] > 0 or hi_b[t] < 0):
            continue
        lead = lo_b[t] if lo_b[t] > 0 else -hi_b[t]
        lower = js[:-1]
        m = len(lower)
        if all(m * amax[k] * Wb ** k < lead * Wb ** t for k in lower):
            return True
    return False

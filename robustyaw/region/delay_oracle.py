"""Bound oracle of the certified engine for quasi-polynomial (time-delay) families.

For a :class:`~robustyaw.family.delay.DelayFamily`
``p(jw) = sum_i P_i(jw; k, q) exp(-j w D_i(T))`` and a box of
``z = (w, k1, k2, q)`` (delay parameters among ``q``), the engine needs a sound lower
bound of ``f_d = Re(conj(d) p(jw))``. Each delay's phase ``theta_i = w D_i(T)`` ranges
over ``[w_lo D_i(T_lo), w_hi D_i(T_hi)]`` (``w, T >= 0``, weights ``>= 0``); with its
midpoint ``c_i`` and half-width ``r_i``, ``exp(-j theta_i) = exp(-j c_i) (1 + e_i)``,
``|e_i| = |exp(-j delta) - 1| <= min(r_i, 2)``. Hence, with ``v_i = d exp(j c_i)``,

    f_d >= min_box sum_i Re(conj(v_i) P_i(jw))  -  sum_i max_box |P_i(jw)| min(r_i, 2),

the first term a polynomial in ``(w, k, q)`` bounded below by its smallest Bernstein
coefficient (one sum over the terms, so the terms' correlation is kept), the second a
Bernstein bound of ``|Re P_i|`` and ``|Im P_i|``. The bound is first order in the phase
width; the engine's branch and bound splits the frequency or the delay where it is lost.

The frequency cut-off is the one of the retarded argument: with ``c_n`` the principal
term's leading coefficient and ``A_j`` the sum over all terms of ``max |c_ij|`` (``j < n``),
``|c_n| r^n > sum_j A_j r^j`` for ``r >= W``, so ``|P_0(s)| > sum_i |P_i(s)| >=
|sum_i P_i(s) exp(-s D_i)|`` for ``Re s >= 0``, ``|s| >= W``: no member has a root there
(in particular none on the imaginary axis beyond ``W``), for any delay.

The rigorous methods recompute both bounds in outward-rounded ball arithmetic
(python-flint ``arb``), phases and their cosines and sines included.

References
----------
W. Michiels, S.-I. Niculescu, *Stability and Stabilization of Time-Delay Systems*,
SIAM 2007, ch. 1 (continuity of the rightmost roots of retarded equations).
J. Garloff, Interval Computations 2 (1993) (Bernstein range enclosure).
G. Schauss, A. Peer, M. Buss, IEEE TAC 62 (2017) (interval zero exclusion for
time-delay systems in parameter space).
"""

from __future__ import annotations

import numpy as np

from robustyaw.analyses.bernstein import bernstein_transform, grid_point
from robustyaw.errors import RegionError
from robustyaw.family.delay import DelayFamily
from robustyaw.region.oracles import _arb_matrix, _dense, _transform_axis

__all__ = ["DelayOracle", "delay_cutoff_from_bounds"]


def delay_cutoff_from_bounds(lead_lo, lead_hi, amax) -> np.ndarray:
    """Cut-off ``W`` per row from the principal leading coefficient's range and the
    summed magnitude bounds ``amax (K, n)`` of the lower powers (ascending)."""
    K, n = amax.shape
    lead = np.where((lead_lo > 0) | (lead_hi < 0),
                    np.minimum(np.abs(lead_lo), np.abs(lead_hi)), 0.0)
    nz = amax > 0
    m = nz.sum(axis=1)
    j = np.arange(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        cand = (m[:, None] * amax / lead[:, None]) ** (1.0 / (n - j))[None, :]
    out = np.where(nz, cand, 0.0).max(axis=1, initial=0.0)
    return np.where(lead > 0, out, np.inf)


class DelayOracle:
    """Sound bounds of ``Re(conj(d) p(jw))`` for a delay family (see the module text)."""

    name = "delay-bernstein"

    def __init__(self, family: DelayFamily):
        if not isinstance(family, DelayFamily):
            raise RegionError(f"`family` must be a DelayFamily, got {type(family).__name__}")
        self.family = family
        self._terms = family.term_families()
        self._weights = family.delay_weights()
        t = self._terms[0].tensor
        self._shape = (family.degree + 1, *t.shape[1:])
        j = np.arange(family.degree + 1)
        re = np.array([1.0, 0.0, -1.0, 0.0])[j % 4]
        im = np.array([0.0, 1.0, 0.0, -1.0])[j % 4]
        extra = (None,) * (t.ndim - 1)
        self._parts = [(re[(slice(None), *extra)] * f.tensor, im[(slice(None), *extra)]
                        * f.tensor) for f in self._terms]

    @property
    def chunk(self) -> int:
        """Boxes per call (bounds the memory of the prepared Bernstein arrays)."""
        return int(max(100, 4_000_000 // (8 * len(self._terms) * int(np.prod(self._shape)))))

    def _phases(self, wlo, whi, zlo, zhi):
        """Per term: phase midpoint and half-width (K, n_terms)."""
        tlo = zlo[:, 3:] @ self._weights.T
        thi = zhi[:, 3:] @ self._weights.T
        a, b = wlo[:, None] * tlo, whi[:, None] * thi
        return 0.5 * (a + b), np.minimum(0.5 * (b - a), 2.0)

    def prepare(self, zlo, zhi) -> dict:
        """Bernstein coefficients of every term's ``Re P_i``, ``Im P_i`` on every box."""
        K = zlo.shape[0]
        wc = 0.5 * (zlo[:, 0] + zhi[:, 0])
        lo2, hi2 = zlo.copy(), zhi.copy()
        lo2[:, 0] = hi2[:, 0] = wc
        out = {"zlo": zlo, "zhi": zhi, "wc": wc, "terms": []}
        out["c"], out["r"] = self._phases(zlo[:, 0], zhi[:, 0], zlo, zhi)
        out["craw"], out["rraw"] = self._phases(wc, wc, zlo, zhi)
        for R, I in self._parts:
            d = {}
            for key, T in (("R", R), ("I", I)):
                Tk = np.broadcast_to(T, (K, *T.shape))
                d[key] = bernstein_transform(Tk, zlo, zhi).reshape(K, -1)
                d[key + "abs"] = bernstein_transform(Tk, zlo, zhi, absolute=True).reshape(K, -1)
                d[key + "raw"] = bernstein_transform(Tk, lo2, hi2).reshape(K, -1)
            d["pmax"] = np.hypot(np.abs(d["R"]).max(axis=1), np.abs(d["I"]).max(axis=1))
            d["pmaxraw"] = np.hypot(np.abs(d["Rraw"]).max(axis=1),
                                    np.abs(d["Iraw"]).max(axis=1))
            out["terms"].append(d)
        return out

    def bound(self, d, ctx, idx):
        """``(lb, mag, support, raw)`` for boxes ``idx`` (see the module docstring)."""
        b = 0.0
        braw = 0.0
        mag = 0.0
        rem = np.zeros(idx.size)
        remraw = np.zeros(idx.size)
        for i, t in enumerate(ctx["terms"]):
            v = d * np.exp(1j * ctx["c"][idx, i])
            vr, vi = v.real[:, None], v.imag[:, None]
            b = b + vr * t["R"][idx] + vi * t["I"][idx]
            mag = mag + np.abs(vr) * t["Rabs"][idx] + np.abs(vi) * t["Iabs"][idx]
            rem += t["pmax"][idx] * ctx["r"][idx, i]
            u = d * np.exp(1j * ctx["craw"][idx, i])
            braw = braw + u.real[:, None] * t["Rraw"][idx] + u.imag[:, None] * t["Iraw"][idx]
            remraw += t["pmaxraw"][idx] * ctx["rraw"][idx, i]
        j = np.argmin(b, axis=1)
        lb = b[np.arange(b.shape[0]), j] - rem
        mag = mag.max(axis=1) + rem
        raw = braw.min(axis=1) - remraw
        zc = grid_point(j, self._shape, ctx["zlo"][idx], ctx["zhi"][idx])
        support = self.family.image(ctx["wc"][idx], zc[:, 1:])
        return lb, mag, support, raw

    def image(self, w, z) -> np.ndarray:
        """``p(jw)`` at points ``z`` (the quasi-polynomial)."""
        return self.family.image(w, z)

    def modulus(self, ctx):
        """No Rouche test."""
        return None

    def _ranges(self, zlo, zhi):
        """Per term coefficient ranges (ascending powers)."""
        return [f.coefficient_bounds(zlo[:, 3:], zhi[:, 3:], zlo[:, 1:3], zhi[:, 1:3])
                for f in self._terms]

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """Frequency beyond which the principal term dominates every member (retarded)."""
        n = self.family.degree
        ranges = self._ranges(zlo, zhi)
        amax = sum(np.maximum(np.abs(lo[:, :n]), np.abs(hi[:, :n])) for lo, hi in ranges)
        lo0, hi0 = ranges[0]
        return delay_cutoff_from_bounds(lo0[:, n], hi0[:, n], amax)

    # ------------------------------------------------------------- rigorous
    def _arb_term_parts(self):
        import flint

        out = []
        for f in self._terms:
            ent = []
            for idx, c in f.exact_tensor_entries():
                ent.append((idx, flint.arb(flint.fmpq(c.numerator, c.denominator))))
            out.append(ent)
        return out

    def _arb_transform(self, F, zlo_r, zhi_r):
        for ax, size in enumerate(self._shape):
            if size > 1:
                F = _transform_axis(F, self._shape, ax, _arb_matrix(
                    float(zlo_r[ax]), float(zhi_r[ax]), size - 1))
        return F

    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """The float bound's argument in arb balls: True where it proves ``f_d > 0``."""
        import flint

        terms = self._arb_term_parts()
        wts = self.family.exact_delay_weights()
        out = np.zeros(zlo.shape[0], dtype=bool)
        re4 = [1, 0, -1, 0]
        im4 = [0, 1, 0, -1]
        for r in range(zlo.shape[0]):
            dr, di = flint.arb(float(d[r].real)), flint.arb(float(d[r].imag))
            wlo, whi = flint.arb(float(zlo[r, 0])), flint.arb(float(zhi[r, 0]))
            F: dict = {}
            rem = flint.arb(0)
            for i, ent in enumerate(terms):
                tlo = sum((flint.arb(flint.fmpq(c.numerator, c.denominator))
                           * flint.arb(float(zlo[r, 3 + k])) for k, c in wts[i].items()),
                          flint.arb(0))
                thi = sum((flint.arb(flint.fmpq(c.numerator, c.denominator))
                           * flint.arb(float(zhi[r, 3 + k])) for k, c in wts[i].items()),
                          flint.arb(0))
                a, b = wlo * tlo, whi * thi
                cf = 0.5 * (float(a.mid()) + float(b.mid()))
                c = flint.arb(cf)
                half = max((b - c).upper(), (c - a).upper(), key=float)
                rad = flint.arb(half) if float(half) < 2 else flint.arb(2)
                cs, sn = c.cos(), c.sin()
                vr = dr * cs - di * sn
                vi = dr * sn + di * cs
                Rd: dict = {}
                Id: dict = {}
                for idx, val in ent:
                    j = idx[0] % 4
                    F[idx] = F.get(idx, flint.arb(0)) + val * (vr * re4[j] + vi * im4[j])
                    if re4[j]:
                        Rd[idx] = val * re4[j]
                    else:
                        Id[idx] = val * im4[j]
                pmax_sq = flint.arb(0)
                for part in (Rd, Id):
                    if part:
                        B = self._arb_transform(_dense(part, self._shape), zlo[r], zhi[r])
                        mx = max((abs(x).upper() for x in B), key=float)
                        pmax_sq += mx * mx
                rem += pmax_sq.sqrt() * rad
            B = self._arb_transform(_dense(F, self._shape), zlo[r], zhi[r])
            out[r] = all(x - rem > 0 for x in B)
        return out

    def rigorous_modulus(self, zlo, zhi) -> np.ndarray:
        """No Rouche test: nothing is proven this way."""
        return np.zeros(zlo.shape[0], dtype=bool)

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """True per box where ``W`` is at least the dominance cut-off, in arb balls."""
        import flint

        n = self.family.degree
        terms = self._arb_term_parts()
        sub = self._shape[1:]
        ok = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            amax = [flint.arb(0)] * n
            lead_lo = lead_hi = None
            for i, ent in enumerate(terms):
                for j in range(n + 1):
                    part = {idx[1:]: v for idx, v in ent if idx[0] == j}
                    if not part:
                        continue
                    B = _dense(part, sub)
                    for ax, size in enumerate(sub):
                        if size > 1:
                            B = _transform_axis(B, sub, ax, _arb_matrix(
                                float(zlo[r, ax + 1]), float(zhi[r, ax + 1]), size - 1))
                    if j < n:
                        amax[j] = amax[j] + max((abs(x).upper() for x in B), key=float)
                    elif i == 0:
                        lead_lo = min((x.lower() for x in B), key=float)
                        lead_hi = max((x.upper() for x in B), key=float)
            if lead_lo is None or not (lead_lo > 0 or lead_hi < 0):
                continue
            lead = lead_lo if lead_lo > 0 else -lead_hi
            Wb = flint.arb(float(W[r]))
            m = sum(1 for a in amax if a != 0)
            ok[r] = all(m * amax[j] * Wb ** j < lead * Wb ** n for j in range(n)
                        if amax[j] != 0)
        return ok

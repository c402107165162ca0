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

from robustyaw.analyses.bernstein import grid_point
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
    """Sound bounds of ``Re(conj(d) p(jw))`` for a delay family (see the module text).

    Two lower bounds per box and direction, the larger used: the first-order one of the
    module text, and a second-order one that keeps the phase's linear part,
    ``exp(-j delta) = 1 - j delta + e``, ``|e| <= delta^2 / 2``, where ``delta = w D_i(T)
    - c_i`` is a polynomial in ``(w, T)``: ``Re(conj(v_i) P_i (1 - j delta))`` is
    enclosed by Bernstein coefficients (degree one higher in ``w`` and each delay) and
    ``max |P_i| r_i^2 / 2`` subtracted. The first wins where the principal term
    dominates (wide phases at high frequency), the second near crossings.
    """

    name = "delay-bernstein"

    def __init__(self, family: DelayFamily, *, anchors: bool = False):
        if not isinstance(family, DelayFamily):
            raise RegionError(f"`family` must be a DelayFamily, got {type(family).__name__}")
        self.family = family
        if anchors:         # the engine's one-member hook: see member_ok
            self.anchors: dict = {}
            self.member_ok = self._member_ok
        self._terms = family.term_families()
        self._weights = family.delay_weights()
        t = self._terms[0].tensor
        n = family.degree
        dl = set(int(family.names.index(x)) for x in family.delay_names)
        self._shape = (n + 2, *t.shape[1:3], *(2 if i in dl else t.shape[3 + i]
                                              for i in range(family.n_params)))
        j = np.arange(n + 1)
        re = np.array([1.0, 0.0, -1.0, 0.0])[j % 4]
        im = np.array([0.0, 1.0, 0.0, -1.0])[j % 4]
        extra = (None,) * (t.ndim - 1)
        stack = []
        for i, f in enumerate(self._terms):
            R = re[(slice(None), *extra)] * f.tensor
            I = im[(slice(None), *extra)] * f.tensor
            for part in (R, I):
                e = np.zeros(self._shape)
                e[(slice(0, n + 1),) + tuple(slice(0, k) for k in part.shape[1:])] = part
                stack.append(e)
            for part in (R, I):          # w * D_i(T) * part
                e = np.zeros(self._shape)
                for l, wgt in enumerate(self._weights[i]):
                    if wgt:
                        sl = [slice(1, n + 2)] + [slice(0, k) for k in part.shape[1:]]
                        sl[3 + l] = slice(1, 2)
                        e[tuple(sl)] += wgt * part
                stack.append(e)
        self._stack = np.stack(stack)          # (4 * n_terms, *shape): R, I, wDR, wDI

    @property
    def chunk(self) -> int:
        """Boxes per call (bounds the memory of the prepared Bernstein arrays)."""
        return int(max(100, 2_000_000 // (3 * self._stack.shape[0]
                                         * int(np.prod(self._shape)))))

    def _phases(self, wlo, whi, zlo, zhi):
        """Per term: phase midpoint and half-width (K, n_terms)."""
        tlo = zlo[:, 3:] @ self._weights.T          # weights >= 0
        thi = zhi[:, 3:] @ self._weights.T
        c = [wlo[:, None] * tlo, wlo[:, None] * thi, whi[:, None] * tlo, whi[:, None] * thi]
        a, b = np.minimum.reduce(c), np.maximum.reduce(c)   # any signs (a forged box too)
        return 0.5 * (a + b), 0.5 * (b - a)

    def _transform(self, zlo, zhi, absolute=False):
        """Bernstein coefficients of the stacked parts: ``(box, at w_c)`` (K, P, G)."""
        from robustyaw.analyses.bernstein import bernstein_matrices

        K = zlo.shape[0]
        S = np.abs(self._stack) if absolute else self._stack
        out = np.broadcast_to(S, (K, *S.shape))
        shape = list(self._shape)
        for ax in range(1, len(self._shape)):
            n = self._shape[ax] - 1
            if n == 0:
                continue
            if np.all(zlo[:, ax] == zhi[:, ax]):
                # a point on this axis in every box: evaluate instead of a Bernstein grid
                pw = zlo[:, ax][:, None] ** np.arange(n + 1)
                if absolute:
                    pw = np.abs(pw)
                moved = np.moveaxis(out, 2 + ax, -1)
                out = np.expand_dims(np.einsum("k...i,ki->k...", moved, pw), 2 + ax)
                shape[ax] = 1
                continue
            M = bernstein_matrices(zlo[:, ax], zhi[:, ax], n)
            if absolute:
                M = np.abs(M)
            moved = np.moveaxis(out, 2 + ax, -1)
            shp = moved.shape
            out = np.moveaxis(np.matmul(moved.reshape(K, -1, n + 1), M).reshape(shp), -1,
                              2 + ax)
        n = self._shape[0] - 1
        wc = 0.5 * (zlo[:, 0] + zhi[:, 0])
        res = []
        for lo, hi in ((zlo[:, 0], zhi[:, 0]), (wc, wc)):
            M = bernstein_matrices(lo, hi, n)
            if absolute:
                M = np.abs(M)
            moved = np.moveaxis(out, 2, -1)
            shp = moved.shape
            r = np.moveaxis(np.matmul(moved.reshape(K, -1, n + 1), M).reshape(shp), -1, 2)
            res.append(np.ascontiguousarray(r).reshape(K, S.shape[0], -1))
            if absolute:
                break
        self._last_shape = tuple(shape)
        return res

    def prepare(self, zlo, zhi) -> dict:
        """Bernstein coefficients of every term's parts on every box (and at ``w_c``)."""
        wc = 0.5 * (zlo[:, 0] + zhi[:, 0])
        B, Braw = self._transform(zlo, zhi)
        (Babs,) = self._transform(zlo, zhi, absolute=True)
        out = {"zlo": zlo, "zhi": zhi, "wc": wc, "B": B, "Braw": Braw, "Babs": Babs,
               "shape": self._last_shape}
        out["c"], out["r"] = self._phases(zlo[:, 0], zhi[:, 0], zlo, zhi)
        out["craw"], out["rraw"] = self._phases(wc, wc, zlo, zhi)
        nt = len(self._terms)
        out["pmax"] = np.stack([np.hypot(np.abs(B[:, 4 * i]).max(axis=1),
                                         np.abs(B[:, 4 * i + 1]).max(axis=1))
                                for i in range(nt)], axis=1)
        out["pmaxraw"] = np.stack([np.hypot(np.abs(Braw[:, 4 * i]).max(axis=1),
                                            np.abs(Braw[:, 4 * i + 1]).max(axis=1))
                                   for i in range(nt)], axis=1)
        return out

    @staticmethod
    def _combine(d, B, c, r, pmax, Babs=None):
        """First- and second-order lower bounds (and the magnitude) from prepared data."""
        K = B.shape[0]
        b1 = np.zeros((K, B.shape[2]))
        b2 = np.zeros((K, B.shape[2]))
        mag = np.zeros((K, B.shape[2])) if Babs is not None else None
        rem1 = np.zeros(K)
        rem2 = np.zeros(K)
        for i in range(c.shape[1]):
            v = d * np.exp(1j * c[:, i])
            vr, vi = v.real[:, None], v.imag[:, None]
            ci = c[:, i][:, None]
            R, I, QR, QI = (B[:, 4 * i + k] for k in range(4))
            b1 += vr * R + vi * I
            b2 += vr * (R - ci * I + QI) + vi * (I + ci * R - QR)
            rem1 += pmax[:, i] * np.minimum(r[:, i], 2.0)
            rem2 += pmax[:, i] * 0.5 * r[:, i] ** 2
            if Babs is not None:
                Ra, Ia, QRa, QIa = (Babs[:, 4 * i + k] for k in range(4))
                ca = np.abs(ci)
                mag += np.abs(vr) * (Ra + ca * Ia + QIa) + np.abs(vi) * (Ia + ca * Ra + QRa)
        return b1, rem1, b2, rem2, mag

    def bound(self, d, ctx, idx):
        """``(lb, mag, support, raw)`` for boxes ``idx`` (see the class docstring)."""
        b1, rem1, b2, rem2, mag = self._combine(d, ctx["B"][idx], ctx["c"][idx],
                                                ctx["r"][idx], ctx["pmax"][idx],
                                                ctx["Babs"][idx])
        rows = np.arange(idx.size)
        j1, j2 = np.argmin(b1, axis=1), np.argmin(b2, axis=1)
        lb1 = b1[rows, j1] - rem1
        lb2 = b2[rows, j2] - rem2
        use2 = lb2 > lb1
        lb = np.where(use2, lb2, lb1)
        j = np.where(use2, j2, j1)
        mag = mag.max(axis=1) + np.where(use2, rem2, rem1)
        c1, q1, c2, q2, _ = self._combine(d, ctx["Braw"][idx], ctx["craw"][idx],
                                          ctx["rraw"][idx], ctx["pmaxraw"][idx])
        raw = np.maximum(c1.min(axis=1) - q1, c2.min(axis=1) - q2)
        zc = grid_point(j, ctx["shape"], ctx["zlo"][idx], ctx["zhi"][idx])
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
        W = delay_cutoff_from_bounds(lo0[:, n], hi0[:, n], amax)
        # |exp(-s T)| <= 1 in the right half-plane needs T >= 0: no cut-off otherwise
        di = [3 + self.family.names.index(x) for x in self.family.delay_names]
        return np.where((zlo[:, di] >= 0).all(axis=1), W, np.inf)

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

    def _arb_stack(self):
        """Per term the four parts ``R, I, wDR, wDI`` as sparse arb tensors (exact input)."""
        import flint

        re4, im4 = [1, 0, -1, 0], [0, 1, 0, -1]
        wts = self.family.exact_delay_weights()
        out = []
        for i, ent in enumerate(self._arb_term_parts()):
            parts: list[dict] = [{}, {}, {}, {}]
            for idx, val in ent:
                j = idx[0] % 4
                k, sign = (0, re4[j]) if re4[j] else (1, im4[j])
                full = idx + (0,) * (len(self._shape) - len(idx))
                parts[k][full] = parts[k].get(full, flint.arb(0)) + sign * val
                for l, wgt in wts[i].items():
                    q = list(full)
                    q[0] += 1
                    q[3 + l] = 1
                    q = tuple(q)
                    parts[2 + k][q] = parts[2 + k].get(q, flint.arb(0)) + sign * val * \
                        flint.arb(flint.fmpq(wgt.numerator, wgt.denominator))
            out.append(parts)
        return out

    def _arb_transform(self, F, zlo_r, zhi_r):
        for ax, size in enumerate(self._shape):
            if size > 1:
                F = _transform_axis(F, self._shape, ax, _arb_matrix(
                    float(zlo_r[ax]), float(zhi_r[ax]), size - 1))
        return F

    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """Both float bounds re-derived in arb balls: True where one proves ``f_d > 0``."""
        import flint

        stack = self._arb_stack()
        wts = self.family.exact_delay_weights()
        out = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            dr, di = flint.arb(float(d[r].real)), flint.arb(float(d[r].imag))
            wlo, whi = flint.arb(float(zlo[r, 0])), flint.arb(float(zhi[r, 0]))
            F1: dict = {}
            F2: dict = {}
            rem1 = flint.arb(0)
            rem2 = flint.arb(0)

            def add(F, part, coef):
                for idx, val in part.items():
                    F[idx] = F.get(idx, flint.arb(0)) + coef * val

            for i, (R, I, QR, QI) in enumerate(stack):
                tlo = flint.arb(0)
                thi = flint.arb(0)
                for k, c in wts[i].items():
                    m = flint.arb(flint.fmpq(c.numerator, c.denominator))
                    tlo += m * flint.arb(float(zlo[r, 3 + k]))
                    thi += m * flint.arb(float(zhi[r, 3 + k]))
                prods = [wlo * tlo, wlo * thi, whi * tlo, whi * thi]
                a = min((x.lower() for x in prods), key=float)
                b = max((x.upper() for x in prods), key=float)
                c = flint.arb(0.5 * (float(a) + float(b)))
                rad = flint.arb(max((b - c).upper(), (c - a).upper(), key=float))
                cs, sn = c.cos(), c.sin()
                vr = dr * cs - di * sn
                vi = dr * sn + di * cs
                add(F1, R, vr)
                add(F1, I, vi)
                add(F2, R, vr + vi * c)
                add(F2, I, vi - vr * c)
                add(F2, QI, vr)
                add(F2, QR, -vi)
                pm = flint.arb(0)
                for part in (R, I):
                    if part:
                        Bp = self._arb_transform(_dense(part, self._shape), zlo[r], zhi[r])
                        mx = max((abs(x).upper() for x in Bp), key=float)
                        pm += mx * mx
                pm = pm.sqrt()
                rem1 += pm * (rad if rad < 2 else flint.arb(2))
                rem2 += pm * rad * rad / 2
            ok = False
            for F, rem in ((F2, rem2), (F1, rem1)):
                Bf = self._arb_transform(_dense(F, self._shape), zlo[r], zhi[r])
                if all(x - rem > 0 for x in Bf):
                    ok = True
                    break
            out[r] = ok
        return out

    def _member_ok(self, vlo, vhi, rigorous: bool = False) -> np.ndarray:
        """One stable member per cell (``anchors=True``): true where every delay interval
        starts at 0 (the engine's zero-delay Routh member lies in the cell), else the
        cell's centre member's anchor certificate (:mod:`robustyaw.region.delay`) is
        found or, when stored, re-checked (its phase count must give 0 roots in
        ``Re s > 0``). Stored anchors are keyed by the exact centre member."""
        from robustyaw.region.delay import anchor_root_counts
        from robustyaw.region.engine import certify_cells, verify_cells

        di = [2 + self.family.names.index(n) for n in self.family.delay_names]
        out = np.ones(vlo.shape[0], dtype=bool)
        if not hasattr(self, "_plain"):
            self._plain = DelayOracle(self.family)
        rows = np.flatnonzero((vlo[:, di] > 0).any(axis=1))
        if not rows.size:
            return out
        zc = 0.5 * (vlo[rows] + vhi[rows])
        cells = np.stack([zc[:, 0], zc[:, 0], zc[:, 1], zc[:, 1]], axis=1)
        boxes = np.stack([zc[:, 2:], zc[:, 2:]], axis=2)
        keys = [tuple(float(x) for x in z) for z in zc]
        new = [i for i, k in enumerate(keys) if k not in self.anchors]
        if new and not rigorous:
            ok, cert = certify_cells(self._plain, cells[new], boxes=boxes[new])
            for j, i in enumerate(np.array(new)[ok]):
                self.anchors[keys[i]] = cert.select([j])
        have = [i for i, k in enumerate(keys) if k in self.anchors]
        if len(have) < len(keys):
            out[rows[[i for i in range(len(keys)) if i not in set(have)]]] = False
        if not have:
            return out
        from robustyaw.region.engine import CellCertificates

        stored = CellCertificates.concatenate([self.anchors[keys[i]] for i in have])
        good = (stored.boxes is not None and stored.cells.shape == (len(have), 4)
                and np.array_equal(stored.cells, cells[have])
                and np.array_equal(stored.boxes, boxes[have]))
        if not good:      # compare one by one (a forged entry fails only its own cell)
            same = np.array([np.array_equal(self.anchors[keys[i]].cells, cells[i:i + 1])
                             and self.anchors[keys[i]].boxes is not None
                             and np.array_equal(self.anchors[keys[i]].boxes, boxes[i:i + 1])
                             for i in have])
        else:
            same = np.ones(len(have), dtype=bool)
        re = verify_cells(self._plain, stored, rigorous=rigorous) & \
            (anchor_root_counts(self._plain, stored) == 0)
        out[rows[have]] = same & re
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
                    part = {idx[1:] + (0,) * (len(sub) - len(idx) + 1): v
                            for idx, v in ent if idx[0] == j}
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
            if lead_lo is None or not (lead_lo > 0 or lead_hi < 0) or any(
                    zlo[r, 3 + self.family.names.index(x)] < 0
                    for x in self.family.delay_names):
                continue
            lead = lead_lo if lead_lo > 0 else -lead_hi
            Wb = flint.arb(float(W[r]))
            m = sum(1 for a in amax if a != 0)
            ok[r] = all(m * amax[j] * Wb ** j < lead * Wb ** n for j in range(n)
                        if amax[j] != 0)
        return ok

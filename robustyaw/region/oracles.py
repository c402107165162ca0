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

from robustyaw.analyses.bernstein import bernstein_matrices, grid_point  # noqa: F401
from robustyaw.family.parametric import ParametricFamily
from robustyaw.region.arb_bernstein import BallBernstein, ball_power_ranges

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
    """Generic sound bounds for any :class:`ParametricFamily` (Bernstein enclosures).

    ``f_d = Re(conj(d) p(jw))`` is affine in the gains: ``f_d = f_0 + k1 f_1 + k2 f_2``
    with ``f_g = d_r R_g + d_i I_g`` polynomials in ``(w, q)``. Per box the Bernstein
    coefficients of every ``R_g`` and ``I_g`` over the ``(w, q)`` box are computed once
    (one matrix product for the frequency, the same coefficients for every box; closed
    forms for the variables of degree one), only over the variables the family depends
    on. The smallest Bernstein coefficient of ``f_d`` over the whole box (gains
    included) is then ``min_i [b_0 + min(k1_lo b_1, k1_hi b_1) + min(k2_lo b_2, k2_hi
    b_2)]_i``: the gains are multilinear, so their Bernstein coefficients are the
    vertex values and the minimum separates.
    """

    name = "bernstein"
    #: The frequency range starts as 2 intervals: a Bernstein bound over a wide interval
    #: often holds already, and fewer stored boxes make the re-check cheaper.
    initial_splits = 1

    def __init__(self, family: ParametricFamily):
        self.family = family
        T = family.tensor
        self._shape = (family.degree + 1, *T.shape[1:])
        R, I = self._parts()
        # gain components present: 0 (p0), 1 (k1 p1), 2 (k2 p2)
        slots = ((0, 0), (1, 0), (0, 1))
        comps = [g for g, (a, b) in enumerate(slots) if g == 0 or np.any(T[:, a, b])]
        RI = np.stack([np.stack([R[:, a, b], I[:, a, b]])
                       for a, b in (slots[g] for g in comps)])        # (G, 2, n+1, q...)
        # the parameters the family depends on (tensor axes 1..m of qshape), frequency last
        qshape = (family.degree + 1, *T.shape[3:])
        used_q = [ax for ax in range(1, len(qshape)) if qshape[ax] > 1
                  and np.any(np.take(RI, np.arange(1, qshape[ax]), axis=ax + 2))]
        self._w = family.degree > 0 and bool(np.any(RI[:, :, 1:]))
        RI = RI[(slice(None), slice(None), slice(None) if self._w else 0,
                 *(slice(None) if ax in used_q else 0 for ax in range(1, len(qshape))))]
        if self._w:
            RI = np.moveaxis(RI, 2, -1)                                   # (G, 2, q..., n+1)
        self._comps = tuple(comps)
        self._qzdims = tuple(ax + 2 for ax in used_q)                     # z columns of q
        self._qshape = tuple(qshape[ax] for ax in used_q)
        self._zdims = self._qzdims + ((0,) if self._w else ())
        self._cshape = self._qshape + ((family.degree + 1,) if self._w else ())
        self._used = self._zdims
        self._RI = np.ascontiguousarray(RI)
        n = family.degree
        self._Bc = np.array([[comb(i, l) / comb(n, l) if l <= i else 0.0
                              for i in range(n + 1)] for l in range(n + 1)])
        idx, val = family._nz
        self._mono_j = idx[:, 0]
        self._mono_e = idx[:, 1:]
        self._mono_val = val
        self._select = (idx[:, 0, None] == np.arange(n + 1)[None, :]).astype(float)
        j = np.arange(n + 1)
        self._re_sign = np.array([1.0, 0.0, -1.0, 0.0])[j % 4]   # Re (j w)^k / w^k
        self._im_sign = np.array([0.0, 1.0, 0.0, -1.0])[j % 4]

    @property
    def chunk(self) -> int:
        """Boxes per call (bounds the memory of the prepared Bernstein arrays)."""
        return int(max(100, 4_000_000 // (6 * len(self._comps) * int(np.prod(self._cshape)))))

    def _parts(self):
        """Tensors ``R``, ``I`` with ``Re(conj(d) p) = d_r R + d_i I`` (ascending s)."""
        T = self.family.tensor
        j = np.arange(self.family.degree + 1)
        re = np.array([1.0, 0.0, -1.0, 0.0])[j % 4]
        im = np.array([0.0, 1.0, 0.0, -1.0])[j % 4]
        extra = (None,) * (T.ndim - 1)
        return re[(slice(None), *extra)] * T, im[(slice(None), *extra)] * T

    def prepare(self, zlo, zhi, *, search: bool = True) -> dict:
        """Bernstein coefficients of every ``R_g``, ``I_g`` on the boxes' ``(q, w)`` part.

        ``RI`` (K, G, 2, N): the coefficients (frequency index last). Along the frequency
        each polynomial is shifted to the interval's lower end (Horner's Taylor shift),
        scaled to ``[0, 1]`` and converted with the one constant matrix of the Bernstein
        basis. ``RIabs`` (K, G, 2, N/(n+1)): ``sum_k |c_k| (|w_lo| + h)^k`` per
        coefficient column, transformed with ``|M|`` along the parameters: a bound on the
        magnitude of every term the coefficients are computed from (the rounding
        guard). ``RIraw`` (K, G, 2, N/(n+1)): the coefficients at the centre frequency,
        needed by the search only when the family has parameters to split (without them,
        ``raw`` is the bound over the whole box, also a lower bound at the centre).
        """
        K = zlo.shape[0]
        wc = 0.5 * (zlo[:, 0] + zhi[:, 0])
        want_raw = search and self.family.n_params > 0
        RI = self._RI
        G = RI.shape[0]
        qs = self._qshape
        raw = None
        if self._w:
            n = self.family.degree
            F = RI.reshape(-1, n + 1)                                     # (P, n+1)
            P = F.shape[0]
            lo = np.repeat(zlo[:, 0], P)
            h = np.repeat(zhi[:, 0] - zlo[:, 0], P)
            T = np.repeat(F.T[:, None, :], K, axis=1).reshape(n + 1, K * P)
            for i in range(n):                       # Taylor shift to the lower end
                for k in range(n - 1, i - 1, -1):
                    T[k] += lo * T[k + 1]
            hp = np.ones(K * P)
            for k in range(1, n + 1):                # scale to [0, 1]
                hp *= h
                T[k] *= hp
            b = (self._Bc.T @ T).reshape(n + 1, K, P).transpose(1, 2, 0)
            b = np.ascontiguousarray(b).reshape((K, G, 2, *qs, n + 1))
            top = np.abs(zlo[:, 0]) + (zhi[:, 0] - zlo[:, 0])
            pw = np.cumprod(np.concatenate([np.ones((K, 1)), np.repeat(top[:, None], n, 1)],
                                           axis=1), axis=1)
            babs = (pw @ np.abs(F).T).reshape((K, G, 2, *qs))
            if want_raw or (search and not qs):
                pc = np.cumprod(np.concatenate([np.ones((K, 1)), np.repeat(wc[:, None], n, 1)],
                                               axis=1), axis=1)
                atc = (pc @ F.T).reshape((K, G, 2, *qs))
                raw = atc if want_raw else None
        else:
            b = np.broadcast_to(RI, (K, *RI.shape))
            babs = np.abs(b)
            raw = b if want_raw else None
        for pos, zd in enumerate(self._qzdims):
            lo, hi = zlo[:, zd], zhi[:, zd]
            M = None if b.shape[pos + 3] == 2 else bernstein_matrices(lo, hi,
                                                                      b.shape[pos + 3] - 1)
            b = _transform(b, pos + 3, lo, hi, M=M)
            babs = _transform(babs, pos + 3, lo, hi, absolute=True, M=M)
            if raw is not None:
                raw = _transform(raw, pos + 3, lo, hi, M=M)
        out = {"zlo": zlo, "zhi": zhi, "wc": wc, "RI": b.reshape(K, G, 2, -1),
               "RIabs": babs.reshape(K, G, 2, -1)}
        if raw is not None:
            out["RIraw"] = np.ascontiguousarray(raw).reshape(K, G, 2, -1)
        if self._w and search and not qs:
            # no parameters: p_g(j w_c) = R_g(w_c) + j I_g(w_c) per gain component, so a
            # support point is a combination of these (no polynomial evaluation)
            out["Pc"] = atc[:, :, 0] + 1j * atc[:, :, 1]
        return out

    def _combine(self, d, X, zlo, zhi, absolute=False):
        """``b_0 + sum_g min(k_lo b_g, k_hi b_g)`` per ``(q, w)`` Bernstein index (with
        ``absolute``: ``|b_0| + sum_g max(|k_lo|, |k_hi|) |b_g|`` of the magnitudes)."""
        dr, di = d.real[:, None], d.imag[:, None]
        if absolute:
            dr, di = np.abs(dr), np.abs(di)
        tot = dr * X[:, 0, 0] + di * X[:, 0, 1]
        for gi, g in enumerate(self._comps[1:], start=1):
            f = dr * X[:, gi, 0] + di * X[:, gi, 1]
            lo, hi = zlo[:, g, None], zhi[:, g, None]
            if absolute:
                f *= np.maximum(np.abs(lo), np.abs(hi))
                tot += f
            else:
                tot += np.minimum(lo * f, hi * f)
        return tot

    def _lower(self, d, ctx, idx):
        full = idx.size == ctx["RI"].shape[0]
        RI = ctx["RI"] if full else ctx["RI"][idx]
        RIabs = ctx["RIabs"] if full else ctx["RIabs"][idx]
        zlo, zhi = (ctx["zlo"], ctx["zhi"]) if full else (ctx["zlo"][idx], ctx["zhi"][idx])
        b = self._combine(d, RI, zlo, zhi)
        i = np.argmin(b, axis=1)
        r = np.arange(b.shape[0])
        lb = b[r, i]
        mag = self._combine(d, RIabs, zlo, zhi, absolute=True).max(axis=1)
        return lb, mag, i, RI, zlo, zhi

    def bound(self, d, ctx, idx):
        """Bernstein lower bound of ``Re(conj(d) p(jw; z))`` over each box ``idx``."""
        lb, mag, raw, aux = self.bound_parts(d, ctx, idx)
        return lb, mag, self.support(ctx, aux, np.arange(idx.size)), raw

    def bound_parts(self, d, ctx, idx):
        """:meth:`bound` without the support point: ``(lb, mag, raw, aux)``; the support
        points of some of the boxes follow from ``aux`` (:meth:`support`)."""
        lb, mag, i, RI, zlo, zhi = self._lower(d, ctx, idx)
        if "RIraw" in ctx:
            RIraw = ctx["RIraw"] if idx.size == ctx["RIraw"].shape[0] else ctx["RIraw"][idx]
            raw = self._combine(d, RIraw, zlo, zhi).min(axis=1)
        else:
            raw = lb
        return lb, mag, raw, (d, idx, i, RI, zlo, zhi)

    def support(self, ctx, aux, sel):
        """``p(jw_c)`` at the minimising Bernstein grid point of the boxes ``sel`` (positions
        in the ``idx`` of :meth:`bound_parts`)."""
        d, idx, i, RI, zlo, zhi = aux
        d, i, zlo, zhi = d[sel], i[sel], zlo[sel], zhi[sel]
        if "Pc" in ctx:
            Pc = ctx["Pc"][idx[sel]]
            out = Pc[:, 0].copy()
            for gi, g in enumerate(self._comps[1:], start=1):   # the gain vertex
                f = d.real * RI[sel, gi, 0, i] + d.imag * RI[sel, gi, 1, i]
                out += np.where(zhi[:, g] * f < zlo[:, g] * f, zhi[:, g], zlo[:, g]) * Pc[:, gi]
            return out
        zc = 0.5 * (zlo + zhi)
        if self._qzdims:      # the parameters' grid point (the frequency is w_c)
            u = list(self._qzdims)
            zc[:, u] = grid_point(i // (self._cshape[-1] if self._w else 1), self._qshape,
                                  zlo[:, u], zhi[:, u])
        for gi, g in enumerate(self._comps[1:], start=1):   # the gain vertex of the minimum
            f = d.real * RI[sel, gi, 0, i] + d.imag * RI[sel, gi, 1, i]
            zc[:, g] = np.where(zhi[:, g] * f < zlo[:, g] * f, zhi[:, g], zlo[:, g])
        return self.image(ctx["wc"][idx[sel]], zc[:, 1:])

    def centre_image(self, ctx, idx):
        """``p(j w_c)`` at the centres of the prepared boxes ``idx`` (what :meth:`image`
        gives there; without parameters from the per-box ``p_g(j w_c)``)."""
        zlo, zhi = ctx["zlo"][idx], ctx["zhi"][idx]
        if "Pc" not in ctx:
            return self.image(ctx["wc"][idx], 0.5 * (zlo[:, 1:] + zhi[:, 1:]))
        Pc = ctx["Pc"][idx]
        out = Pc[:, 0].copy()
        for gi, g in enumerate(self._comps[1:], start=1):
            out += 0.5 * (zlo[:, g] + zhi[:, g]) * Pc[:, gi]
        return out

    def check_bound(self, d, zlo, zhi):
        """``(lb, mag)`` of :meth:`bound` for direction ``d[i]`` on box ``i`` (the re-check:
        no support point, no centre-frequency bound)."""
        ctx = self.prepare(zlo, zhi, search=False)
        lb, mag = self._lower(d, ctx, np.arange(zlo.shape[0]))[:2]
        return lb, mag

    def image(self, w, z) -> np.ndarray:
        """``p(jw)`` at points ``z``, from the family's non-zero monomials."""
        z = np.asarray(z, dtype=float)
        w = np.asarray(w, dtype=float)
        mono = np.broadcast_to(self._mono_val, (z.shape[0], self._mono_val.size)).copy()
        for ax in range(self._mono_e.shape[1]):
            e = self._mono_e[:, ax]
            if not np.any(e):
                continue
            if e.max() == 1:
                sel = np.flatnonzero(e)
                mono[:, sel] *= z[:, ax, None]
            else:                                   # powers once, then gathered
                zp = np.cumprod(np.concatenate([np.ones((z.shape[0], 1)),
                                                np.repeat(z[:, ax, None], e.max(), 1)],
                                               axis=1), axis=1)
                mono *= zp[:, e]
        c = mono @ self._select                                   # (K, n+1) coefficients
        n = self.family.degree
        wp = np.cumprod(np.concatenate([np.ones((w.size, 1)), np.repeat(w[:, None], n, 1)],
                                       axis=1), axis=1)
        cw = c * wp
        return cw @ self._re_sign + 1j * (cw @ self._im_sign)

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
        """Bernstein coefficients in arb balls: True where every one is > 0.

        Only the variables the family depends on are expanded; a variable whose
        interval is a point is substituted (its Bernstein coefficients are all the
        polynomial's value there), in balls like everything else
        (:class:`~robustyaw.region.arb_bernstein.BallBernstein`).
        """
        ball = BallBernstein(self.family.exact_tensor_entries(), self._shape)
        return ball.positive(np.asarray(d, dtype=complex), np.asarray(zlo, dtype=float),
                             np.asarray(zhi, dtype=float))

    def rigorous_modulus(self, zlo, zhi) -> np.ndarray:
        """No Rouche test: nothing is proven this way."""
        return np.zeros(zlo.shape[0], dtype=bool)

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """Cut-off re-derived from arb Bernstein coefficient ranges (per box)."""

        T_entries = self.family.exact_tensor_entries()
        shape = self.family.tensor.shape  # (n+1, 2, 2, ...)
        n = self.family.degree
        ok = np.zeros(zlo.shape[0], dtype=bool)
        for r in range(zlo.shape[0]):
            lo_b, hi_b = arb_power_ranges(T_entries, shape, n, zlo[r], zhi[r])
            ok[r] = _cutoff_arb(lo_b, hi_b, float(W[r]))
        return ok


def _transform(b, axis, lo, hi, absolute=False, M=None):
    """Bernstein transform of ``b`` (boxes first) along ``axis`` over ``[lo, hi]`` per box.

    ``absolute``: apply ``|M|`` (``b`` holds magnitudes already). ``M``: the boxes'
    :func:`~robustyaw.analyses.bernstein.bernstein_matrices` when already computed.
    """
    n = b.shape[axis] - 1
    if n == 1:  # b_0 = c_0 + lo c_1, b_1 = c_0 + hi c_1
        pre = (slice(None),) * axis
        c0, c1 = b[pre + (0,)], b[pre + (1,)]
        shp = (-1,) + (1,) * (c0.ndim - 1)
        lo, hi = lo.reshape(shp), hi.reshape(shp)
        if absolute:
            lo, hi = np.abs(lo), np.abs(hi)
        out = np.empty(b.shape)
        np.multiply(lo, c1, out=out[pre + (0,)])
        out[pre + (0,)] += c0
        np.multiply(hi, c1, out=out[pre + (1,)])
        out[pre + (1,)] += c0
        return out
    if M is None:
        M = bernstein_matrices(lo, hi, n)
    if absolute:
        M = np.abs(M)
    moved = np.moveaxis(b, axis, -1)
    K = moved.shape[0]
    res = np.matmul(moved.reshape(K, -1, n + 1), M).reshape(moved.shape)
    return np.moveaxis(res, -1, axis)


def _dense(F: dict, shape) -> list:
    import flint

    size = int(np.prod(shape))
    out = [flint.arb(0)] * size
    strides = np.cumprod((1,) + tuple(shape[::-1]))[::-1][1:]
    for idx, v in F.items():
        out[int(np.dot(idx, strides))] = v
    return out


_ARB_BC: dict[int, object] = {}


def _arb_matrix(lo: float, hi: float, n: int):
    """Ball version of :func:`robustyaw.analyses.bernstein.bernstein_matrices`:
    ``M[k][i] = sum_l C(k, l) lo^(k-l) h^l C(i, l) / C(n, l)``, as a flint ``arb_mat``
    (the conversion matrix ``C(i, l) / C(n, l)`` is exact rationals, built once)."""
    import flint

    if n not in _ARB_BC:
        _ARB_BC[n] = flint.arb_mat([[flint.fmpq(comb(i, l), comb(n, l)) if l <= i else 0
                                     for i in range(n + 1)] for l in range(n + 1)])
    a, h = flint.arb(lo), flint.arb(hi) - flint.arb(lo)
    apow, hpow = [flint.arb(1)], [flint.arb(1)]
    for _ in range(n):
        apow.append(apow[-1] * a)
        hpow.append(hpow[-1] * h)
    S = flint.arb_mat([[comb(k, l) * apow[k - l] * hpow[l] if l <= k else 0
                        for l in range(n + 1)] for k in range(n + 1)])
    return S * _ARB_BC[n]


def _transform_axis(F: list, shape, ax: int, M) -> list:
    """Apply ``M`` (an ``arb_mat``) along axis ``ax`` of the flat ball array ``F``."""
    import flint

    shape = tuple(shape)
    n1 = shape[ax]
    outer = int(np.prod(shape[:ax]))
    inner = int(np.prod(shape[ax + 1:]))
    idx = np.arange(len(F)).reshape(outer, n1, inner).transpose(0, 2, 1).reshape(-1, n1)
    rows = flint.arb_mat([[F[j] for j in r] for r in idx.tolist()]) * M
    out = [None] * len(F)
    for ri, r in enumerate(idx.tolist()):
        for i, j in enumerate(r):
            out[j] = rows[ri, i]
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


def arb_power_ranges(entries, shape, n, zlo_row, zhi_row):
    """Arb lower and upper ends of each power's coefficient over one parameter box.

    ``entries`` are the family's exact tensor entries ``(index, Fraction)`` (index 0 the
    power of ``s``); the range of power ``j`` is enclosed by its Bernstein coefficients on
    the box ``[zlo_row[1:], zhi_row[1:]]``, computed in arb balls
    (:func:`~robustyaw.region.arb_bernstein.ball_power_ranges`).
    """
    return ball_power_ranges(entries, shape, n, zlo_row, zhi_row)

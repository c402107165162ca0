"""The delayed yaw loop's oracle: exact phase-and-gain minimisation per box.

For the yaw loop with the flight computer's latency (:func:`robustyaw.family.yaw.
yaw_delay_family`), ``p(jw) = A(jw) + b exp(-j w T) (Kp + j w Kd)`` with
``A = (jw)^2 D(jw)`` the actuator and vehicle part, boxes
``z = (w, Kp, Kd, tau1, tau2, zeta, b, T)``. The functional
``f_d = Re(conj(d) p(jw))`` splits into two groups of independent parameters:

- the actuator part ``Re(conj(d) A(jw))``, minimised exactly over the actuator box at
  the centre frequency ``w_c`` (:func:`robustyaw.region.yaw_kernel.min_actuator`) and
  extended to the frequency interval by an interval Lipschitz bound of its derivative
  (the undelayed yaw oracle's bound without the gain terms);
- the delayed gain part ``b Re(conj(d) exp(-j theta) (Kp + j u))`` with
  ``theta = w T in [w_lo T_lo, w_hi T_hi] = [c - r, c + r]`` and ``u = w Kd`` over the
  product interval. For fixed ``theta`` it is linear in ``(Kp, u)`` (minimum at a
  corner); at a corner, with ``X + j Y = conj(d) exp(-j c) (Kp + j u)`` and
  ``R = |X + j Y|``, the minimum over ``|delta| <= r`` of ``X cos delta + Y sin delta``
  is ``-R`` when ``X + R cos r <= 0`` (the minimising phase lies inside) and
  ``X cos r - |Y| sin r`` (an end) otherwise; ``b > 0`` then sits at the end given by the
  sign. Exact over the box but for the coupling of ``w`` in ``theta`` and ``u``.

The sum of the two minima is a sound lower bound of ``f_d`` on the box, tight where the
phase width ``w T`` is small, so the region of a loop delay of tens of milliseconds is
resolved like the undelayed one. The Rouche test ``|(jw)^2 D(jw)| > |b (Kp + j w Kd)|``
holds for every delay (``|exp(-j w T)| = 1``) and is the undelayed oracle's. The
frequency cut-off is the retarded family's dominance bound (right half-plane,
:class:`~robustyaw.region.delay_oracle.DelayOracle`).

The stable member is the zero-delay one (the engine's Routh test of the centre's
polynomial), so every delay interval must start at 0: a family over ``[T_lo, T_hi]``
with ``T_lo > 0`` is refused (certify over ``[0, T_hi]``, which covers it), and a cell
box whose delay interval leaves 0 fails :meth:`YawDelayOracle.member_ok`.

The rigorous methods redo both minima and the Lipschitz bound in python-flint ``arb``
balls (phases, cosines and sines included), comparing by lower endpoints.

References
----------
Source paper eq. 18 (the yaw loop); J. K. Hale, S. M. Verduyn Lunel, *Introduction to
Functional Differential Equations*, Springer 1993, ch. 12 (retarded equations);
B. R. Barmish, *New Tools for Robustness of Linear Systems*, 1994, ch. 7 (zero exclusion).
"""

from __future__ import annotations

import numpy as np

import robustyaw.region.yaw_kernel as K
from robustyaw.errors import ModelError, RegionError
from robustyaw.family.delay import DelayFamily
from robustyaw.family.yaw import YAW_GAINS, YAW_PARAMS, yaw_delay_family
from robustyaw.region.yaw_oracle import YawOracle, actuator_ball_minimum, lower_min

__all__ = ["YawDelayOracle", "delayed_gain_minimum"]

#: Column of the delay in a box ``z = (w, Kp, Kd, tau1, tau2, zeta, b, T)``.
T_COL = 7


def delayed_gain_minimum(d, kp_lo, kp_hi, u_lo, u_hi, c, r, b_lo, b_hi):
    """Min of ``b Re(conj(d) exp(-j theta) (Kp + j u))`` over ``theta in [c - r, c + r]``,
    ``Kp``, ``u`` and ``b > 0`` in their intervals (arrays broadcast; see the module text).

    Returns ``(minimum, kp, u, theta, b)`` of a minimiser.
    """
    vr = d.real * np.cos(c) - d.imag * np.sin(c)        # v = d exp(j c)
    vi = d.real * np.sin(c) + d.imag * np.cos(c)
    cr, sr = np.cos(np.minimum(r, np.pi)), np.sin(np.minimum(r, np.pi))
    best = None
    for kp in (kp_lo, kp_hi):
        for u in (u_lo, u_hi):
            X = vr * kp + vi * u
            Y = vr * u - vi * kp
            R = np.hypot(X, Y)
            inside = (X + R * cr <= 0) | (r >= np.pi)
            val = np.where(inside, -R, X * cr - np.abs(Y) * sr)
            dl = np.where(inside, np.arctan2(-Y, -X), np.where(Y >= 0, -r, r))
            if best is None:
                best, bkp, bu, bth = val, np.broadcast_to(kp, val.shape), \
                    np.broadcast_to(u, val.shape), c + dl
            else:
                m = val < best
                best = np.where(m, val, best)
                bkp, bu, bth = np.where(m, kp, bkp), np.where(m, u, bu), \
                    np.where(m, c + dl, bth)
    b = np.where(best >= 0, b_lo, b_hi)
    return b * best, bkp, bu, bth, b


def _phase(wl, wh, tl, th):
    """Midpoint and half-width of ``w T`` over the box (w, T >= 0)."""
    a, b = wl * tl, wh * th
    return 0.5 * (a + b), 0.5 * (b - a)


class YawDelayOracle:
    """Tight bounds for the delayed yaw family (see the module text)."""

    name = "yaw-delay-exact"
    chunk = 60_000

    def __init__(self, family: DelayFamily):
        if not isinstance(family, DelayFamily) or family.names != (*YAW_PARAMS, "T") \
                or family.gain_names != YAW_GAINS or family.delay_names != ("T",):
            raise RegionError("YawDelayOracle needs the delayed yaw family "
                              "(robustyaw.family.yaw.yaw_delay_family), got "
                              f"{type(family).__name__} {getattr(family, 'names', None)}")
        data = family.to_dict()
        try:
            ref = yaw_delay_family(*family.box).to_dict()
        except ModelError as exc:
            raise RegionError(f"YawDelayOracle: {exc}") from None
        if any(data.get(k) != ref.get(k) for k in ("p0", "p1", "p2", "delayed")):
            raise RegionError("YawDelayOracle needs s^2 D(s) + b exp(-s T) (Kp + Kd s); the "
                              "family's terms differ")
        lo, hi = family.box[-1]
        if lo != 0:
            raise RegionError(f"YawDelayOracle needs the delay interval to start at 0 (the "
                              f"zero-delay member is the stable one), got `T` in [{lo!r}, "
                              f"{hi!r}]: certify over [0, {hi!r}], which covers it")
        self.family = family
        from robustyaw.region.delay_oracle import DelayOracle

        self._plain = YawOracle(family.zero_delay())
        self._dominance = DelayOracle(family)

    @staticmethod
    def _q(zlo, zhi):
        q = np.empty((zlo.shape[0], 12))
        q[:, 0::2] = zlo[:, 1:T_COL]
        q[:, 1::2] = zhi[:, 1:T_COL]
        return q

    def prepare(self, zlo, zhi) -> dict:
        """Direction-independent data: kernel rows, the actuator part's Lipschitz bounds,
        the phase interval over the box and at the centre frequency, the ``u`` ranges."""
        q = self._q(zlo, zhi)
        qa = q.copy()
        qa[:, K.KD_LO:K.KD_HI + 1] = 0.0
        wl, wh = zlo[:, 0], zhi[:, 0]
        wc = 0.5 * (wl + wh)
        l_re, l_im = K.lipschitz(wl, wh, qa)
        tl, th = zlo[:, T_COL], zhi[:, T_COL]
        c, r = _phase(wl, wh, tl, th)
        cc, rc = _phase(wc, wc, tl, th)
        kd = np.stack([zlo[:, 2], zhi[:, 2]])
        u = np.stack([wl * kd[0], wl * kd[1], wh * kd[0], wh * kd[1]])
        (_, q5h), (_, q4h), (_, q3h) = K.coefficient_ranges(q)
        lo_abs, hi_abs = np.abs(zlo[:, 1:3]), np.abs(zhi[:, 1:3])
        mag = (q5h * wh**5 + q4h * wh**4 + q3h * wh**3 + wh**2
               + zhi[:, 6] * (np.maximum(lo_abs[:, 1], hi_abs[:, 1]) * wh
                              + np.maximum(lo_abs[:, 0], hi_abs[:, 0])))
        return {"q": q, "w": wc, "h": 0.5 * (wh - wl), "l_re": l_re, "l_im": l_im,
                "c": c, "r": r, "cc": cc, "rc": rc, "u_lo": u.min(axis=0),
                "u_hi": u.max(axis=0), "uc_lo": wc * kd.min(axis=0),
                "uc_hi": wc * kd.max(axis=0), "mag": mag, "zlo": zlo, "zhi": zhi}

    def bound(self, d, ctx, idx):
        """``(lb, mag, support, raw)`` for the boxes ``idx`` of a prepared context."""
        q, w, h = ctx["q"][idx], ctx["w"][idx], ctx["h"][idx]
        a_min, t1, s2, rr = K.min_actuator(d.real, d.imag, w, q)
        lip = np.abs(d.real) * ctx["l_re"][idx] + np.abs(d.imag) * ctx["l_im"][idx]
        kl, kh, bl, bh = q[:, K.KP_LO], q[:, K.KP_HI], q[:, K.B_LO], q[:, K.B_HI]
        g, *_ = delayed_gain_minimum(d, kl, kh, ctx["u_lo"][idx], ctx["u_hi"][idx],
                                     ctx["c"][idx], ctx["r"][idx], bl, bh)
        gc, kp, u, th, b = delayed_gain_minimum(d, kl, kh, ctx["uc_lo"][idx],
                                                ctx["uc_hi"][idx], ctx["cc"][idx],
                                                ctx["rc"][idx], bl, bh)
        support = K.image(w, t1, s2, rr, 0.0, 0.0, 0.0) + b * np.exp(-1j * th) * (kp + 1j * u)
        return a_min - lip * h + g, ctx["mag"][idx] + lip * h, support, a_min + gc

    def image(self, w, z) -> np.ndarray:
        """``p(jw)`` at points ``z = (Kp, Kd, tau1, tau2, zeta, b, T)``."""
        t2 = z[:, 3]
        a = K.image(w, z[:, 2], t2 * t2, z[:, 4] * t2, 0.0, 0.0, 0.0)
        return a + z[:, 5] * np.exp(-1j * w * z[:, 6]) * (z[:, 0] + 1j * w * z[:, 1])

    def modulus(self, ctx):
        """Rouche margin ``|s^2 D| - |b (Kp + Kd s)|`` on each frequency interval (any delay)."""
        return K.modulus_margin(ctx["zlo"][:, 0], ctx["zhi"][:, 0], ctx["q"])

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """The retarded dominance cut-off (right half-plane, every delay)."""
        return self._dominance.cutoff(zlo, zhi)

    def member_ok(self, vlo, vhi, rigorous: bool = False) -> np.ndarray:
        """The zero-delay member lies in the cell's set: its delay interval starts at 0."""
        return (vlo[:, 2 + 4] == 0) & (vhi[:, 2 + 4] >= 0)

    # ---------------------------------------------------------------- rigorous
    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """Both minima and the Lipschitz bound in arb balls: True where ``f_d > 0``."""
        return np.array([_rigorous_bound(complex(d[r]), zlo[r], zhi[r])
                         for r in range(zlo.shape[0])], dtype=bool)

    def rigorous_modulus(self, zlo, zhi) -> np.ndarray:
        """The Rouche margin proven in arb balls (the undelayed oracle's check)."""
        return self._plain.rigorous_modulus(zlo[:, :T_COL], zhi[:, :T_COL])

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """``W`` at least the dominance cut-off, in arb balls."""
        return self._dominance.rigorous_cutoff_ok(W, zlo, zhi)


def _rigorous_bound(d: complex, zlo, zhi) -> bool:
    import flint

    arb = flint.arb
    if not (zlo[0] >= 0 and zlo[T_COL] >= 0 and zhi[0] >= zlo[0]
            and zhi[T_COL] >= zlo[T_COL]):
        return False
    wl, wh = float(zlo[0]), float(zhi[0])
    wcf = 0.5 * (wl + wh)
    w = arb(wcf)
    h = max((w - arb(wl)).upper(), (arb(wh) - w).upper(), key=float)
    dr, di = arb(d.real), arb(d.imag)
    kpl, kph, kdl, kdh = (arb(float(x)) for x in (zlo[1], zhi[1], zlo[2], zhi[2]))
    t1l, t1h, t2l, t2h = (arb(float(x)) for x in (zlo[3], zhi[3], zlo[4], zhi[4]))
    zl, zh, bl, bh = (arb(float(x)) for x in (zlo[5], zhi[5], zlo[6], zhi[6]))
    tl, th = arb(float(zlo[T_COL])), arb(float(zhi[T_COL]))
    w2 = w * w
    w3, w4 = w2 * w, w2 * w2
    w5 = w4 * w
    a_min = actuator_ball_minimum(dr, di, w2, w3, w4, w5, t1l, t1h, t2l, t2h, zl, zh)
    # Lipschitz bound of the actuator part's derivative (no gain terms), outward
    wlo, whi = arb(wl), arb(wh)
    q5l, q5h = (t1l * t2l * t2l).lower(), (t1h * t2h * t2h).upper()
    q4l, q4h = (t2l * t2l + 2 * zl * t1l * t2l).lower(), (t2h * t2h + 2 * zh * t1h * t2h).upper()
    q3l, q3h = (t1l + 2 * zl * t2l).lower(), (t1h + 2 * zh * t2h).upper()
    re_lo = (4 * q4l * wlo**3 - 2 * whi).lower()
    re_hi = (4 * q4h * whi**3 - 2 * wlo).upper()
    im_lo = (5 * q5l * wlo**4 - 3 * q3h * whi**2).lower()
    im_hi = (5 * q5h * whi**4 - 3 * q3l * wlo**2).upper()
    l_re = -lower_min(-abs(re_lo), -abs(re_hi))
    l_im = -lower_min(-abs(im_lo), -abs(im_hi))
    lip = (abs(dr) * l_re + abs(di) * l_im).upper()
    # delayed gain part: phase interval [c - r, c + r] enclosing [wl tl, wh th]
    a, b = (wlo * tl).lower(), (whi * th).upper()
    c = arb(0.5 * (float(a) + float(b)))
    r = max((b - c).upper(), (c - a).upper(), key=float)
    cs, sn = c.cos(), c.sin()
    vr = dr * cs - di * sn
    vi = dr * sn + di * cs
    prods = (wlo * kdl, wlo * kdh, whi * kdl, whi * kdh)
    u_lo = lower_min(*prods)
    u_hi = -lower_min(*(-x for x in prods))
    big = not r < arb.pi()
    cr, sr = r.cos(), r.sin()
    vals = []
    for kp in (kpl, kph):
        for u in (u_lo, u_hi):
            X = vr * kp + vi * u
            Y = vr * u - vi * kp
            R = (X * X + Y * Y).sqrt()
            if not big and X + R * cr > 0:       # the minimising phase is outside
                vals.append(X * cr - abs(Y) * sr)
            else:
                vals.append(-R)
    g = lower_min(*vals)
    bg = lower_min(bl * g, bh * g)
    return bool(a_min + bg - lip * h > 0)

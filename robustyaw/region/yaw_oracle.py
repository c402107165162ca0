"""The yaw family's fast oracle: exact minimisation over the actuator box.

Same protocol as :class:`robustyaw.region.oracles.BernsteinOracle`, for the yaw
family ``p = s^2 D(s) + b (Kp + Kd s)`` only (:mod:`robustyaw.family.yaw`). Boxes
``z = (w, Kp, Kd, tau1, tau2, zeta, b)``. At the centre frequency ``w_c`` of the
interval the functional ``f_d = Re(conj(d) p(jw_c))`` splits into an actuator part
``A(tau1, tau2, zeta)`` and a gain part ``b (d_r Kp + d_i w Kd)``, each minimised
*exactly* over the box (:func:`robustyaw.region.yaw_kernel.support`); the interval
is covered by subtracting ``L h`` with an interval-arithmetic Lipschitz bound ``L``
of ``d f_d / dw``. A Rouche-type modulus test (``|s^2 D| > |b (Kp + Kd s)|``)
proves high-frequency intervals without a direction.

The rigorous methods redo the same bounds in python-flint ``arb`` balls, taking
minima of candidate values by their lower endpoints, so no branch depends on a
rounded comparison.
"""

from __future__ import annotations

import numpy as np

import robustyaw.region.yaw_kernel as K
from robustyaw.errors import RegionError
from robustyaw.family.yaw import YAW_GAINS, YAW_PARAMS, YawFamily

__all__ = ["YawOracle", "lower_min", "quad_min", "actuator_ball_minimum",
           "rigorous_support"]


def _q(zlo: np.ndarray, zhi: np.ndarray) -> np.ndarray:
    """Kernel rows (K, 12) from boxes over (w, Kp, Kd, tau1, tau2, zeta, b)."""
    q = np.empty((zlo.shape[0], 12))
    q[:, 0::2] = zlo[:, 1:]
    q[:, 1::2] = zhi[:, 1:]
    return q


class YawOracle:
    """Exact-minimisation bounds for the yaw family (fast, tight)."""

    name = "yaw-exact"

    def __init__(self, family: YawFamily):
        if family.names != YAW_PARAMS or family.gain_names != YAW_GAINS:
            raise RegionError("YawOracle needs the yaw family (parameters "
                              f"{YAW_PARAMS}, gains {YAW_GAINS}), got {family.names}")
        if np.any(family.lower <= 0):
            raise RegionError("YawOracle needs tau1, tau2, zeta, b > 0 on the box")
        self.family = family

    chunk = 60_000

    def prepare(self, zlo, zhi) -> dict:
        """Direction-independent data of the boxes (kernel rows, Lipschitz bounds)."""
        q = _q(zlo, zhi)
        wl, wh = zlo[:, 0], zhi[:, 0]
        l_re, l_im = K.lipschitz(wl, wh, q)
        return {"q": q, "w": 0.5 * (wl + wh), "h": 0.5 * (wh - wl), "l_re": l_re,
                "l_im": l_im, "mag": self._magnitude(wh, q), "zlo": zlo, "zhi": zhi}

    def bound(self, d, ctx, idx):
        """``(lb, mag, support, raw)``: ``f_min(w_c) - L h``, its scale, a support point's
        image and ``f_min(w_c)`` for the boxes ``idx`` of a prepared context."""
        q, w, h = ctx["q"][idx], ctx["w"][idx], ctx["h"][idx]
        fmin, s = K.support(d, w, q, True)
        lip = np.abs(d.real) * ctx["l_re"][idx] + np.abs(d.imag) * ctx["l_im"][idx]
        return fmin - lip * h, ctx["mag"][idx] + lip * h, s, fmin

    def image(self, w, z) -> np.ndarray:
        """``p(jw)`` at points ``z = (Kp, Kd, tau1, tau2, zeta, b)``."""
        t2 = z[:, 3]
        return K.image(w, z[:, 2], t2 * t2, z[:, 4] * t2, z[:, 5], z[:, 0], z[:, 1])

    @staticmethod
    def _magnitude(w, q):
        (_, q5h), (_, q4h), (_, q3h) = K.coefficient_ranges(q)
        kp = np.abs(q[:, 0:2]).max(1)
        kd = np.abs(q[:, 2:4]).max(1)
        return (q5h * w**5 + q4h * w**4 + q3h * w**3 + w**2
                + q[:, 11] * (kd * w + kp))

    def modulus(self, ctx):
        """Normalised Rouche margin on each frequency interval of a prepared context."""
        return K.modulus_margin(ctx["zlo"][:, 0], ctx["zhi"][:, 0], ctx["q"])

    def cutoff(self, zlo, zhi) -> np.ndarray:
        """Fujiwara-type cut-off from the exact coefficient ranges."""
        return K.cutoff(_q(zlo, zhi))

    # ---------------------------------------------------------------- rigorous
    def rigorous_bound(self, d, zlo, zhi) -> np.ndarray:
        """``f_min(w_c) - L h > 0`` proven in arb balls, per box."""
        return rigorous_support(d, zlo, zhi)

    def rigorous_modulus(self, zlo, zhi) -> np.ndarray:
        """Rouche margin > 0 proven in arb balls, per box."""
        return np.array([_rigorous_modulus(zlo[r], zhi[r]) for r in range(zlo.shape[0])],
                        dtype=bool)

    def rigorous_cutoff_ok(self, W, zlo, zhi) -> np.ndarray:
        """``W`` beyond which the even or odd part provably has no zero, per box."""
        return np.array([_rigorous_cutoff(float(W[r]), zlo[r], zhi[r])
                         for r in range(zlo.shape[0])], dtype=bool)


def lower_min(*xs):
    """Exact lower bound of ``min(xs)`` (compares exact lower endpoints)."""
    best = xs[0].lower()
    for x in xs[1:]:
        lo = x.lower()
        if lo < best:
            best = lo
    return best


def quad_min(alpha, bb, lo, hi):
    """Lower bound of ``alpha t^2 + bb t`` over ``t in [lo, hi]`` (arb; lo > 0)."""
    g_lo = alpha * lo * lo + bb * lo
    g_hi = alpha * hi * hi + bb * hi
    if alpha > 0:
        ts = -bb / (2 * alpha)
        if ts.upper() < lo or ts.lower() > hi:  # vertex outside: convex, min at an end
            return lower_min(g_lo, g_hi)
        return lower_min(g_lo, g_hi, -(bb * bb) / (4 * alpha))
    if alpha < 0:  # concave: minimum at an end
        return lower_min(g_lo, g_hi)
    # sign of alpha unknown: bound the two terms separately
    return lower_min(alpha * lo * lo, alpha * hi * hi) + lower_min(bb * lo, bb * hi)


def actuator_ball_minimum(dr, di, w2, w3, w4, w5, t1l, t1h, t2l, t2h, zl, zh):
    """Lower bound (an exact arb point) of the actuator part ``A`` of ``f_d`` at ``w_c``
    over ``tau1 in {t1l, t1h}``, ``tau2 in [t2l, t2h]``, ``zeta in [zl, zh]`` (balls;
    ``w2 ... w5`` the powers of ``w_c``).

    ``A = alpha tau2^2 + beta zeta tau2 + gamma`` for each end of tau1 (it is linear in
    tau1, so an end is the minimum); ``beta zeta`` is bounded below over the zeta
    interval, then the quadratic in tau2 by :func:`quad_min`. Shared by this oracle and
    the loop-delay one (:mod:`robustyaw.region.yaw_delay_oracle`).
    """
    drw4, diw3, ndrw2 = dr * w4, di * w3, -dr * w2   # the same for both ends of tau1
    cands = []
    for t1 in (t1l, t1h):
        dit1 = di * t1
        alpha = drw4 + dit1 * w5                        # dr w^4 + di tau1 w^5
        beta = 2 * (dr * t1 * w4 - diw3)                # 2 (dr tau1 w^4 - di w^3)
        gamma = ndrw2 - dit1 * w3                       # -dr w^2 - di tau1 w^3
        bb = beta * zl
        b2 = beta * zh
        if b2.lower() < bb.lower():
            bb = b2
        cands.append(quad_min(alpha, bb.lower(), t2l, t2h) + gamma)
    a, b = cands
    return a.lower() if a.lower() <= b.lower() else b.lower()


def rigorous_support(d, zlo, zhi) -> np.ndarray:
    """Per box: ``f_min(w_c) - L h > 0`` proven in arb balls (``d`` unit directions).

    The balls of what several boxes share (the frequency interval's centre, powers and
    half-width; the actuator box's ends and coefficient ranges; the gain box's ends;
    the Lipschitz bound of the frequency interval and actuator box) are built once per
    distinct interval and reused: the same ball operations as box by box, without
    repeating them.
    """
    import flint

    arb = flint.arb
    n = zlo.shape[0]
    out = np.zeros(n, dtype=bool)
    if n == 0:
        return out
    lo, hi = zlo.tolist(), zhi.tolist()
    dre, dim = np.real(d).tolist(), np.imag(d).tolist()
    freq: dict = {}
    act: dict = {}
    gain: dict = {}
    lre: dict = {}
    for r in range(n):
        zl_r, zh_r = lo[r], hi[r]
        fk = (zl_r[0], zh_r[0])
        F = freq.get(fk)
        if F is None:
            F = freq[fk] = _frequency_balls(*fk)
        w, h, w2, w3, w4, w5, wlo, whi, w_lo3, w_hi3, w_lo2, w_hi2, w_lo4, w_hi4 = F
        ak = (zl_r[3], zh_r[3], zl_r[4], zh_r[4], zl_r[5], zh_r[5])
        A = act.get(ak)
        if A is None:
            A = act[ak] = _actuator_balls(*ak)
        t1l, t1h, t2l, t2h, zl, zh, q5l, q5h, q4l, q4h, q3l, q3h = A
        gk = (zl_r[1], zh_r[1], zl_r[2], zh_r[2], zl_r[6], zh_r[6])
        G = gain.get(gk)
        if G is None:
            G = gain[gk] = _gain_balls(*gk)
        kpl, kph, kdl, kdh, bl, bh, q1l, q1h = G
        lk = (fk, ak)
        l_re = lre.get(lk)
        if l_re is None:  # the real part's Lipschitz bound has no gain term
            re_lo = (4 * q4l * w_lo3 - 2 * whi).lower()
            re_hi = (4 * q4h * w_hi3 - 2 * wlo).upper()
            l_re = lre[lk] = -lower_min(-abs(re_lo), -abs(re_hi))
        dr, di = arb(dre[r]), arb(dim[r])
        a_min = actuator_ball_minimum(dr, di, w2, w3, w4, w5, t1l, t1h, t2l, t2h, zl, zh)
        diw = di * w
        g_min = lower_min(dr * kpl, dr * kph) + lower_min(diw * kdl, diw * kdh)
        bg_min = lower_min(bl * g_min, bh * g_min)
        # Lipschitz bound of d f_d/dw over [wl, wh] and the box: endpoint interval
        # arithmetic (every factor is positive except the gains), rounded outward
        im_lo = (5 * q5l * w_lo4 - 3 * q3h * w_hi2 + q1l).lower()
        im_hi = (5 * q5h * w_hi4 - 3 * q3l * w_lo2 + q1h).upper()
        l_im = -lower_min(-abs(im_lo), -abs(im_hi))
        lip = (abs(dr) * l_re + abs(di) * l_im).upper()
        out[r] = bool(a_min + bg_min - lip * h > 0)
    return out


def _frequency_balls(wl: float, wh: float) -> tuple:
    """Centre ``w_c``, half-width ``h`` (rounded up) and the powers of one interval."""
    import flint

    arb = flint.arb
    w = arb(0.5 * (wl + wh))
    h = (w - arb(wl)).upper()
    h2 = (arb(wh) - w).upper()
    if h2 > h:
        h = h2
    w2 = w * w
    w3, w4 = w2 * w, w2 * w2
    wlo, whi = arb(wl), arb(wh)
    return (w, h, w2, w3, w4, w4 * w, wlo, whi, wlo**3, whi**3, wlo**2, whi**2, wlo**4,
            whi**4)


def _actuator_balls(t1lo, t1hi, t2lo, t2hi, zlo_, zhi_) -> tuple:
    """Ends of one actuator box and the exact ranges of the coefficients ``q5, q4, q3``."""
    import flint

    arb = flint.arb
    t1l, t1h, t2l, t2h, zl, zh = (arb(float(x)) for x in (t1lo, t1hi, t2lo, t2hi, zlo_, zhi_))
    q5l, q5h = (t1l * t2l * t2l).lower(), (t1h * t2h * t2h).upper()
    q4l, q4h = (t2l * t2l + 2 * zl * t1l * t2l).lower(), (t2h * t2h + 2 * zh * t1h * t2h).upper()
    q3l, q3h = (t1l + 2 * zl * t2l).lower(), (t1h + 2 * zh * t2h).upper()
    return t1l, t1h, t2l, t2h, zl, zh, q5l, q5h, q4l, q4h, q3l, q3h


def _gain_balls(kplo, kphi, kdlo, kdhi, blo, bhi) -> tuple:
    """Ends of one gain box and ``b`` interval, and the range of ``q1 = b Kd``."""
    import flint

    arb = flint.arb
    kpl, kph, kdl, kdh, bl, bh = (arb(float(x)) for x in (kplo, kphi, kdlo, kdhi, blo, bhi))
    prods = (bl * kdl, bl * kdh, bh * kdl, bh * kdh)
    q1l = lower_min(*prods)
    q1h = -lower_min(*(-x for x in prods))
    return kpl, kph, kdl, kdh, bl, bh, q1l, q1h


def _rigorous_modulus(zlo, zhi) -> bool:
    import flint

    arb = flint.arb
    wl, wh = arb(float(zlo[0])), arb(float(zhi[0]))
    t1l, t2l, t2h = arb(float(zlo[3])), arb(float(zlo[4])), arb(float(zhi[4]))
    z = arb(float(zlo[5]))
    vl, vh = (wl * t2l) ** 2, (wh * t2h) ** 2
    vs = 1 - 2 * z * z

    def f(v):
        return (1 - v) ** 2 + 4 * z * z * v

    if vs.upper() < vl.lower():
        fmin = f(vl).lower()
    elif vs.lower() > vh.upper():
        fmin = f(vh).lower()
    else:
        fmin = lower_min(f(vl), f(vh), 4 * z * z * (1 - z * z))
    if not fmin > 0:
        return False
    a_lo = wl * wl * (1 + (wl * t1l) ** 2).sqrt() * fmin.sqrt()
    kp = max(abs(float(zlo[1])), abs(float(zhi[1])))
    kd = max(abs(float(zlo[2])), abs(float(zhi[2])))
    g_hi = arb(float(zhi[6])) * (arb(kp) ** 2 + (wh * arb(kd)) ** 2).sqrt()
    return bool(a_lo - g_hi > 0)


def _rigorous_cutoff(W: float, zlo, zhi) -> bool:
    import flint

    arb = flint.arb
    Wb = arb(W)
    t1l, t1h, t2l, t2h = (arb(float(x)) for x in (zlo[3], zhi[3], zlo[4], zhi[4]))
    zl, zh, bh = arb(float(zlo[5])), arb(float(zhi[5])), arb(float(zhi[6]))
    q5l = t1l * t2l * t2l
    q4l = t2l * t2l + 2 * zl * t1l * t2l
    q3h = t1h + 2 * zh * t2h
    q0h = bh * max(abs(float(zlo[1])), abs(float(zhi[1])))
    q1h = bh * max(abs(float(zlo[2])), abs(float(zhi[2])))
    W2, W4 = Wb * Wb, Wb ** 4
    even = bool(2 * W2 < q4l * W4) and bool(2 * q0h < q4l * W4)
    odd = bool(2 * q3h * W2 < q5l * W4) and bool(2 * q1h < q5l * W4)
    return even or odd

"""Exact bounds of the yaw family over flat arrays of boxes (the yaw oracle's kernel).

Every function takes ``q``, an array of shape ``(K, 12)`` whose rows are boxes of
the yaw family (see :mod:`robustyaw.region.yaw_oracle`)::

    kp_lo kp_hi kd_lo kd_hi tau1_lo tau1_hi tau2_lo tau2_hi zeta_lo zeta_hi b_lo b_hi

and frequencies of shape ``(K,)``; one row is one (gain cell, actuator sub-box,
frequency interval) combination, so a whole quadtree level is one numpy call.

``p(jw) = Re + j Im`` with ``Re = q4 w^4 - w^2 + b Kp``,
``Im = q5 w^5 - q3 w^3 + b Kd w``, ``q5 = tau1 tau2^2``,
``q4 = tau2^2 + 2 tau1 zeta tau2``, ``q3 = tau1 + 2 zeta tau2``.
"""

from __future__ import annotations

import numpy as np

KP_LO, KP_HI, KD_LO, KD_HI, T1_LO, T1_HI, T2_LO, T2_HI, Z_LO, Z_HI, B_LO, B_HI = range(12)


def make_boxes(cells: np.ndarray, tau1, tau2, zeta, b) -> np.ndarray:
    """Rows ``(K, 12)`` for gain cells ``(K, 4)`` and one parameter box."""
    cells = np.asarray(cells, dtype=float).reshape(-1, 4)
    rest = np.array([*tau1, *tau2, *zeta, *b], dtype=float)
    return np.concatenate([cells, np.broadcast_to(rest, (cells.shape[0], 8))], axis=1)


def coefficient_ranges(q):
    """Exact ranges of q5, q4, q3 per row (each increases in every parameter)."""
    a, b, c, d, e, f = (q[:, i] for i in range(T1_LO, Z_HI + 1))
    return (a * c * c, b * d * d), (c * c + 2 * a * e * c, d * d + 2 * b * f * d), \
        (a + 2 * e * c, b + 2 * f * d)


def min_actuator(dr, di, w, q, exact: bool = True):
    """Min over each row's actuator box of ``A = Re(conj(d) (jw)^2 D(jw))``.

    ``A`` is affine in tau1 (minimum at an end); for fixed tau1,
    ``A = alpha tau2^2 + beta zeta tau2 + gamma``: zeta at the end given by the sign
    of ``beta`` (tau2 > 0), then an exact minimum of a quadratic in tau2. With
    ``exact=False`` (s2, r) = (tau2^2, zeta tau2) are treated as independent over
    their box (the mapping theorem's multilinear over-bound).
    Returns ``(A_min, tau1, s2, r)`` of a minimiser.
    """
    w2 = w * w
    w3 = w2 * w
    w4 = w2 * w2
    w5 = w4 * w
    best = None
    for col in (T1_LO, T1_HI):
        t1 = q[:, col]
        alpha = dr * w4 + di * t1 * w5
        beta = 2.0 * (dr * t1 * w4 - di * w3)
        gamma = -dr * w2 - di * t1 * w3
        lo, hi = q[:, T2_LO], q[:, T2_HI]
        if exact:
            zs = np.where(beta >= 0, q[:, Z_LO], q[:, Z_HI])
            bb = beta * zs
            with np.errstate(divide="ignore", invalid="ignore"):
                ts = np.where(alpha > 0, np.clip(-bb / (2 * alpha), lo, hi), lo)
            cands = np.stack([lo, hi, ts])
            vals = alpha * cands**2 + bb * cands
            k = np.argmin(vals, axis=0)
            t2 = np.take_along_axis(cands, k[None], 0)[0]
            val = np.take_along_axis(vals, k[None], 0)[0]
            s2, r = t2 * t2, zs * t2
        else:
            s2 = np.where(alpha >= 0, lo * lo, hi * hi)
            r = np.where(beta >= 0, q[:, Z_LO] * lo, q[:, Z_HI] * hi)
            val = alpha * s2 + beta * r
        val = val + gamma
        if best is None:
            best, bt1, bs2, br = val, t1, s2, r
        else:
            m = val < best
            best = np.where(m, val, best)
            bt1, bs2, br = np.where(m, t1, bt1), np.where(m, s2, bs2), np.where(m, r, br)
    return best, bt1, bs2, br


def image(w, t1, s2, r, b, kp, kd):
    """p(jw) of the reparametrised family (arrays broadcast)."""
    w2 = w * w
    re = (s2 + 2 * t1 * r) * w2 * w2 - w2 + b * kp
    im = t1 * s2 * w2 * w2 * w - (t1 + 2 * r) * w2 * w + b * kd * w
    return re + 1j * im


def support(d, w, q, exact: bool = True):
    """Min over each row's box of ``Re(conj(d) p(jw))`` and the image of a minimiser.

    ``f_d = A(actuator) + b G(Kp, Kd)`` with ``G = d_r Kp + d_i w Kd``: independent
    parameter groups, so the minimum is the sum of the two minima; ``G`` is linear
    (corner minimum) and ``b > 0`` then sits at the end matching the sign of ``G``.
    """
    dr, di = d.real, d.imag
    a_min, t1, s2, r = min_actuator(dr, di, w, q, exact)
    kp = np.where(dr >= 0, q[:, KP_LO], q[:, KP_HI])
    kd = np.where(di * w >= 0, q[:, KD_LO], q[:, KD_HI])
    g = dr * kp + di * w * kd
    b = np.where(g >= 0, q[:, B_LO], q[:, B_HI])
    return a_min + b * g, image(w, t1, s2, r, b, kp, kd)


def lipschitz(wl, wh, q):
    """Bounds on ``|d Re p(jw)/dw|`` and ``|d Im p(jw)/dw|`` on [wl, wh] x row box.

    ``Re' = 4 q4 w^3 - 2 w`` and ``Im' = 5 q5 w^4 - 3 q3 w^2 + q1`` evaluated in
    interval arithmetic (w >= 0, q_k in their exact ranges).
    """
    (q5l, q5h), (q4l, q4h), (q3l, q3h) = coefficient_ranges(q)
    prods = np.stack([q[:, B_LO] * q[:, KD_LO], q[:, B_LO] * q[:, KD_HI],
                      q[:, B_HI] * q[:, KD_LO], q[:, B_HI] * q[:, KD_HI]])
    q1l, q1h = prods.min(axis=0), prods.max(axis=0)
    re_lo = 4 * q4l * wl**3 - 2 * wh
    re_hi = 4 * q4h * wh**3 - 2 * wl
    im_lo = 5 * q5l * wl**4 - 3 * q3h * wh**2 + q1l
    im_hi = 5 * q5h * wh**4 - 3 * q3l * wl**2 + q1h
    return np.maximum(np.abs(re_lo), np.abs(re_hi)), np.maximum(np.abs(im_lo), np.abs(im_hi))


def cutoff(q):
    """Per row, a frequency beyond which no member's ``p(jw)`` can vanish.

    Even part ``q4 w^4 - w^2 + q0``, odd part ``q5 w^4 - q3 w^2 + q1``: with ``m = 2``
    non-zero lower terms a part has no zero once
    ``|w| > (m |c_k|max / c_lead,min)^(1/(4 - k))`` for both of them (Fujiwara type);
    the smaller of the two part bounds is returned.
    """
    (q5l, _), (q4l, _), (_, q3h) = coefficient_ranges(q)
    q0h = np.abs(q[:, B_HI] * q[:, KP_LO:KP_HI + 1].T).max(axis=0)
    q1h = np.abs(q[:, B_HI] * q[:, KD_LO:KD_HI + 1].T).max(axis=0)
    w_even = np.maximum((2 / q4l) ** 0.5, (2 * q0h / q4l) ** 0.25)
    w_odd = np.maximum((2 * q3h / q5l) ** 0.5, (2 * q1h / q5l) ** 0.25)
    return np.minimum(w_even, w_odd)


def modulus_margin(wl, wh, q):
    """Normalised margin of ``|s^2 D(s)| > |b (Kp + Kd s)|`` on ``s = jw``, w in [wl, wh].

    ``|D(jw)| = |1 + j w tau1| |1 - u^2 + 2 j zeta u|``, ``u = w tau2``; over the box
    and the interval ``|1 + j w tau1| >= sqrt(1 + (wl tau1_lo)^2)`` and
    ``(1 - v)^2 + 4 zeta^2 v`` (v = u^2) is at least its minimum with
    ``zeta = zeta_lo`` over ``v in [(wl tau2_lo)^2, (wh tau2_hi)^2]`` (a convex
    quadratic, minimum at ``1 - 2 zeta_lo^2`` clipped). ``|p| >= wl^2 |D|_min -
    b_hi |Kp + j w Kd|_max > 0`` then excludes 0 on the whole interval (Rouche-type).
    """
    z = q[:, Z_LO]
    vl = (wl * q[:, T2_LO]) ** 2
    vh = (wh * q[:, T2_HI]) ** 2
    v = np.clip(1.0 - 2.0 * z * z, vl, vh)
    f = (1.0 - v) ** 2 + 4.0 * z * z * v
    a_lo = wl**2 * np.sqrt(1.0 + (wl * q[:, T1_LO]) ** 2) * np.sqrt(f)
    kp = np.abs(q[:, KP_LO:KP_HI + 1]).max(axis=1)
    kd = np.abs(q[:, KD_LO:KD_HI + 1]).max(axis=1)
    g_hi = q[:, B_HI] * np.sqrt(kp**2 + (wh * kd) ** 2)
    return (a_lo - g_hi) / (a_lo + g_hi)

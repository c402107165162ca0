"""More mutation-killing tests of the certified engine (see tests/test_engine_mutants.py).

Thresholds are located with the float kernel and checked in both directions against the
ball-arithmetic re-implementation (two independent codings of one bound must switch at
the same place), and the float kernel is anchored on brute-force minima and exact
derivatives of explicit members.
"""

from __future__ import annotations

import numpy as np
import pytest
from engine_cases import YBOX, brute_support_min, codes_certificate, yaw_p

import robustyaw.region.engine as E
import robustyaw.region.yaw_kernel as YK
from robustyaw.errors import RegionError
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily
from robustyaw.region.exact import exact_centre_and_degree
from robustyaw.region.yaw_oracle import YawOracle


def test_degree_check_uses_each_parameters_own_interval():
    """p = (k1 + b) s^2 + s + a, parameters (a, b): with b in [-1, 1] the leading
    coefficient vanishes at k1 = 0, b = 0 although a in [5, 6] is far from 0."""
    fam = ParametricFamily(["b", "1", "a"], ["1", "0", "0"], params={"a": (5.0, 6.0),
                                                                     "b": (-1.0, 1.0)})
    vlo, vhi = E.full_boxes(fam, np.array([[0.0, 0.5, 0.0, 0.0], [2.0, 3.0, 0.0, 0.0]]))
    assert E._degree_ok(fam, vlo, vhi).tolist() == [False, True]
    assert exact_centre_and_degree(fam, vlo, vhi).tolist() == [False, True]
    # p = (k1 - b) s^2 + s + a, a in [0.1, 0.5], b in [-1, 2]: for k1 in [1, 1.5] the lead
    # k1 - b reaches -1 (b's upper end 2 matters, not a's 0.5); the centre is stable
    fam = ParametricFamily(["-b", "1", "a"], ["1", "0", "0"], params={"a": (0.1, 0.5),
                                                                      "b": (-1.0, 2.0)})
    vlo, vhi = E.full_boxes(fam, np.array([[1.0, 1.5, 0.0, 0.0]]))
    assert E._centre_ok(fam, vlo, vhi)[0]
    assert not E._degree_ok(fam, vlo, vhi)[0]
    assert not exact_centre_and_degree(fam, vlo, vhi)[0]


def test_a_code_naming_a_missing_dimension_is_an_error():
    vlo, vhi = np.zeros((1, 2)), np.ones((1, 2))        # w, k1, k2: dimensions 0..2
    code = np.zeros((1, E.MAX_CODE), np.uint8)
    code[0, 0] = 2 * 3                                   # dimension 3 does not exist
    with pytest.raises(RegionError, match="dimension"):
        E.replay_boxes(vlo, vhi, np.ones(1), np.zeros(1, int), code, np.ones(1, np.uint8))


@pytest.mark.parametrize("codes", [
    ((0,), (0, 1), (1, 0)),             # overlap (0, 1) in (0,) plus a gap (1, 1): Kraft 1
    ((0,), (0, 1, 2), (1, 0, 2)),
    tuple((0,) * i + (1,) for i in range(56)),           # the deepest leaf 0^56 missing
])
def test_cover_check_rejects_gaps_that_keep_the_kraft_sum(codes):
    assert not E.cover_is_complete(codes_certificate(*codes))[0]


def test_cover_check_accepts_the_deepest_complete_tree():
    codes = tuple((0,) * i + (1,) for i in range(56)) + ((0,) * 56,)
    assert E.cover_is_complete(codes_certificate(*codes))[0]


# ------------------------------------------------------------------ yaw cut-off
T1, T2, Z, B = 0.01, 0.02, 0.3, 2.0
Q5, Q4, Q3 = T1 * T2 * T2, T2 * T2 + 2 * Z * T1 * T2, T1 + 2 * Z * T2


@pytest.mark.parametrize("kp, kd", [(1.5, 0.4), (1e4, 0.4), (1e6, 1e3), (1e6, 0.4),
                                    (-1e4, -0.4), (-1e6, -1e3)])
def test_yaw_cutoff_with_each_term_dominating(kp, kd):
    """Even part Q4 w^4 - w^2 + b Kp, odd part Q5 w^4 - Q3 w^2 + b Kd (m = 2 lower terms
    each): the four cases make each of the four root terms decide the cut-off."""
    fam = YawFamily((T1, T1), (T2, T2), (Z, Z), (B, B))
    w_even = max((2 / Q4) ** 0.5, (2 * B * abs(kp) / Q4) ** 0.25)
    w_odd = max((2 * Q3 / Q5) ** 0.5, (2 * B * abs(kd) / Q5) ** 0.25)
    W = min(w_even, w_odd)
    orc = YawOracle(fam)
    zlo = np.array([[0.0, kp, kd, T1, T2, Z, B]])
    assert orc.cutoff(zlo, zlo)[0] == pytest.approx(W, rel=1e-13)
    assert orc.rigorous_cutoff_ok(np.array([W * (1 + 1e-9)]), zlo, zlo)[0]
    assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), zlo, zlo)[0]


@pytest.mark.parametrize("cell", [[-1e4, 1.0, 0.2, 0.5], [1.0, 1e4, 0.2, 0.5],
                                  [0.1, 0.2, -1e3, 0.5], [0.1, 0.2, 0.5, 1e3],
                                  [-1e6, -1e5, 1e2, 1e3],
                                  [1e9, 1.1e9, -1e6, 0.5], [1e9, 1.1e9, -0.5, 1e6]])
def test_yaw_cutoff_over_boxes_with_large_gain_ends(cell):
    orc = YawOracle(YBOX)
    vlo, vhi = E.full_boxes(YBOX, np.array([cell], float))
    z0lo = np.concatenate([[[0.0]], vlo], 1)
    z0hi = np.concatenate([[[0.0]], vhi], 1)
    (t1l, t1h), (t2l, t2h), (zl, zh), (_, bh) = YBOX.box
    q5l, q4l = t1l * t2l**2, t2l**2 + 2 * zl * t1l * t2l
    q3h = t1h + 2 * zh * t2h
    kp, kd = max(abs(cell[0]), abs(cell[1])), max(abs(cell[2]), abs(cell[3]))
    W = min(max((2 / q4l) ** 0.5, (2 * bh * kp / q4l) ** 0.25),
            max((2 * q3h / q5l) ** 0.5, (2 * bh * kd / q5l) ** 0.25))
    assert orc.cutoff(z0lo, z0hi)[0] == pytest.approx(W, rel=1e-13)
    assert orc.rigorous_cutoff_ok(np.array([W * (1 + 1e-9)]), z0lo, z0hi)[0]
    assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), z0lo, z0hi)[0]


# ------------------------------------------------------------- yaw kernel, sharp
def test_yaw_lipschitz_is_the_derivative_on_a_point_box():
    """Fixed members, an interval of relative width 1e-9: the bounds equal |Re'(w)| and
    |Im'(w)| (central differences of eq. 18), row by row."""
    rng = np.random.default_rng(21)
    n = 40
    t1 = rng.uniform(0.002, 0.012, n)
    t2 = rng.uniform(0.01, 0.04, n)
    z = rng.uniform(0.05, 0.6, n)
    b = rng.uniform(1, 3, n)
    kp = rng.uniform(-2, 2, n)
    kd = rng.uniform(-1, 1, n)
    w = np.concatenate([rng.uniform(0.05, 2, n // 2), rng.uniform(2, 200, n - n // 2)])
    q = np.stack([kp, kp, kd, kd, t1, t1, t2, t2, z, z, b, b], axis=1)
    l_re, l_im = YK.lipschitz(w, w * (1 + 1e-12), q)
    h = 1e-6 * w
    dp = (yaw_p(w + h, kp, kd, t1, t2, z, b) - yaw_p(w - h, kp, kd, t1, t2, z, b)) / (2 * h)
    assert np.allclose(l_re, np.abs(dp.real), rtol=1e-5, atol=1e-7)
    assert np.allclose(l_im, np.abs(dp.imag), rtol=1e-5, atol=1e-7)


def test_yaw_actuator_minimum_with_interior_vertices_and_low_frequencies():
    """Brute force over tau2 (fine grid) and the ends of the other parameters, at low
    frequencies and in directions where the minimum over tau2 is interior."""
    cell = (0.3, 1.1, 0.1, 0.6)
    q = YK.make_boxes(np.array([cell]), *YBOX.box)
    t2 = np.linspace(*YBOX.box[1], 4001)
    worst = 0.0
    for w in (0.05, 0.3, 1.0, 3.0, 10.0, 30.0):
        for phase in np.linspace(0, 2 * np.pi, 24, endpoint=False):
            d = np.exp(1j * phase)
            fmin, _ = YK.support(np.array([d]), np.array([w]), q)
            best = brute_support_min(d, w, cell, t2)
            scale = w**2 + w**5 * 2e-5 + 3 * 1.1 + 3 * 0.6 * w
            assert fmin[0] <= best + 1e-12 * scale
            worst = max(worst, (best - fmin[0]) / scale)
    assert worst < 1e-6


def _box(w0, h, m, widths):
    zlo = np.concatenate([[w0 - h], m - widths])
    zhi = np.concatenate([[w0 + h], m + widths])
    return zlo[None], zhi[None]


def _threshold_h(orc, w0, m, widths, d, hmax):
    """Largest half-width h of the frequency interval (centre w0) with float lb > 0."""
    def lb(h):
        zlo, zhi = _box(w0, h, m, widths)
        return orc.bound(np.array([d]), orc.prepare(zlo, zhi), np.array([0]))[0][0]
    lo, hi = 0.0, hmax
    if lb(hi) > 0 or not lb(1e-12 * w0) > 0:
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if lb(mid) > 0 else (lo, mid)
    return lo


def test_rigorous_support_switches_where_the_float_bound_does():
    """For a fixed box centre and direction, the float bound f_min(w_c) - L h decreases in
    the half-width h; the ball version must prove the box just below the float threshold
    and refuse it just above (each term of the bound is exercised by some configuration:
    low and high frequency, each sign of d, wide and point actuator boxes)."""
    rng = np.random.default_rng(13)
    orc = YawOracle(YBOX)
    done = 0
    for i in range(40):
        w0 = [0.3, 2.0, 8.0, 30.0, 90.0][i % 5] * rng.uniform(0.7, 1.3)
        m = np.concatenate([[rng.uniform(-1, 2), rng.uniform(-0.5, 1)],
                            YBOX.lower + rng.uniform(0.2, 0.8, 4) * (YBOX.upper - YBOX.lower)])
        widths = rng.uniform(0, 0.05, 6) * np.abs(m) * (i % 3 > 0)
        x = yaw_p(w0, *m)
        d = x / abs(x) * np.exp(1j * rng.uniform(-1.2, 1.2))
        h = _threshold_h(orc, w0, m, widths, d, 0.9 * w0)
        if h is None:
            continue
        inner = _box(w0, h * (1 - 1e-6), m, widths)
        outer = _box(w0, h * (1 + 1e-6) + 1e-9 * w0, m, widths)
        assert orc.rigorous_bound(np.array([d]), *inner)[0], i
        assert not orc.rigorous_bound(np.array([d]), *outer)[0], i
        done += 1
    assert done > 20


def test_rigorous_support_with_an_actuator_coefficient_of_unknown_sign():
    """alpha = d_r w^4 + d_i tau1 w^5 is exactly 0 for d = (1/2 - j)/|.|, tau1 = 1/2,
    w = 1: the ball minimum then bounds alpha tau2^2 and beta zeta tau2 separately."""
    fam = YawFamily((0.5, 0.5), (0.01, 0.04), (0.05, 0.6), (1.0, 3.0))
    orc = YawOracle(fam)
    s = np.sqrt(1.25)
    d = np.array([complex(0.5 / s, -1 / s)])
    found = 0
    for kp in np.linspace(-2, 2, 41):
        zlo = np.array([[1.0, kp, 0.0, 0.5, 0.01, 0.05, 1.0]])
        zhi = np.array([[1.0, kp, 0.0, 0.5, 0.04, 0.6, 1.0]])
        lb, mag, _, _ = orc.bound(d, orc.prepare(zlo, zhi), np.array([0]))
        if abs(lb[0]) > 1e-9 * mag[0]:
            assert orc.rigorous_bound(d, zlo, zhi)[0] == (lb[0] > 0)
            found += 1
    assert found > 30


def test_rigorous_modulus_switches_where_the_float_margin_does():
    """The Rouche margin decreases in Kd; bisect its float zero and check the ball version
    on both sides, for intervals below, across and above the resonance."""
    rng = np.random.default_rng(17)
    orc = YawOracle(YBOX)
    done = 0
    for i in range(36):
        t1, t2, z, b = YBOX.lower + rng.uniform(0.1, 0.9, 4) * (YBOX.upper - YBOX.lower)
        wr = np.sqrt(max(1 - 2 * z * z, 0.05)) / t2
        wl = wr * [0.3, 0.9, 1.5][i % 3] * rng.uniform(0.9, 1.1)
        wh = wl * rng.uniform(1.01, 1.5)
        wid = rng.uniform(0, 0.1, 4) * np.array([t1, t2, z, b]) * (i % 2)
        par_lo, par_hi = np.array([t1, t2, z, b]) - wid, np.array([t1, t2, z, b]) + wid
        kp = rng.uniform(-3, 3)
        sign = 1.0 if i % 4 < 2 else -1.0      # Kd in [0, kd] or in [-kd, 0]

        def box(kd, kp=kp, wl=wl, wh=wh, par_lo=par_lo, par_hi=par_hi, sign=sign):
            return (np.concatenate([[wl, kp - 0.1, min(0.0, sign * kd)], par_lo])[None],
                    np.concatenate([[wh, kp + 0.1, max(0.0, sign * kd)], par_hi])[None])

        def marg(kd, box=box):
            zlo, zhi = box(kd)
            return orc.modulus(orc.prepare(zlo, zhi))[0]

        if not marg(0.0) > 0:
            continue
        lo, hi = 0.0, 1.0
        for _ in range(40):
            if not marg(hi) > 0:
                break
            hi *= 4
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if marg(mid) > 0 else (lo, mid)
        assert orc.rigorous_modulus(*box(lo * (1 - 1e-7)))[0], i
        assert not orc.rigorous_modulus(*box(hi * (1 + 1e-7)))[0], i
        done += 1
    assert done > 20


def test_yaw_magnitude_bounds_the_sum_of_term_magnitudes():
    """mag (the float guard's scale) is at least sum |terms| of p(jw) for every member of
    the box and every w of the interval, below and above w = 1, for gains of either sign."""
    rng = np.random.default_rng(23)
    orc = YawOracle(YBOX)
    for i in range(60):
        wl = [0.05, 0.5, 3.0, 40.0][i % 4] * rng.uniform(0.5, 1.5)
        wh = wl * rng.uniform(1.0, 2.0)
        g = rng.uniform(-3, 3, 2)
        gw = rng.uniform(0, 2, 2)
        zlo = np.concatenate([[wl, g[0] - gw[0], g[1] - gw[1]], YBOX.lower])[None]
        zhi = np.concatenate([[wh, g[0] + gw[0], g[1] + gw[1]], YBOX.upper])[None]
        mag = orc.prepare(zlo, zhi)["mag"][0]
        u = rng.random((200, 7))
        u[:16] = np.round(u[:16])
        w, kp, kd, t1, t2, z, b = (zlo[0] + u * (zhi[0] - zlo[0])).T
        q5, q4, q3 = t1 * t2 * t2, t2 * t2 + 2 * z * t1 * t2, t1 + 2 * z * t2
        terms = q5 * w**5 + q4 * w**4 + q3 * w**3 + w**2 + b * np.abs(kd) * w + b * np.abs(kp)
        assert mag >= terms.max() * (1 - 1e-12), i


def test_ball_bernstein_bound_switches_where_the_float_one_does():
    """A family with cross terms: a shift parameter t in [c, c] adds c to every Bernstein
    coefficient, so the ball check must pass at c = -lb + eps and fail at c = -lb - eps
    (lb the float Bernstein minimum), in every direction tried."""
    from robustyaw.region.oracles import BernsteinOracle

    fam = ParametricFamily(["-1", "1 + a*b - c", "a*b*c + c**2 - a + t"], ["0", "1", "a"],
                           ["0", "0", "b*c"],
                           params={"a": (0.5, 1.5), "b": (-1.0, 1.0), "c": (0.2, 0.7),
                                   "t": (0.0, 0.0)})
    orc = BernsteinOracle(fam)
    rng = np.random.default_rng(29)
    for i in range(12):
        lo = np.array([rng.uniform(0, 2), rng.uniform(-1, 0), rng.uniform(-1, 0),
                       rng.uniform(0.5, 1.0), rng.uniform(-1, 0), rng.uniform(0.2, 0.5), 0.0])
        hi = lo + np.array([rng.uniform(0.1, 1.5), 0.5, 0.4, 0.4, 0.8, 0.2, 0.0])
        d = np.array([np.exp(1j * rng.uniform(0, 2 * np.pi))])
        zlo, zhi = lo[None].copy(), hi[None].copy()
        lb, mag, _, _ = orc.bound(d, orc.prepare(zlo, zhi), np.array([0]))
        # Re(conj(d) p) gains d_r * t from the constant term: shift t so that the minimum
        # Bernstein coefficient becomes +-eps
        for eps, want in ((1e-7 * mag[0], True), (-1e-7 * mag[0], False)):
            t = (eps - lb[0]) / d.real[0]
            zlo[0, 6] = zhi[0, 6] = t
            assert orc.rigorous_bound(d, zlo, zhi)[0] == want, (i, eps)
        # and the cut-off: the float value passes in balls just above, fails just below
        zlo[0, 0] = zhi[0, 0] = 0.0
        W = orc.cutoff(zlo, zhi)[0]
        if np.isfinite(W) and W > 0:
            assert orc.rigorous_cutoff_ok(np.array([W * (1 + 1e-9)]), zlo, zhi)[0]
            assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), zlo, zhi)[0]


@pytest.mark.parametrize("w0, c", [(0.8, 0.03), (1.0, 0.04), (5.0, 0.3), (10.0, 0.5),
                                   (10.0, 0.25), (20.0, 1.0)])
def test_rigorous_support_with_an_interior_minimum_over_tau2(w0, c):
    """d = (1 + c j)/|.|: A = alpha tau2^2 + beta zeta tau2 + gamma is convex in tau2 with
    its vertex -beta zeta/(2 alpha) inside [0.01, 0.04] (zeta = 0.6, tau1 = 0.005); a large
    Kp makes the bound positive, and the ball version must switch where the float one does."""
    fam = YawFamily((0.004, 0.006), (0.01, 0.04), (0.5, 0.6), (1.0, 3.0))
    orc = YawOracle(fam)
    d = complex(1.0, c) / abs(complex(1.0, c))
    t1 = 0.005
    vertex = 0.6 * (d.imag - d.real * t1 * w0) / (w0 * (d.real + d.imag * t1 * w0))
    assert 0.01 < vertex < 0.04
    m = np.array([0.0, 0.05, 0.005, 0.025, 0.55, 2.0])
    widths = np.array([0.5, 0.05, 0.001, 0.015, 0.05, 1.0])
    zlo, zhi = _box(w0, 1e-12 * w0, m, widths)
    f0 = orc.bound(np.array([d]), orc.prepare(zlo, zhi), np.array([0]))[0][0]
    # the gain part grows by d_r * b_lo = d_r per unit of Kp: put the bound just above 0
    m[0] = (0.02 * abs(f0) - f0) / d.real + 0.5
    h = _threshold_h(orc, w0, m, widths, d, 0.9 * w0)
    assert h is not None
    inner = _box(w0, h * (1 - 1e-8), m, widths)
    outer = _box(w0, h * (1 + 1e-8) + 1e-12 * w0, m, widths)
    assert orc.rigorous_bound(np.array([d]), *inner)[0]
    assert not orc.rigorous_bound(np.array([d]), *outer)[0]


def test_yaw_actuator_minimum_interior_at_low_frequency():
    """w = 0.8, d = (1 + 0.03 j)/|.|: alpha = d_r w^4 + d_i tau1 w^5 is below 1 and the
    minimum over tau2 is interior (about 0.02); brute force on a fine grid agrees."""
    box = ((0.004, 0.006), (0.01, 0.04), (0.5, 0.6), (1.0, 3.0))
    cell = (0.3, 1.1, 0.1, 0.6)
    q = YK.make_boxes(np.array([cell]), *box)
    t2 = np.linspace(*box[1], 40001)
    for w, c in ((0.8, 0.03), (0.5, 0.02), (1.0, 0.04)):
        d = complex(1.0, c) / abs(complex(1.0, c))
        fmin, _ = YK.support(np.array([d]), np.array([w]), q)
        best = min((np.conj(d) * yaw_p(w, kp, kd, t1, t2, z, b)).real.min()
                   for t1 in box[0] for z in box[2] for b in box[3] for kp in cell[:2]
                   for kd in cell[2:])
        assert fmin[0] <= best + 1e-12
        assert best - fmin[0] < 1e-9


def test_cover_check_of_a_later_cell_sees_overlaps():
    """Cell 0 complete, cell 1 with an overlap and a gap (Kraft sum 1): only cell 0 passes."""
    codes = [(0, (0,)), (0, (1,)), (1, (0,)), (1, (0, 1)), (1, (1, 0))]
    code = np.zeros((len(codes), E.MAX_CODE), np.uint8)
    for i, (_, c) in enumerate(codes):
        code[i, :len(c)] = c
    cert = E.CellCertificates(np.zeros((2, 4)), np.ones(2), np.array([c for c, _ in codes]),
                              code, np.array([len(c) for _, c in codes], np.uint8),
                              np.ones(len(codes), complex), np.ones(len(codes)))
    assert E.cover_is_complete(cert).tolist() == [True, False]

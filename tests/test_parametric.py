"""Parametric families (robustyaw.family) and the generic engine on published families.

Reference families, each checked for soundness against random members (Routh and
eigenvalues of the companion matrix) and for tightness against an independent exact
answer or brute force:

1. Interval plant under PID with Ki fixed: ``s (s^3 + a2 s^2 + a1 s + a0) + Kd s^2 +
   Kp s + Ki``. For fixed gains it is an interval polynomial, so Kharitonov's theorem
   (Kharitonov 1978; Bhattacharyya, Chapellat and Keel, *Robust Control: The
   Parametric Approach*, 1995, ch. 5 and 13 on PID for interval plants) gives the
   exact robust region: the gains where the four Kharitonov polynomials are Hurwitz.
2. A multilinear family: two uncertain first-order lags under PI, ``tau_a tau_b s^3 +
   (tau_a + tau_b) s^2 + (1 + Kp) s + Ki``. Routh (third order: ``a2 a1 > a3 a0``)
   gives the exact region ``0 < Ki < (1 + Kp) min (1/tau_a + 1/tau_b)``.
3. The source paper's detailed steering machine in its closed loop (Table 1, eqs. 1-9):
   degree 6 in s, polynomial (not multilinear) in the piston time constant T4
   (``T4^2`` appears). Its nominal roots are the paper's published closed-loop roots
   (docs/model.md); the family over an interval of T4 and zeta4 must be certified.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import Verdict
from robustyaw.errors import ModelError, RegionError
from robustyaw.family.expr import parse
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily
from robustyaw.region.certified import RefinementBudget
from robustyaw.region.robust import robust_region, robust_stability


def _companion_stable(c):
    """Eigenvalues of the companion matrices (independent of Routh)."""
    c = np.atleast_2d(c)
    out = []
    for row in c:
        r = np.roots(row)
        out.append(bool(np.all(r.real < 0)))
    return np.array(out)


def _points_in_cells(rng, cells, n):
    idx = rng.integers(0, cells.shape[0], n)
    c = cells[idx]
    return (c[:, 0] + rng.random(n) * (c[:, 1] - c[:, 0]),
            c[:, 2] + rng.random(n) * (c[:, 3] - c[:, 2]))


# ---------------------------------------------------------------- input errors
@pytest.mark.parametrize("text, match", [
    ("tau1 + x", "unknown name 'x'"),
    ("tau1 @ 2", "token '@' is not allowed"),
    ("__import__('os')", "token \"'\" is not allowed"),
    ("__import__", "unknown name '__import__'"),
    ("tau1 ** tau1", "exponent must be a constant integer"),
    ("tau1 / tau1", "division is allowed only by a non-zero constant"),
    ("tau1 ** 2.5", "exponent must be an integer"),
    ("(tau1", "missing"),
    ("", "empty"),
])
def test_parser_rejects_with_the_offending_token(text, match):
    with pytest.raises(ModelError, match=match):
        parse(text, ("tau1",))


def test_family_input_errors_are_one_line_and_named():
    ok = {"q": (1.0, 2.0)}
    cases = [
        (lambda: ParametricFamily(["1", "y", "1"], params=ok), "unknown name 'y'"),
        (lambda: ParametricFamily(["1", "q", "1"], params={"q": (2.0, 1.0)}), "inverted"),
        (lambda: ParametricFamily(["1", "q", "1"], params={"q": (float("nan"), 1.0)}),
         "finite"),
        (lambda: ParametricFamily(["q - 1.5", "1", "1"], params=ok), "leading coefficient"),
        (lambda: ParametricFamily([lambda q: np.sin(q), "1"], params=ok), "not a polynomial"),
        (lambda: ParametricFamily(["1", "1"], [0, 1], params=ok, gains=("q",)),
         "also a parameter"),
        (lambda: ParametricFamily("1 + q", params=ok), "list of coefficients"),
    ]
    for make, match in cases:
        with pytest.raises(ModelError, match=match) as info:
            make()
        assert "\n" not in str(info.value)


def test_family_data_round_trip_and_callables():
    fam = ParametricFamily(["m**2*v**2 + 1", lambda m, v: 3 * m * v, "0.1"],
                           params={"m": (1.0, 2.0), "v": (0.5, 1.5)}, name="demo")
    again = ParametricFamily.from_dict(fam.to_dict())
    pts = np.array([[1.2, 0.7], [2.0, 1.5]])
    assert np.array_equal(fam.coefficients(pts), again.coefficients(pts))
    assert fam.degrees == (2, 2) and not fam.is_multilinear
    assert fam.coefficients(pts)[0].tolist() == pytest.approx([1.2**2 * 0.49 + 1, 3 * 0.84,
                                                               0.1])
    with pytest.raises(ModelError, match="unknown family key"):
        ParametricFamily.from_dict({"p0": ["1"], "eval": "x"})


def test_yaw_family_matches_frozen_family_coefficients():
    """The yaw family (eq. 18) and the frozen-time arrays give the same members."""
    rng = np.random.default_rng(3)
    fam = YawFamily((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), (1.0, 2.8))
    q = fam.lower + rng.random((50, 4)) * (fam.upper - fam.lower)
    g = rng.uniform(0, 10, (50, 2))
    p0, p1, p2 = characteristic_coefficients(q[:, 0], q[:, 1], q[:, 2], -q[:, 3])
    want = p0 + g[:, :1] * p1 + g[:, 1:] * p2
    assert np.allclose(fam.coefficients(q, g), want, rtol=1e-13, atol=1e-300)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_bernstein_bounds_enclose_random_polynomials(seed):
    """Range enclosure: the family's coefficient bounds contain every sampled value."""
    rng = np.random.default_rng(seed)
    c = rng.integers(-3, 4, 6)
    text = (f"{c[0]}*a**2*b + {c[1]}*a*b**2 + {c[2]}*a**3 + {c[3]}*b + {c[4]} + "
            f"{c[5]}*a*b")
    lo = rng.uniform(-2, 1, 2)
    hi = lo + rng.uniform(0, 2, 2)
    fam = ParametricFamily(["1", text, "1"], params={"a": (lo[0], hi[0]), "b": (lo[1], hi[1])})
    blo, bhi = fam.coefficient_bounds(lo[None], hi[None], np.zeros((1, 2)), np.zeros((1, 2)))
    pts = lo + rng.random((2000, 2)) * (hi - lo)
    vals = fam.coefficients(pts)[:, 1]
    tol = 1e-12 * (1 + np.abs(vals).max())
    assert vals.min() >= blo[0, 1] - tol and vals.max() <= bhi[0, 1] + tol


# --------------------------------------------------------- 1. interval plant, PID
INTERVALS = {"a2": (5.0, 6.0), "a1": (8.0, 10.0), "a0": (3.0, 4.0)}
KI = 2.0


def _interval_pid_family():
    return ParametricFamily(["1", "a2", "a1", "a0", f"{KI}"], [0, 0, 0, 1, 0], [0, 0, 1, 0, 0],
                            params=INTERVALS, gains=("Kp", "Kd"), name="interval plant, PID")


def _kharitonov_stable(kp, kd):
    """Exact robust stability (Kharitonov): p = s^4 + a2 s^3 + (a1 + Kd) s^2 + (a0 + Kp) s + Ki."""
    (l3, h3), (l2, h2), (l1, h1) = INTERVALS["a2"], INTERVALS["a1"], INTERVALS["a0"]
    kp, kd = np.asarray(kp, float), np.asarray(kd, float)
    c2l, c2h, c1l, c1h = l2 + kd, h2 + kd, l1 + kp, h1 + kp
    one, ki = np.ones_like(kp), np.full_like(kp, KI)
    # ascending-power patterns of the four Kharitonov polynomials (c0 c1 c2 c3 c4)
    pats = [(ki, c1l, c2h, np.full_like(kp, h3), one), (ki, c1h, c2h, np.full_like(kp, l3), one),
            (ki, c1l, c2l, np.full_like(kp, h3), one), (ki, c1h, c2l, np.full_like(kp, l3), one)]
    ok = np.ones(kp.shape, dtype=bool)
    for p in pats:
        ok &= hurwitz_stable(np.stack(p[::-1], axis=-1))
    return ok


@pytest.fixture(scope="module")
def interval_region():
    return robust_region(_interval_pid_family(), ((0.0, 60.0), (0.0, 40.0)),
                         budget=RefinementBudget(target=0.02))


def test_interval_pid_region_is_sound_and_tight_against_kharitonov(interval_region):
    reg = interval_region
    cert = reg.certified
    assert cert.verify_all().all()
    rng = np.random.default_rng(1)
    kp, kd = _points_in_cells(rng, cert.cells, 3000)
    assert _kharitonov_stable(kp, kd).all()
    # the exact (Kharitonov) region's area on a fine grid
    gp, gd = np.meshgrid(np.linspace(0, 60, 601), np.linspace(0, 40, 401))
    exact = _kharitonov_stable(gp, gd).mean() * 60 * 40
    assert cert.area <= exact * 1.01
    assert cert.area >= 0.95 * exact
    # members: Routh and companion eigenvalues agree at random certified gains
    fam = reg.family
    q = fam.lower + rng.random((300, 3)) * (fam.upper - fam.lower)
    c = fam.coefficients(q, np.stack([kp[:300], kd[:300]], 1))
    assert hurwitz_stable(c).all() and _companion_stable(c).all()


# --------------------------------------------------------- 2. multilinear, PI
def test_multilinear_two_lags_pi_matches_the_routh_region():
    fam = ParametricFamily(["ta*tb", "ta + tb", "1", "0"], [0, 0, 1, 0], [0, 0, 0, 1],
                           params={"ta": (0.5, 1.0), "tb": (0.2, 0.4)}, gains=("Kp", "Ki"))
    assert fam.is_multilinear
    reg = robust_region(fam, ((0.0, 10.0), (0.0, 40.0)),
                        budget=RefinementBudget(target=0.02))
    # exact: 0 < Ki < (1 + Kp)(1/ta + 1/tb) minimised over the box: (1 + Kp)(1 + 2.5)
    exact_area = 0.5 * (3.5 + 11 * 3.5) * 10.0
    cert = reg.certified
    assert cert.verify_all().all()
    n = cert.cells.shape[0]
    assert all(cert.verify(i, rigorous=True) for i in range(0, n, max(1, n // 8)))
    assert cert.area <= exact_area * (1 + 1e-9)
    assert cert.area >= 0.95 * exact_area
    c = cert.cells
    assert np.all(c[:, 3] <= (1 + c[:, 1]) * 3.5 * (1 + 1e-12))
    assert abs(reg.sampled_area - exact_area) < 0.01 * exact_area


# ----------------------------------------------- 3. detailed steering machine loop
def _detailed_sm_family(t4=(0.009, 0.011), z4=(0.08, 0.12)):
    """(T1 s + 1)(T2^2 s^2 + T2' s + 1)(T3 s + 1)(T4^2 s^2 + 2 z4 T4 s + 1) + L, L = -1e-3."""
    t1, t2sq, t2p, t3 = 0.01, 4.5e-3 / 12500, 3.5 / 12500, 0.01
    a = np.poly1d([t1, 1]) * np.poly1d([t2sq, t2p, 1]) * np.poly1d([t3, 1])
    a = [float(x) for x in a.coeffs]                     # degree 4, numbers
    # multiply by (T4^2 s^2 + 2 z4 T4 s + 1) symbolically: coefficient lists as strings
    c = [""] * 7
    for i, ai in enumerate(a):           # a_i s^(4-i)
        for j, term in enumerate(["T4**2", "2*z4*T4", "1"]):  # s^(2-j)
            k = i + j
            c[k] += f" + {ai!r}*{term}"
    c = [x.lstrip(" +") for x in c]
    c[-1] += " - 0.001"
    return ParametricFamily(c, params={"T4": t4, "z4": z4}, name="detailed SM, closed loop")


def test_detailed_steering_machine_loop_published_roots_and_certificate():
    """Paper (Table 1, closed loop): roots -388.889 +- 1621i, -102.387, -97.615,
    -9.999 +- 99.527i; the reduced normalised loop term L = -1e-3 reproduces them to
    ~0.03 % (docs/model.md). Degree 6 in s, T4 enters squared."""
    fam = _detailed_sm_family()
    assert fam.degree == 6 and fam.degrees[0] == 2 and not fam.is_multilinear
    nominal = fam.coefficients([[0.01, 0.1]])[0]
    r = np.sort_complex(np.roots(nominal))
    published = np.sort_complex(np.array([-388.889 + 1621j, -388.889 - 1621j, -102.387,
                                          -97.615, -9.999 + 99.527j, -9.999 - 99.527j]))
    assert np.allclose(r, published, rtol=2e-3)
    res = robust_stability(fam)
    assert res.verdict is Verdict.CERTIFIED_STABLE, res.summary()
    rng = np.random.default_rng(4)
    q = fam.lower + rng.random((500, 2)) * (fam.upper - fam.lower)
    c = fam.coefficients(q)
    assert hurwitz_stable(c).all() and _companion_stable(c).all()


def test_robust_stability_finds_an_unstable_member_with_a_witness():
    """Third order with a1 = q^2: a2 a1 > a0 fails for small q (Routh)."""
    fam = ParametricFamily(["1", "1", "q**2", "1"], params={"q": (0.5, 2.0)})
    res = robust_stability(fam)
    assert res.verdict is Verdict.UNSTABLE_MEMBER
    q = res.witness["q"]
    assert not hurwitz_stable(np.array([[1.0, 1.0, q * q, 1.0]]))[0]
    fam2 = fam.with_box({"q": (1.1, 2.0)})
    assert robust_stability(fam2).verdict is Verdict.CERTIFIED_STABLE


def test_interval_polynomial_verdicts_agree_with_kharitonov():
    """Random interval quartics: the engine never certifies a family Kharitonov rejects,
    and certifies every one Kharitonov accepts with a margin."""
    rng = np.random.default_rng(8)
    agree = 0
    for _ in range(12):
        c = rng.uniform(1, 6, 4)
        w = rng.uniform(0, 0.4, 4) * c
        params = {f"c{i}": (float(c[i] - w[i]), float(c[i] + w[i])) for i in range(4)}
        fam = ParametricFamily(["1", "c0", "c1", "c2", "c3"], params=params)
        lo, hi = fam.lower, fam.upper
        pats = [(lo[3], lo[2], hi[1], hi[0]), (hi[3], lo[2], lo[1], hi[0]),
                (lo[3], hi[2], hi[1], lo[0]), (hi[3], hi[2], lo[1], lo[0])]
        k_ok = all(hurwitz_stable(np.array([[1.0, p[3], p[2], p[1], p[0]]]))[0] for p in pats)
        res = robust_stability(fam, n_random=200)
        if res.verdict is Verdict.CERTIFIED_STABLE:
            assert k_ok
        if not k_ok:
            assert res.verdict is not Verdict.CERTIFIED_STABLE
        agree += (res.verdict is Verdict.CERTIFIED_STABLE) == k_ok
    assert agree >= 11


def test_robust_region_input_errors():
    fam = _interval_pid_family()
    with pytest.raises(RegionError, match="inverted"):
        robust_region(fam, ((10.0, 0.0), (0.0, 1.0)))
    with pytest.raises(RegionError, match="two gain terms"):
        robust_region(ParametricFamily(["1", "q", "1"], params={"q": (1, 2)}),
                      ((0, 1), (0, 1)))
    with pytest.raises(ModelError, match="`gains`"):
        robust_stability(fam)


def test_generic_oracle_certifies_most_of_what_the_exact_oracle_does():
    """The yaw family through the generic Bernstein oracle certifies >= 90 % of the area
    the exact yaw oracle certifies (a narrower burn window and box keep this fast)."""
    from robustyaw.model.scenario import Scenario
    from robustyaw.region.gain_region import RegionResolution, robust_gain_region

    sc = Scenario(tau1=(0.002, 0.006), tau2=(0.015, 0.025), zeta=(0.2, 0.4), t=(0.5, 0.6),
                  kp_range=(0.0, 60.0), kd_range=(0.0, 3.0))
    res = dict(n_actuator=3, n_times=3, target=0.04, grid=(8, 8))
    exact = robust_gain_region(sc, resolution=RegionResolution(**res))
    generic = robust_gain_region(sc, resolution=RegionResolution(oracle="bernstein", **res))
    assert generic.certified.area >= 0.90 * exact.certified.area
    assert generic.certified.verify_all().all()
    assert exact.certified.oracle.name != generic.certified.oracle.name


def test_cells_are_sound_for_members_of_sub_boxes():
    """Random sub-box corners of the interval family at certified gains are stable
    (vertices of the true box, not only random interior points)."""
    fam = _interval_pid_family()
    reg = robust_region(fam, ((0.0, 60.0), (0.0, 40.0)),
                        budget=RefinementBudget(target=0.1))
    rng = np.random.default_rng(12)
    kp, kd = _points_in_cells(rng, reg.certified.cells, 500)
    verts = np.array(list(itertools.product(*fam.box)))
    for v in verts:
        c = fam.coefficients(np.broadcast_to(v, (500, 3)), np.stack([kp, kd], 1))
        assert hurwitz_stable(c).all()


def test_family_from_toml(tmp_path):
    f = tmp_path / "fam.toml"
    f.write_text('[family]\nname = "interval plant, PID"\ngains = ["Kp", "Kd"]\n'
                 'p0 = ["1", "a2", "a1", "a0", "2"]\np1 = [0, 0, 0, 1, 0]\np2 = [0, 0, 1, 0, 0]\n'
                 '[family.params]\na2 = [5.0, 6.0]\na1 = [8.0, 10.0]\na0 = [3.0, 4.0]\n')
    fam = ParametricFamily.from_toml(f)
    assert fam.gain_names == ("Kp", "Kd") and fam.names == ("a2", "a1", "a0")
    assert np.array_equal(fam.coefficients(fam.lower[None], [[1.0, 2.0]]),
                          _interval_pid_family().coefficients(fam.lower[None], [[1.0, 2.0]]))
    bad = tmp_path / "bad.toml"
    bad.write_text('[family]\np0 = ["1", "exec(1)"]\n')
    with pytest.raises(ModelError, match="unknown name 'exec'"):
        ParametricFamily.from_toml(bad)
    with pytest.raises(ModelError, match="cannot read"):
        ParametricFamily.from_toml(tmp_path / "missing.toml")


@pytest.mark.parametrize("name", ["crane_2d1", "crane_4d", "citybus_map", "garloff1999ex1",
                                  "zettler1998ex4"])
def test_suite_families_round_trip_through_to_dict(name):
    """Every family of the published suite is read back from its own plain data,
    including those with no parameter in a coefficient (a constant product once
    failed with a bare ValueError)."""
    from robustyaw.region.suite import load_problem
    fam = load_problem(name).family
    back = ParametricFamily.from_dict(fam.to_dict())
    assert back.to_dict() == fam.to_dict()
    assert back.names == fam.names


def test_yaw_family_round_trips_and_refuses_other_coefficients():
    from robustyaw import YawFamily
    from robustyaw.errors import ModelError
    fam = YawFamily((0.002, 0.1), (0.01, 0.04), (0.2, 0.7), (1.0, 2.0), name="user box")
    back = YawFamily.from_dict(fam.to_dict())
    assert isinstance(back, YawFamily)
    assert back.box == fam.box and back.name == "user box"
    other = fam.to_dict() | {"p2": ["0", "0", "0", "0", "2*b", "0"]}
    with pytest.raises(ModelError, match="not the yaw loop's"):
        YawFamily.from_dict(other)
    with pytest.raises(ModelError, match="parameters tau1"):
        YawFamily.from_dict({"p0": ["1", "a"], "params": {"a": [1.0, 2.0]}})

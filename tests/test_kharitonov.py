"""Tests of robustyaw.analyses.kharitonov (Kharitonov 1978).

Sources:
- Barmish, *New Tools for Robustness of Linear Systems* (1994), ch. 5: the sixth-order
  interval polynomial [0.45,0.55] + [1.95,2.05] s + [2.95,3.05] s^2 + [5.95,6.05] s^3
  + [3.95,4.05] s^4 + [3.95,4.05] s^5 + s^6, as reproduced in the Polynomial Toolbox 2.5
  demo ``poldemorobpar`` (examples 2-3: Kharitonov polynomials, then zero exclusion with
  Kharitonov rectangles). We check it with an independent method (value-set zero
  exclusion) and by sampling.
- Routh (1877) / Hurwitz (1895) for cubics: a3 s^3 + a2 s^2 + a1 s + a0 (a_k > 0) is
  Hurwitz iff a2 a1 > a3 a0. Hence an interval cubic with positive bounds is robustly
  stable iff lo2 lo1 > up3 up0 (the single polynomial of Anderson, Jury & Mansour 1987
  for n = 3), an analytic verdict to compare against.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.kharitonov import (
    kharitonov,
    kharitonov_batch,
    kharitonov_polynomials,
)
from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import Verdict
from robustyaw.analyses.valueset import MultilinearFamily, zero_exclusion_test
from robustyaw.errors import PolynomialError

# Barmish (1994) sixth-order interval polynomial, highest power first.
BARMISH6_LO = np.array([1.0, 3.95, 3.95, 5.95, 2.95, 1.95, 0.45])
BARMISH6_UP = np.array([1.0, 4.05, 4.05, 6.05, 3.05, 2.05, 0.55])


def _random_members(lo, up, n, seed):
    rng = np.random.default_rng(seed)
    return lo + rng.random((n, lo.size)) * (up - lo)


def test_barmish_sixth_order_interval_polynomial_is_certified():
    res = kharitonov(BARMISH6_LO, BARMISH6_UP)
    assert res.verdict is Verdict.CERTIFIED_STABLE
    assert res.robustly_stable and res.assumptions_held
    assert res.theorem == "Kharitonov (1978)"
    # cross-check 1: independent theorem (zero exclusion + mapping theorem) agrees
    fam, box = MultilinearFamily.interval_polynomial(BARMISH6_LO, BARMISH6_UP)
    assert zero_exclusion_test(fam, box).verdict is Verdict.CERTIFIED_STABLE
    # cross-check 2: certified => 2000 random members (seeded) are Hurwitz
    assert hurwitz_stable(_random_members(BARMISH6_LO, BARMISH6_UP, 2000, seed=1)).all()
    # the worst Kharitonov polynomial is close to the axis (the margin is small)
    assert -0.1 < res.worst_roots.real.max() < 0


def test_kharitonov_polynomials_follow_the_period_four_pattern():
    # ascending powers: K1 = (lo, lo, up, up), K2 = (up, up, lo, lo),
    # K3 = (up, lo, lo, up), K4 = (lo, up, up, lo), repeating (Kharitonov 1978).
    K = kharitonov_polynomials(BARMISH6_LO, BARMISH6_UP)[:, ::-1]  # ascending
    lo, up = BARMISH6_LO[::-1], BARMISH6_UP[::-1]
    pattern = {0: "lluu", 1: "uull", 2: "ullu", 3: "luul"}
    for i, pat in pattern.items():
        for k in range(7):
            want = up[k] if pat[k % 4] == "u" else lo[k]
            assert K[i, k] == want


def test_unstable_cubic_interval_gives_a_member_witness():
    # s^3 + [1,2] s^2 + [1,2] s + [1,3]: lo2 lo1 = 1 < up3 up0 = 3, so not robustly
    # stable (Routh cubic condition); the witness s^3 + s^2 + s + 3 is a member.
    lo, up = [1, 1, 1, 1], [1, 2, 2, 3]
    res = kharitonov(lo, up)
    assert res.verdict is Verdict.UNSTABLE_MEMBER and not res.robustly_stable
    w = res.witness
    coeffs = np.array([w["a3"], w["a2"], w["a1"], w["a0"]])
    np.testing.assert_array_equal(coeffs, [1, 1, 1, 3])
    assert np.all(coeffs >= lo) and np.all(coeffs <= up)
    assert np.roots(coeffs).real.max() > 0


@settings(max_examples=150, deadline=None)
@given(
    lo=st.lists(st.floats(0.1, 5.0), min_size=4, max_size=4),
    width=st.lists(st.floats(0.0, 2.0), min_size=4, max_size=4),
)
def test_cubic_verdict_matches_routh_condition(lo, width):
    lo = np.array(lo)
    up = lo + np.array(width)
    a3, a2, a1, a0 = 0, 1, 2, 3
    margin = lo[a2] * lo[a1] - up[a3] * up[a0]
    if abs(margin) < 1e-9 * (1 + abs(up[a3] * up[a0])):
        return  # on the boundary: no robust verdict to compare
    res = kharitonov(lo, up)
    assert res.robustly_stable == (margin > 0)
    assert bool(kharitonov_batch(lo, up)) == (margin > 0)


def test_degree_invariance_failure_is_not_certified():
    # leading interval [0, 1] touches 0: the member with a2 = 0 drops degree
    res = kharitonov([0, 1, 1], [1, 2, 2])
    assert res.verdict is Verdict.NOT_CERTIFIED
    assert res.assumptions["degree invariance"] is False
    assert "degree invariance failed" in res.details["reason"]
    # leading interval [-1, 1] contains 0 in its interior: a member with a2 < 0 is unstable
    res = kharitonov([-1, 1, 1], [1, 2, 2])
    assert not res.robustly_stable
    assert res.assumptions["degree invariance"] is False
    assert res.verdict is Verdict.UNSTABLE_MEMBER and res.witness["a2"] == -1


def test_negative_leading_coefficients_are_handled_like_their_negation():
    # -p is Hurwitz iff p is: the family -[interval] has the same verdict
    res_pos = kharitonov(BARMISH6_LO, BARMISH6_UP)
    res_neg = kharitonov(-BARMISH6_UP, -BARMISH6_LO)
    assert res_pos.verdict is res_neg.verdict is Verdict.CERTIFIED_STABLE


def test_validation_names_the_argument_and_index():
    with pytest.raises(PolynomialError, match=r"`lower` exceeds `upper` at index 2"):
        kharitonov([1, 2, 3, 1], [1, 3, 2, 2])
    with pytest.raises(PolynomialError, match="`upper`"):
        kharitonov([1, 2, 3], [1, np.nan, 4])
    with pytest.raises(PolynomialError, match="same shape"):
        kharitonov([1, 2, 3], [1, 2, 3, 4])


def test_batch_agrees_with_scalar_version():
    rng = np.random.default_rng(7)
    centre = np.array([np.poly(-rng.uniform(0.3, 3.0, 5)) for _ in range(200)])
    lo = centre * (1 - rng.uniform(0.0, 0.6, (200, 6)))
    up = centre * (1 + rng.uniform(0.0, 0.6, (200, 6)))
    batch = kharitonov_batch(lo, up)
    scalar = np.array([kharitonov(a, b).robustly_stable for a, b in zip(lo, up, strict=True)])
    np.testing.assert_array_equal(batch, scalar)
    assert batch.any() and not batch.all()  # both verdicts occur in this sample


def test_certified_random_intervals_have_stable_random_members():
    # Kharitonov CERTIFIED => every member Hurwitz; check 2000 seeded members per family
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        centre = np.poly(-rng.uniform(0.5, 3.0, 5))  # Hurwitz quintic, real roots
        lo = centre * (1 - rng.uniform(0, 0.05, 6))
        up = centre * (1 + rng.uniform(0, 0.05, 6))
        if kharitonov(lo, up).robustly_stable:
            assert hurwitz_stable(_random_members(lo, up, 2000, seed=checked)).all()
            checked += 1
    assert checked >= 10


def test_to_dict_is_json_ready():
    import json

    d = kharitonov(BARMISH6_LO, BARMISH6_UP).to_dict()
    text = json.dumps(d)
    assert '"verdict": "certified stable"' in text


# --- tests added from mutation testing (tools/mutation.sh analyses, docs/mutation.md) ---

from robustyaw.analyses.kharitonov import THEOREM  # noqa: E402


def _own_kharitonov(lo, hi):
    """K1..K4 built here from the textbook pattern on ascending powers a0, a1, a2, a3, ...:
    K1 = (lo, lo, hi, hi), K2 = (hi, hi, lo, lo), K3 = (hi, lo, lo, hi), K4 = (lo, hi, hi, lo)
    (Barmish 1994, ch. 5), returned highest power first."""
    lo, hi = np.asarray(lo, float)[::-1], np.asarray(hi, float)[::-1]
    pats = [(0, 0, 1, 1), (1, 1, 0, 0), (1, 0, 0, 1), (0, 1, 1, 0)]
    return [np.array([hi[k] if p[k % 4] else lo[k] for k in range(lo.size)])[::-1] for p in pats]


@pytest.mark.parametrize("lead", [(-1.0, 0.0), (0.0, 1.0)])
def test_leading_interval_reaching_zero_is_not_certified(lead):
    """Leading interval [-1, 0] or [0, 1]: the degree can drop; the members of full degree
    are -(s + 1)^3 or (s + 1)^3 perturbations (Hurwitz), yet no certificate."""
    sign = -1.0 if lead[0] < 0 else 1.0
    lo = [lead[0], sign * 3, sign * 3, sign * 1] if sign > 0 else [-1, -3, -3, -1]
    up = [lead[1], sign * 3, sign * 3, sign * 1] if sign > 0 else [0, -3, -3, -1]
    res = kharitonov(lo, up)
    assert res.verdict is Verdict.NOT_CERTIFIED
    assert res.assumptions == {"bounds finite": True, "lower <= upper": True,
                               "degree invariance": False}
    assert res.details["reason"] == (f"degree invariance failed: the leading interval "
                                     f"[{lead[0]!r}, {lead[1]!r}] contains 0")
    assert not kharitonov_batch([lo], [up])[0]
    # worst member: a Kharitonov polynomial of full degree (leading coefficient non-zero)
    assert res.worst_member[f"a{3}"] != 0.0


def test_result_contract_unstable_and_certified():
    # s^3 + s^2 + [1, 2] s + [1, 3]: K polynomials built independently; the unstable ones
    # are those with a2 a1 < a0 (Routh), the witness is the one of largest abscissa.
    lo, up = [1, 1, 1, 1], [1, 1, 2, 3]
    K = _own_kharitonov(lo, up)
    absc = [np.roots(k).real.max() for k in K]
    i = int(np.argmax(absc))
    res = kharitonov(lo, up)
    assert res.theorem == THEOREM and res.verdict is Verdict.UNSTABLE_MEMBER
    assert K[i][2] * K[i][1] < K[i][3]
    assert res.witness == {"K": float(i + 1), "a3": K[i][0], "a2": K[i][1], "a1": K[i][2],
                           "a0": K[i][3]}
    assert res.details["reason"] == f"Kharitonov polynomial K{i + 1} is not Hurwitz"
    assert res.worst_member == res.witness
    assert np.allclose(np.sort_complex(res.worst_roots), np.sort_complex(np.roots(K[i])))
    d = res.details
    np.testing.assert_array_equal(d["kharitonov_polynomials"], np.array(K))
    assert d["stable"].tolist() == [k[2] * k[1] > k[3] for k in K]
    assert d["spectral_abscissae"] == pytest.approx(absc)
    assert d["degree"] == 3
    assert res.assumptions == {"bounds finite": True, "lower <= upper": True,
                               "degree invariance": True}
    # certified: s^3 + [2, 3] s^2 + [3, 4] s + [1, 2] (2 * 3 > 2)
    res = kharitonov([1, 2, 3, 1], [1, 3, 4, 2])
    assert res.verdict is Verdict.CERTIFIED_STABLE and res.witness is None
    assert res.details["reason"] == "K1..K4 are Hurwitz and the degree is invariant"
    K = _own_kharitonov([1, 2, 3, 1], [1, 3, 4, 2])
    i = int(np.argmax([np.roots(k).real.max() for k in K]))
    assert res.worst_member == {"K": float(i + 1), "a3": K[i][0], "a2": K[i][1],
                                "a1": K[i][2], "a0": K[i][3]}


def test_constant_and_batched_input():
    """A positive constant has no roots (abscissa -inf) and is trivially Hurwitz; a 2-D
    input to the scalar test is refused (the batch version exists for that)."""
    res = kharitonov([2.0], [3.0])
    assert res.verdict is Verdict.CERTIFIED_STABLE
    assert np.all(np.isneginf(res.details["spectral_abscissae"]))
    assert res.details["degree"] == 0 and res.worst_roots.size == 0
    with pytest.raises(PolynomialError):
        kharitonov([[1, 2, 3, 1]], [[1, 3, 4, 2]])

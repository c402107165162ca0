"""Tests of robustyaw.model.scenario: paper defaults, TOML round trip, validation naming keys.

Reference numbers: MODEL.md section 1 (the SM box), section 2 / ANCHORS.md
(a_psidelta in [-2.791, -1.003] over t in [0.3, 0.7] s; a_psidelta(0.3) = -1.048,
published in the paper's section 5).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.errors import ScenarioError
from robustyaw.model.scenario import Scenario


def test_paper_defaults_match_model_md():
    sc = Scenario.paper()
    assert sc.tau1 == (0.001, 0.01)
    assert sc.tau2 == (0.01, 0.03)
    assert sc.zeta == (0.1, 0.4)
    assert sc.t == (0.3, 0.7)
    assert sc.kp_range == (0.0, 70.0)
    assert sc.kd_range == (0.0, 3.0)
    # ANCHORS.md: a_psidelta in [-2.791, -1.003] over the burn window.
    lo, hi = sc.a_range
    assert lo == pytest.approx(-2.791, abs=5e-4)
    assert hi == pytest.approx(-1.003, abs=5e-4)
    assert sc.b_range == (-hi, -lo)


def test_a_range_brackets_dense_sampling_and_rate_bound():
    """Cross-check the exact range and rate bound against a dense sample of eq. (15)."""
    sc = Scenario.paper()
    tt = np.linspace(0.3, 0.7, 20001)
    a = sc.vehicle.a_psidelta(tt)
    lo, hi = sc.a_range
    assert lo <= a.min() + 1e-12 and a.max() - 1e-12 <= hi
    assert a.min() - lo < 1e-6 and hi - a.max() < 1e-6
    rate = np.abs(np.gradient(a, tt))
    assert rate.max() <= sc.a_rate_bound * (1 + 1e-6)
    assert rate.max() >= 0.99 * sc.a_rate_bound


def test_single_instant_window_and_fixed_actuator():
    # a_psidelta(0.3) = -1.048 is published (paper section 5).
    sc = Scenario(tau1=(0.001, 0.001), tau2=(0.02, 0.02), zeta=(0.4, 0.4), t=(0.3, 0.3))
    lo, hi = sc.a_range
    assert lo == pytest.approx(-1.048, abs=5e-4)
    # outer bounds around the exact decimal value of eq. 15 at t = 0.3 (a few ulps wide)
    exact = Fraction("-1.0479522")
    assert Fraction(lo) <= exact <= Fraction(hi) and 0 <= hi - lo < 1e-12


def test_relative_error_widens_range():
    sc = Scenario(tau1=(0.001, 0.01), tau2=(0.01, 0.03), zeta=(0.1, 0.4), t=(0.3, 0.7),
                  a_rel_error=0.1)
    base = Scenario.paper().a_range
    assert sc.a_range == pytest.approx((base[0] * 1.1, base[1] * 0.9))


def test_toml_round_trip(tmp_path):
    sc = Scenario(tau1=(0.002, 0.008), tau2=(0.01, 0.02), zeta=(0.2, 0.3), t=(0.35, 0.6),
                  kp_range=(0.5, 40.0), kd_range=(0.01, 2.0), a_rel_error=0.05, name="trip")
    path = tmp_path / "sc.toml"
    sc.to_toml(path)
    back = Scenario.from_toml(path)
    assert back == sc
    assert back.digest() == sc.digest()


def test_digest_changes_with_content():
    a = Scenario.paper()
    b = Scenario(tau1=(0.001, 0.01), tau2=(0.01, 0.03), zeta=(0.1, 0.41), t=(0.3, 0.7),
                 name=a.name)
    assert a.digest() != b.digest()


def _paper_dict():
    return Scenario.paper().to_dict()


@pytest.mark.parametrize(
    "key, value, fragment",
    [
        ("tau1", [0.01, 0.001], "`tau1` is inverted"),
        ("tau2", [0.0, 0.03], "`tau2` must be positive"),
        ("zeta", [-0.1, 0.4], "`zeta` must be positive"),
        ("zeta", [0.1, math.nan], "`zeta[1]`"),
        ("tau1", ["0.001", 0.01], "`tau1[0]` must be a number"),
        ("tau1", "0.001", "`tau1` must be an interval"),
        ("tau2", [0.01, 0.02, 0.03], "`tau2` must have exactly two bounds"),
        ("t", [0.2, 0.7], "`t`"),
        ("t", [0.7, 0.3], "`t` is inverted"),
        ("kp_range", [10.0, 10.0], "`kp_range` is empty"),
        ("kd_range", [3.0, 0.0], "`kd_range` is inverted"),
        ("a_rel_error", 1.5, "`a_rel_error`"),
        ("a_rel_error", "0.1", "`a_rel_error` must be a number"),
        ("a_rel_error", True, "`a_rel_error` must be a number"),
        ("name", 3, "`name`"),
    ],
)
def test_validation_names_the_key(key, value, fragment):
    data = _paper_dict()
    data[key] = value
    with pytest.raises(ScenarioError) as err:
        Scenario.from_dict(data)
    assert fragment in str(err.value)


def test_unknown_and_missing_keys(tmp_path):
    data = _paper_dict()
    data["tau3"] = [1.0, 2.0]
    with pytest.raises(ScenarioError, match="`tau3`"):
        Scenario.from_dict(data)
    data = _paper_dict()
    del data["zeta"]
    with pytest.raises(ScenarioError, match="`zeta`"):
        Scenario.from_dict(data)
    data = _paper_dict()
    data["vehicle"]["mass"] = 1.0
    with pytest.raises(ScenarioError, match="`vehicle.mass`"):
        Scenario.from_dict(data)
    data = _paper_dict()
    data["vehicle"]["psi0"] = "big"
    with pytest.raises(ScenarioError, match="`vehicle.psi0`"):
        Scenario.from_dict(data)


def test_toml_file_is_data_not_code(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('tau1 = "__import__(\'os\').system(\'false\')"\n'
                    "tau2 = [0.01, 0.03]\nzeta = [0.1, 0.4]\nt = [0.3, 0.7]\n")
    with pytest.raises(ScenarioError, match="`tau1` must be an interval"):
        Scenario.from_toml(path)
    path.write_text("tau1 = [0.001, \n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        Scenario.from_toml(path)


def test_window_leaving_the_fit_names_t():
    with pytest.raises(ScenarioError, match="`t`"):
        Scenario(tau1=(0.001, 0.01), tau2=(0.01, 0.03), zeta=(0.1, 0.4), t=(0.3, 0.8))


@settings(max_examples=30, deadline=None)
@given(
    lo=st.floats(1e-4, 0.05), w=st.floats(0.0, 0.05),
    t0=st.floats(0.3, 0.7), dt=st.floats(0.0, 0.4),
)
def test_round_trip_property(lo, w, t0, dt):
    t1 = min(t0 + dt, 0.7)
    sc = Scenario(tau1=(lo, lo + w), tau2=(lo, lo + 2 * w), zeta=(0.1, 0.4), t=(t0, t1))
    back = Scenario.from_dict(sc.to_dict())
    assert back == sc and back.digest() == sc.digest()
    a0, a1 = sc.a_range
    assert a0 <= a1 < 0


# ---------------------------------------------------------------- bounded input (docs/scenario.md)
def test_name_length_capped_with_a_clear_error():
    from robustyaw.model.scenario import MAX_NAME_LENGTH

    base = Scenario.paper().to_dict()
    Scenario.from_dict(base | {"name": "n" * MAX_NAME_LENGTH})  # at the limit: fine
    with pytest.raises(ScenarioError, match=r"`name` is too long: at most 200 characters, "
                                            r"got 20000000") as exc:
        Scenario.from_dict(base | {"name": "n" * 20_000_000})
    assert len(str(exc.value)) < 200
    vehicle = base["vehicle"] | {"name": "v" * 201}
    with pytest.raises(ScenarioError, match=r"`vehicle.name` is too long.*got 201"):
        Scenario.from_dict(base | {"vehicle": vehicle})


def test_toml_file_size_capped_before_parsing(tmp_path):
    from robustyaw.model.scenario import MAX_FILE_BYTES

    path = tmp_path / "big.toml"
    Scenario.paper().to_toml(path)
    text = path.read_text()
    path.write_text(text + "#" * (MAX_FILE_BYTES + 10) + "\n")
    size = path.stat().st_size
    with pytest.raises(ScenarioError, match=rf"too large: at most 1000000 bytes, got {size}"):
        Scenario.from_toml(path)
    path.write_text(text)
    assert Scenario.from_toml(path) == Scenario.paper()


def test_huge_values_never_echoed_whole():
    base = Scenario.paper().to_dict()
    huge = [0.1] * 8_000_000
    for bad in ({"tau1": huge}, {"tau1": "x" * 10**6}, {"tau1": [0.1, "y" * 10**6]},
                {"a_rel_error": "z" * 10**6}, {"k" * 10**6: 1.0}):
        with pytest.raises(ScenarioError) as exc:
            Scenario.from_dict(base | bad)
        assert len(str(exc.value)) < 500, str(exc.value)[:300]
    with pytest.raises(ScenarioError, match=r"`tau1`.*two bounds.*got 8000000: list of shape "
                                            r"\(8000000,\)"):
        Scenario.from_dict(base | {"tau1": huge})
    coeffs = base["vehicle"] | {"coefficients": {"a_psidelta": huge}}
    with pytest.raises(ScenarioError, match=r"at most 64 coefficients, got 8000000") as exc:
        Scenario.from_dict(base | {"vehicle": coeffs})
    assert len(str(exc.value)) < 300


def test_polynomial_error_shows_shape_not_the_array():
    from robustyaw.analyses.polynomials import hurwitz_stable  # noqa: F401 - public entry
    from robustyaw.errors import PolynomialError
    from robustyaw.validation import coefficients

    arr = np.full(8_000_000, np.nan)
    with pytest.raises(PolynomialError, match=r"shape \(8000000,\)") as exc:
        coefficients(arr, "p")
    assert len(str(exc.value)) < 300

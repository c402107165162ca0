"""A value printed beside the limit it is compared with shows on which side it lies.

Issue 18: on the other vehicle (7 deg engine limit, 0.7 deg back-off: a deflection limit of
6.3 deg = 0.10996 rad) a worst deflection just under the limit was printed "0.11" beside a
limit printed "0.11". Every place the report prints a value next to its limit uses
:func:`robustyaw.report.data.compared_digits`; the printed numbers are parsed back here and
checked against the true ones (each within half a unit of its last printed digit, and the
two in the true order), not against stored strings.
"""

from __future__ import annotations

import math
import re

from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.report.answer import finite_burn_text
from robustyaw.report.data import compared, compared_digits, degrees_compared
from robustyaw.report.design_tables import requirement_tables
from robustyaw.report.first_screen import recommendation_card

#: The other vehicle's deflection limit (examples/scenarios/other_vehicle.toml): 7 deg minus
#: the 10 % back-off, in radians.
LIMIT = math.radians(7.0 - 0.7)
#: A worst deflection just under it (1e-5 of the limit below).
JUST_UNDER = LIMIT * (1.0 - 1e-5)
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _close(text: str, true: float) -> None:
    """``text`` is ``true`` rounded to its printed digits (half a unit of the last one)."""
    digits = text.split("e")[0]
    decimals = len(digits.split(".")[1]) if "." in digits else 0
    exp = int(text.split("e")[1]) if "e" in text else 0
    half = 0.5 * 10.0 ** (exp - decimals)
    assert abs(float(text) - true) <= half + 2 * math.ulp(true), (text, true)


def _numbers(text: str) -> list[str]:
    return NUMBER.findall(text)


def _check_pair(v_text: str, l_text: str, v: float, lim: float) -> None:
    _close(v_text, v)
    _close(l_text, lim)
    assert float(v_text) < float(l_text), (v_text, l_text)     # visibly under the limit


def test_the_issue_value_just_under_the_limit_reads_under_it():
    # the old 4 significant digits print both as 0.11
    assert f"{JUST_UNDER:.4g}" == f"{LIMIT:.4g}" == "0.11"
    v, lim = compared(JUST_UNDER, LIMIT)
    _check_pair(v, lim, JUST_UNDER, LIMIT)
    v, lim = degrees_compared(JUST_UNDER, LIMIT)
    assert v.endswith(" deg") and lim.endswith(" deg")
    _check_pair(v.split()[0], lim.split()[0], math.degrees(JUST_UNDER), math.degrees(LIMIT))
    # far from the limit nothing changes: 4 significant digits, 2 decimals of degrees
    assert compared(0.0812, LIMIT) == ("0.0812", "0.11")
    assert degrees_compared(0.0812, LIMIT) == ("4.65 deg", "6.30 deg")
    # equal numbers print equal, missing ones as "-"
    assert compared(LIMIT, LIMIT) == ("0.11", "0.11") and compared(None, LIMIT)[0] == "-"


_ROW = {"name": "deflection", "label": "peak |delta|", "unit": "rad", "required": LIMIT,
        "achieved": JUST_UNDER, "margin": LIMIT - JUST_UNDER, "verdict": "met", "passed": True,
        "evidence": "sampled evidence", "worst_member": {"tau1": 0.002, "tau2": 0.03,
                                                          "zeta": 0.1}, "note": ""}
_CHECK = {"rows": [_ROW], "all_met": True, "failed": [], "t_span_s": [1.0, 3.0]}


def test_requirement_table_shows_the_value_under_its_limit_in_rad_and_deg():
    (table,) = requirement_tables([{"label": "recommended", "requirements": _CHECK}],
                                  lambda p: p["label"])
    (row,) = table.rows
    required, achieved = row[1], row[2]          # "x rad (y deg)"
    r_rad, r_deg = _numbers(required)
    a_rad, a_deg = _numbers(achieved)
    _check_pair(a_rad, r_rad, JUST_UNDER, LIMIT)
    _check_pair(a_deg, r_deg, math.degrees(JUST_UNDER), math.degrees(LIMIT))


def test_first_screen_requirement_rows_show_the_value_under_its_limit():
    pair = {"label": "recommended", "kp": 1.0, "kd_s": 0.5, "requirements": _CHECK}
    d = {"recommended": {"kp": 1.0, "kd_s": 0.5}, "gain_pairs": [pair],
         "scenario": {"vehicle": {"delta_limit": math.radians(7.0)}}, "design": {},
         "time_varying_region": None, "unavailable": {}}
    (row,) = recommendation_card(d)["requirements"]
    _check_pair(_numbers(row["achieved"])[0], _numbers(row["required"])[0], JUST_UNDER, LIMIT)


def test_finite_burn_bound_just_under_the_limit_reads_under_it():
    fb = {"certified": True, "delta_bound_rad": JUST_UNDER, "gamma": 1.5,
          "window_s": [1.0, 3.0]}
    mc = {"delta_abs_max_rad": 0.09, "delta_limit_rad": LIMIT}
    text = finite_burn_text(fb, mc)
    bound = re.search(r"rad = (\S+) deg", text).group(1)
    limit = re.search(r"limit (\S+) deg", text).group(1)
    _check_pair(bound, limit, math.degrees(JUST_UNDER), math.degrees(LIMIT))


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-6, 1e6), st.floats(-12.0, -1.0), st.booleans())
def test_printed_value_and_limit_keep_their_order(lim, rel_exp, under):
    """Property: for any value within 1e-12 to 1e-1 (relative) of its limit, the printed
    pair is in the true order, each number is the true one rounded to its printed digits,
    and the precision never goes below the default."""
    v = lim * (1.0 - 10.0 ** rel_exp if under else 1.0 + 10.0 ** rel_exp)
    if v == lim:
        return
    vt, lt = compared(v, lim)
    _close(vt, v)
    _close(lt, lim)
    assert (float(vt) < float(lt)) == (v < lim) and float(vt) != float(lt)
    assert compared_digits(v, lim) >= 4
    vd, ld = degrees_compared(v, lim)
    assert (float(vd.split()[0]) < float(ld.split()[0])) == (v < lim)

"""Certified dominant-mode damping (every root damped or faster than a separation).

Cross-checks are against exact roots of sampled members (numpy) and the design's
independent sampled worst dominant damping (:func:`robustyaw.design.damping.worst_case_damping`,
roots of a grid of members and instants).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from robustyaw.design.check import Verdict, check_requirements
from robustyaw.design.damping import worst_case_damping
from robustyaw.errors import RegionError
from robustyaw.family.yaw import YawFamily
from robustyaw.model.scenario import Scenario
from robustyaw.region.dominant import (
    LineOracle,
    certified_dominant_damping,
    dominant_separation,
)
from robustyaw.region.engine import certify_cells
from robustyaw.region.gamma import SectorOracle

REC = (0.5806, 0.4322)      # the README's recommended gains (paper scenario)
OTHER = "examples/scenarios/other_vehicle.toml"


def members(fam, n=4, seed=0):
    rng = np.random.default_rng(seed)
    q = fam.lower + rng.random((60, fam.n_params)) * (fam.upper - fam.lower)
    axes = [np.linspace(lo, hi, n) for lo, hi in fam.box]
    return np.concatenate([q, np.array(list(itertools.product(*axes)))])


@pytest.fixture(scope="module", params=["paper", "other"])
def case(request):
    sc = Scenario.paper() if request.param == "paper" else Scenario.from_toml(OTHER)
    fam = YawFamily.from_scenario(sc)
    z, _ = worst_case_damping(sc, *REC)
    return sc, fam, certified_dominant_damping(fam, REC, lowest=0.1, sampled=float(z))


def test_dominant_damping_sound_and_tight_against_roots(case):
    sc, fam, b = case
    assert b.certified and b.verify(fam, REC)
    # never above the sampled worst dominant damping, and within 0.01 of it (bisection)
    assert b.value <= b.sampled + 1e-12 and b.value > b.sampled - 0.01
    q = members(fam)
    r = np.concatenate([np.roots(c) for c in fam.coefficients(q, REC)])
    slow = r[r.real >= -b.separation]
    assert slow.size >= 2 * q.shape[0]            # the yaw pair of every member
    assert np.all(-slow.real / np.abs(slow) >= b.value)
    # the separation is a real gap: the actuator's pair and lag are all left of it
    assert np.sum(r.real >= -b.separation) == 2 * q.shape[0]


def test_paper_values_stated_in_the_docs(case):
    # README "Time delays and certified damping": 0.272 (paper), 0.455 (other vehicle),
    # both above the requirement's floor of 0.1
    sc, _, b = case
    want = 0.272 if sc.name.startswith("paper") else 0.455
    assert abs(b.value - want) < 0.0015 and b.meets(sc.requirements.damping_min)


def test_dominant_damping_verify_checks_the_claim(case):
    _, fam, b = case
    assert not dataclasses.replace(b, value=b.value + 0.02).verify(fam, REC)
    assert not b.verify(fam, (REC[0] * 1.01, REC[1]))
    assert not b.verify(fam.with_box({"zeta": (0.05, 0.4)}), REC)
    assert not dataclasses.replace(b, separation=b.separation * 0.9).verify(fam, REC)
    assert not dataclasses.replace(b, line=(b.line[0], None)).verify(fam, REC)
    # the line proof of another separation, or a sector proof of the whole ray
    other = LineOracle(fam, b.separation * 1.1)
    ok, cert = certify_cells(other, [[REC[0], REC[0], REC[1], REC[1]]])
    assert not dataclasses.replace(b, line=(other, cert)).verify(fam, REC)
    assert not dataclasses.replace(b, ray=(SectorOracle(fam, b.value), b.ray[1])).verify(
        fam, REC)
    bad = dataclasses.replace(b.ray[1], direction=-b.ray[1].direction)
    assert not dataclasses.replace(b, ray=(b.ray[0], bad)).verify(fam, REC, rigorous=False)


def test_a_floor_above_the_truth_is_not_certified():
    sc = Scenario.paper()
    fam = YawFamily.from_scenario(sc)
    b = certified_dominant_damping(fam, REC, lowest=0.3, max_steps=0)
    assert not b.certified and not b.verify(fam, REC)
    # the paper's gains: sampled worst dominant damping 0.067 < 0.1 (README)
    b = certified_dominant_damping(fam, (1.33, 0.2), lowest=0.1, max_steps=0)
    assert not b.certified


def test_bad_input_is_refused_in_one_line():
    fam = YawFamily.from_scenario(Scenario.paper())
    for kw, what in (({"separation": -1.0}, "separation"), ({"lowest": 1.5}, "damping"),
                     ({"max_steps": -1}, "max_steps")):
        with pytest.raises(RegionError) as exc:
            certified_dominant_damping(fam, REC, **kw)
        assert what in str(exc.value) and "\n" not in str(exc.value)
    assert dominant_separation(fam, (0.0, 0.0)) is None      # unstable members: none


def test_engine_refuses_an_oracle_without_hurwitz_centre_or_member_test():
    from robustyaw.region.oracles import BernsteinOracle

    class Bare(BernsteinOracle):        # drops the Hurwitz centre, has no member test
        hurwitz_centre = False

    fam = YawFamily.from_scenario(Scenario.paper())
    with pytest.raises(RegionError, match="member test"):
        certify_cells(Bare(fam), [[REC[0], REC[0], REC[1], REC[1]]])


def test_requirement_row_is_certified_with_the_sampled_value_beside(case):
    sc, fam, b = case
    from types import SimpleNamespace

    ws = {k: SimpleNamespace(value=0.01, member={}) for k in
          ("peak_delta", "peak_delta_rate", "psi_t1")}
    search = SimpleNamespace(worst=ws, t_span=sc.simulation_span)
    margins = SimpleNamespace(worst=lambda key: (10.0, {}))
    chk = check_requirements(sc, REC, certified=True, fragility=0.1, search=search,
                             margins=margins, damping=b.sampled)
    row = chk.with_dominant_damping(b).row("damping")
    assert row.evidence == "certified" and row.achieved == b.value
    assert row.verdict is Verdict.MET and f"{b.sampled:.4g}" in row.note
    # a bound about other gains decides nothing
    other = dataclasses.replace(b, gains=np.array([1.0, 0.1]))
    assert chk.with_dominant_damping(other).row("damping").evidence == "sampled evidence"
    # re-verified against the family it is used for: another box's family refuses it
    assert chk.with_dominant_damping(b, fam).row("damping").evidence == "certified"
    wrong = fam.with_box({"zeta": (0.05, 0.4)})
    assert chk.with_dominant_damping(b, wrong).row("damping").evidence == "not certified"
    fail = certified_dominant_damping(fam, REC, lowest=0.6, max_steps=0)
    r2 = chk.with_dominant_damping(fail).row("damping")
    assert r2.verdict is Verdict.NOT_MET and r2.evidence == "not certified"

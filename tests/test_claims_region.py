"""Forged frozen-time certificates must fail against the claim they are used for.

Issue 16: a cell certified on a tiny actuator sub-box (the engine's per-cell
``boxes``) for the frozen-unstable gains Kp [60, 61] x Kd [2, 2.05] verified inside
the paper's region; an inverted cell added area. Here every such forgery fails
:meth:`CertifiedRegion.verify` in floats and in balls, and a region (or a parameter
map) of a narrower family fails against the family it is used for. On the paper's
scenario and on another vehicle's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely

from robustyaw.errors import RegionError
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily
from robustyaw.model.scenario import Scenario
from robustyaw.region.certified import CertifiedRegion, Tightness
from robustyaw.region.engine import CellCertificates, certify_cells
from robustyaw.region.parameter_map import parameter_map
from robustyaw.region.yaw_oracle import YawOracle

SCENARIOS = {"paper": Scenario.paper(),
             "other": Scenario.from_toml("examples/scenarios/other_vehicle.toml")}
#: a gain cell well inside each scenario's certified region (found by the engine below)
GOOD = {"paper": [1.3, 1.36, 0.19, 0.21], "other": [0.3, 0.32, 0.2, 0.21]}
#: gains with a frozen-unstable member of the paper box (a corner has Re s = +0.91)
BAD = [60.0, 61.0, 2.0, 2.05]
TINY = [[0.001, 0.0011], [0.01, 0.0101], [0.39, 0.4]]


def _region(oracle, certs: CellCertificates) -> CertifiedRegion:
    geom = shapely.union_all(shapely.box(certs.cells[:, 0], certs.cells[:, 2],
                                         certs.cells[:, 1], certs.cells[:, 3]))
    return CertifiedRegion(oracle, certs, geom, Tightness.TARGET_MET, float("nan"), {})


def _with_boxes(fam, cert: CellCertificates) -> CellCertificates:
    box = np.stack([fam.lower, fam.upper], axis=1)
    return dataclasses.replace(cert, boxes=np.broadcast_to(box, (cert.cells.shape[0],
                                                                 *box.shape)).copy())


@pytest.fixture(scope="module", params=list(SCENARIOS))
def setting(request):
    fam = YawFamily.from_scenario(SCENARIOS[request.param])
    oracle = YawOracle(fam)
    ok, good = certify_cells(oracle, [GOOD[request.param]])
    assert ok.all()
    tiny = np.array([TINY + [[fam.box[3][0], fam.box[3][0] * 1.01]]])
    ok, forged = certify_cells(oracle, [BAD], boxes=tiny)
    assert ok.all()                             # a true proof, for the tiny box only
    return fam, oracle, good, forged


def test_genuine_region_verifies(setting):
    fam, oracle, good, _ = setting
    region = _region(oracle, good)
    assert region.verify() and region.verify(rigorous=True)
    assert region.verify(family=fam)
    assert _region(oracle, _with_boxes(fam, good)).verify(rigorous=True)


def test_sub_box_certificate_fails_inside_the_region(setting):
    fam, oracle, good, forged = setting
    region = _region(oracle, CellCertificates.concatenate([_with_boxes(fam, good), forged]))
    assert bool(region.contains(60.5, 2.02))
    for rigorous in (False, True):
        assert not region.verify(rigorous=rigorous)
        assert not region.verify(1, rigorous=rigorous)
        assert region.verify_all(rigorous=rigorous).tolist() == [True, False]
    alone = _region(oracle, forged)
    assert not alone.verify() and not alone.verify(rigorous=True)


def test_narrower_family_fails_the_claimed_family(setting):
    fam, _, _, _ = setting
    lo, hi = fam.box[2]
    narrow = fam.with_box({"zeta": (lo + 0.5 * (hi - lo), hi)})
    oracle = YawOracle(narrow) if isinstance(narrow, YawFamily) else None
    if oracle is None:
        from robustyaw.region.oracles import BernsteinOracle
        oracle = BernsteinOracle(narrow)
    ok, cert = certify_cells(oracle, [[1.0, 1.02, 0.2, 0.21]])
    assert ok.all()
    region = _region(oracle, cert)
    assert region.verify()                       # true for its own (narrower) family
    for rigorous in (False, True):
        assert not region.verify(rigorous=rigorous, family=fam)
    other_poly = ParametricFamily(["1", "tau1", "tau2", "zeta", "b", "1"],
                                  params=dict(zip(fam.names, fam.box, strict=True)))
    assert not region.verify(family=other_poly)


def test_inverted_cell_is_refused_and_nan_cell_fails(setting):
    _, oracle, good, _ = setting
    inverted = dataclasses.replace(good, cells=good.cells[:, [1, 0, 2, 3]])
    with pytest.raises(RegionError, match="inverted"):
        _region(oracle, inverted)
    region = _region(oracle, good)
    nan_cells = good.cells.copy()
    nan_cells[0, 1] = np.nan
    object.__setattr__(region.certificates, "cells", nan_cells)
    assert region.area == 0.0                   # a NaN cell adds nothing
    assert not region.verify()
    assert not region.verify(rigorous=True)


def test_overlapping_cells_fail(setting):
    _, oracle, good, _ = setting
    twice = _region(oracle, CellCertificates.concatenate([good, good]))
    assert not twice.verify()


def test_parameter_map_of_a_narrower_family_fails_the_claim():
    fam = ParametricFamily(["1", "a", "b", "c"], params={"a": (0.5, 3), "b": (0.5, 3),
                                                          "c": (0.1, 0.2)})
    narrow = fam.with_box({"c": (0.1, 0.15)})
    m = parameter_map(narrow, "a", "b", grid=(2, 2), max_depth=1)
    assert m.verify()
    assert not m.verify(family=fam)
    assert not m.verify(family=fam, rigorous=True)
    assert m.verify(family=fam.with_box({"a": (1, 2), "c": (0.1, 0.15)}))  # x, y not claimed
    forged = dataclasses.replace(m, oracle=type(m.oracle)(fam.with_box({"c": (0.1, 0.11)})))
    assert not forged.verify()                  # the oracle's family is not the map's

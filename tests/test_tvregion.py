"""Gain-cell LMI certificates and the proven time-varying gain region.

References: the loop of MODEL.md section 3 (p(s) = s^2 D(s) - a (Kp + Kd s)); the paper
scenario box and a range [-2.791, -1.003] 1/s^2 over t in [0.3, 0.7] s (ANCHORS.md);
Gahinet, Apkarian & Chilali (1996) for the multi-convexity conditions. Soundness is
tested against simulation: along trajectories with an adversarial a(t) at the rate
bound, the certified Lyapunov function must never increase.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.polynomials import roots
from robustyaw.errors import CertificateError, RegionError
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import RegionResolution, robust_gain_region
from robustyaw.timevarying.cell_geometry import Coordinates, cell_matrix, q_box
from robustyaw.timevarying.cell_region import RegionSettings, time_varying_gain_region
from robustyaw.timevarying.gain_cell import (
    CellCertificate,
    CellMethod,
    certify_cell,
    transfer_certificate,
)

PAPER = Scenario.paper()
BOX = PAPER.actuator_box
A_RANGE, A_RATE = PAPER.a_range, PAPER.a_rate_bound
# a scenario that is not the paper's: another actuator box, burn window and gain window
OTHER = Scenario(tau1=(0.002, 0.005), tau2=(0.015, 0.025), zeta=(0.2, 0.4), t=(0.4, 0.6),
                 kp_range=(0.0, 6.0), kd_range=(0.0, 2.5), name="other box")


@pytest.fixture(scope="module")
def cell():
    """A cell of gains around (2, 1) certified over the whole paper box."""
    return certify_cell((1.8, 2.2), (0.9, 1.1), BOX, A_RANGE, A_RATE)


@pytest.fixture(scope="module")
def region():
    """Small region on the non-paper scenario (a few cells)."""
    return time_varying_gain_region(OTHER, RegionSettings(
        cell=(1.0, 0.5), max_depth=1, max_solves=60, window=((1.0, 3.0), (0.5, 1.5)),
        seeds=((2.0, 1.0),), reuse=2))


@pytest.fixture(scope="module")
def carried(cell):
    """The certificate of ``cell`` carried over to one of its quadrants (no solve)."""
    return transfer_certificate(cell, (1.8, 2.0), (1.0, 1.1))


def _q(kp, kd, tau1, tau2, zeta, coords):
    if coords is Coordinates.NATURAL:
        return (kp, kd, 1 / tau1, 1 / tau2, zeta)
    return (kp, kd, 1 / tau1, 1 / tau2**2, 2 * zeta / tau2)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.1, 60), st.floats(0.0, 3.0), st.floats(0.001, 0.01), st.floats(0.01, 0.03),
       st.floats(0.1, 0.4), st.floats(-2.8, -1.0), st.sampled_from(list(Coordinates)))
def test_cell_matrix_eigenvalues_are_characteristic_roots(kp, kd, t1, t2, z, a, coords):
    # every coordinate system is a similarity of the loop of MODEL.md section 3
    ev = np.linalg.eigvals(cell_matrix(_q(kp, kd, t1, t2, z, coords), a, coords))
    p0, p1, p2 = characteristic_coefficients(t1, t2, z, a)
    p = p0 + kp * p1 + kd * p2
    ref = roots(p / p[0])
    ev, ref = (e[np.lexsort((e.imag, e.real))] for e in (np.asarray(ev), np.asarray(ref)))
    assert np.allclose(ev, ref, atol=1e-6 * np.abs(ref).max())


@pytest.mark.parametrize("coords", list(Coordinates))
def test_cell_matrix_is_multi_affine(coords):
    # the vertex argument needs A affine in each parameter separately (and in a)
    rng = np.random.default_rng(0)
    lo = np.array(q_box((0.5, 3.0), (0.2, 2.0), BOX, coords))
    for _ in range(5):
        q = lo[:, 0] + rng.random(5) * (lo[:, 1] - lo[:, 0])
        a = rng.uniform(*A_RANGE)
        for i in range(5):
            q1, q2 = q.copy(), q.copy()
            q1[i], q2[i] = lo[i]
            mid = cell_matrix(q, a, coords)
            s = (q[i] - lo[i, 0]) / (lo[i, 1] - lo[i, 0])
            interp = (1 - s) * cell_matrix(q1, a, coords) + s * cell_matrix(q2, a, coords)
            assert np.allclose(mid, interp, rtol=1e-9, atol=1e-9 * np.abs(mid).max())


def test_cell_certified_and_reverified(cell):
    assert cell.method is CellMethod.PIECEWISE and cell.coordinates is Coordinates.NATURAL
    report = cell.verify()
    assert report and report.passed and cell.certified
    again = CellCertificate.from_dict(json.loads(json.dumps(cell.to_dict())))
    assert again.verify() and again.kp == cell.kp
    with pytest.raises(CertificateError, match="Q0"):
        CellCertificate.from_dict({k: v for k, v in cell.to_dict().items() if k != "Q0"})


def test_tampered_cell_fails_verification(cell):
    # enlarged to gains with an unstable frozen member, perturbed P, flipped P
    assert not dataclasses.replace(cell, kp=(1.8, 60.0)).verify()
    assert not dataclasses.replace(cell, kd=(0.0, 1.1)).verify()
    assert not dataclasses.replace(cell, Q0=cell.Q0 * np.array([1, 1, 1, 1, -1.0])[:, None]
                                   ).verify()
    assert not dataclasses.replace(cell, Q0=-cell.Q0, Q=-cell.Q, M=-cell.M).verify()
    assert not dataclasses.replace(cell, a_rate=50 * cell.a_rate).verify()
    bad = cell.Q0.copy()
    bad[0, 0, 0] = np.nan
    assert not dataclasses.replace(cell, Q0=bad).verify()


def test_carried_over_certificate_is_verified_on_its_new_cell(cell, carried):
    # the same function P(q, a), rewritten for the quadrant: the quadrant's own vertex
    # matrices are rebuilt by verify(), and it passes there (a subset of the cell)
    assert carried.kp == (1.8, 2.0) and carried.kd == (1.0, 1.1) and carried.verify()
    same = transfer_certificate(cell, cell.kp, cell.kd)
    assert np.allclose(same.Q0, cell.Q0) and np.allclose(same.M, cell.M) and same.verify()
    # P is the same function of the physical parameters: equal at a common vertex
    d_cell = np.array([-1.0, 1.0, 1.0, -1.0, 1.0])      # Kp 1.8, Kd 1.1 in the cell ...
    d_quad = np.array([-1.0, 1.0, 1.0, -1.0, 1.0])      # ... and in the quadrant
    assert np.allclose(cell.P_at(0, d_cell[None]), carried.P_at(0, d_quad[None]))
    # far away (gains with an unstable frozen member) the same function is rejected,
    # and so is the function of a cell that failed, carried to a stable cell
    assert not transfer_certificate(cell, (30.0, 31.0), (0.1, 0.2)).verify()
    assert not transfer_certificate(cell, (4.0, 4.4), (0.5, 0.7)).verify()
    unstable = certify_cell((8.0, 10.0), (1.75, 2.25), BOX, A_RANGE, A_RATE)
    assert not unstable.certified
    assert not transfer_certificate(unstable, (1.8, 2.2), (0.9, 1.1)).verify()
    with pytest.raises(CertificateError, match="kp"):
        transfer_certificate(cell, (2.0, 1.0), (0.9, 1.1))
    with pytest.raises(CertificateError, match="cert"):
        transfer_certificate(cell.to_dict(), (1.8, 2.0), (0.9, 1.1))


def test_paper_gains_not_certified_point_agrees_with_sub_box_test():
    # tests/test_timevarying.py: (1.33, 0.2) is not certified by the sub-box PDLF test
    # even for the paper's single actuator; the gain-cell LMI agrees on the whole box,
    # while (2, 1) is certified by both (cross-check of two formulations)
    assert not certify_cell((1.33, 1.33), (0.2, 0.2), BOX, A_RANGE, A_RATE).certified
    assert certify_cell((2.0, 2.0), (1.0, 1.0), BOX, A_RANGE, A_RATE).certified


def test_conservatism_steps_measured():
    # measured: the cell (1.9..2.1) x (0.95..1.05) fails in the cascade coordinates
    # (Kp/tau1 entries, (1/tau2^2, 2 zeta/tau2) over-bounded) and passes in the natural
    # coordinates (exact actuator box); the quadratic function (any rate) fails
    kp, kd = (1.9, 2.1), (0.95, 1.05)
    assert not certify_cell(kp, kd, BOX, A_RANGE, A_RATE,
                            coordinates=Coordinates.CASCADE).certified
    assert certify_cell(kp, kd, BOX, A_RANGE, A_RATE).certified
    assert not certify_cell(kp, kd, BOX, A_RANGE, A_RATE, n_pieces=0).certified


def _adversarial_run(cell, kp, kd, act, rng, t_end=3.0, h=2e-3):
    """Trajectory with a(t) bang-bang at the rate bound, switching greedily to make V
    grow; returns V along it (the cell's certified function) and |z|."""
    coords = cell.coordinates
    q = np.array(_q(kp, kd, *act, coords))
    qb = np.array(q_box(cell.kp, cell.kd, cell.box, coords))
    c, r = qb.mean(axis=1), 0.5 * (qb[:, 1] - qb[:, 0])
    d = np.where(r > 0, (q - c) / np.where(r > 0, r, 1), 0.0)
    nodes, t = cell.a_nodes, cell.scaling

    def V(z, a):
        j = min(int(np.searchsorted(nodes, a, side="right")) - 1, len(nodes) - 2)
        s = (a - nodes[j]) / (nodes[j + 1] - nodes[j])
        Pj = [cell.Q0[k] + np.einsum("i,ijk->jk", d[list(cell.depends)], cell.Q[k])
              for k in (j, j + 1)]
        P = (1 - s) * Pj[0] + s * Pj[1]
        zs = z / t
        return float(zs @ P @ zs)

    a_range = (nodes[0], nodes[-1])
    a = rng.uniform(*a_range)
    z = rng.standard_normal(5)
    vs, norms = [V(z, a)], [np.linalg.norm(z)]
    for _ in range(int(t_end / h)):
        best = None
        for sgn in (-1.0, 1.0):
            a2 = float(np.clip(a + sgn * cell.a_rate * h, *a_range))
            z2 = scipy.linalg.expm(cell_matrix(q, 0.5 * (a + a2), coords) * h) @ z
            v2 = V(z2, a2)
            if best is None or v2 > best[0]:
                best = (v2, z2, a2)
        vs.append(best[0])
        z, a = best[1], best[2]
        norms.append(np.linalg.norm(z))
    return np.array(vs), np.array(norms)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_soundness_adversarial_a_at_rate_bound(cell, carried, region, seed):
    # random points of random certified cells, random actuator in the box: V never grows
    rng = np.random.default_rng(seed)
    cells = [cell, carried, *region.certificates] if seed < 2 else [carried]
    c = cells[rng.integers(len(cells))]
    kp, kd = rng.uniform(*c.kp), rng.uniform(*c.kd)
    act = [rng.uniform(lo, hi) for lo, hi in c.box]
    vs, norms = _adversarial_run(c, kp, kd, act, rng)
    assert np.all(np.diff(vs) <= 1e-9 * vs[:-1])
    assert vs[-1] < 0.9 * vs[0] and np.all(np.isfinite(norms))


def test_region_on_other_scenario(region):
    assert region.area > 0 and len(region.certificates) >= 1
    assert region.verify_all()
    # the area adds the cells up: their interiors must not overlap
    c = region.cells
    wk = np.minimum(c[:, None, 1], c[None, :, 1]) - np.maximum(c[:, None, 0], c[None, :, 0])
    wd = np.minimum(c[:, None, 3], c[None, :, 3]) - np.maximum(c[:, None, 2], c[None, :, 2])
    overlap = np.clip(wk, 0, None) * np.clip(wd, 0, None)
    assert np.allclose(overlap - np.diag(np.diag(overlap)), 0.0)
    kp0, kp1, kd0, kd1 = region.cells[0]
    assert region.contains(0.5 * (kp0 + kp1), 0.5 * (kd0 + kd1))
    assert not region.contains(50.0, 0.1)
    # every certified cell lies in the frozen-time stable set (a constant a is a legal
    # variation): eigenvalues at random points of the cells, random actuators
    rng = np.random.default_rng(3)
    for c in region.certificates:
        for _ in range(5):
            kp, kd = rng.uniform(*c.kp), rng.uniform(*c.kd)
            act = [rng.uniform(lo, hi) for lo, hi in c.box]
            a = rng.uniform(*OTHER.a_range)
            assert np.linalg.eigvals(cell_matrix(_q(kp, kd, *act, Coordinates.NATURAL), a,
                                                 Coordinates.NATURAL)).real.max() < 0
    data = json.loads(json.dumps(region.to_dict()))
    assert data["area"] == pytest.approx(region.area)
    assert "time-varying gain region" in region.summary().lower()
    import matplotlib

    matplotlib.use("Agg")
    assert region.plot() is not None


def test_tampered_region_fails(region):
    c = region.certificates[0]
    bad = dataclasses.replace(region, certificates=(
        dataclasses.replace(c, kp=(c.kp[0], c.kp[1] + 40.0)),) + region.certificates[1:])
    assert not bad.verify_all()


def test_frozen_area_ratio_and_cells_inside_frozen_region():
    small = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4),
                     t=(0.55, 0.6), kp_range=(0.0, 4.0), kd_range=(0.0, 1.0))
    frozen = robust_gain_region(small, resolution=RegionResolution(
        n_actuator=2, n_times=3, grid=(8, 8), max_depth=2))
    reg = time_varying_gain_region(small, RegionSettings(
        cell=(1.0, 0.5), max_depth=1, max_solves=6, seeds=((2.0, 0.75),)), frozen=frozen)
    assert reg.area > 0
    assert reg.area_ratio == pytest.approx(reg.area / frozen.certified.area)
    # a constant a is a legal variation: certified cells lie in the frozen-time region
    # (sampled D-partition evidence, an independent method)
    kp0, kp1, kd0, kd1 = reg.cells.T
    for u, v in ((0.1, 0.1), (0.5, 0.5), (0.9, 0.9), (0.1, 0.9), (0.9, 0.1)):
        assert frozen.sampled.contains(kp0 + u * (kp1 - kp0), kd0 + v * (kd1 - kd0)).all()


def test_validation():
    with pytest.raises(CertificateError, match="n_pieces"):
        certify_cell((1, 2), (0.5, 1), BOX, A_RANGE, A_RATE, n_pieces=-1)
    with pytest.raises(CertificateError, match="kp"):
        certify_cell((2, 1), (0.5, 1), BOX, A_RANGE, A_RATE)
    with pytest.raises(CertificateError, match="coordinates"):
        certify_cell((1, 2), (0.5, 1), BOX, A_RANGE, A_RATE, coordinates="natural")
    with pytest.raises(RegionError, match="cell"):
        RegionSettings(cell=(0.0, 1.0))
    with pytest.raises(RegionError, match="split"):
        RegionSettings(split="thirds")
    with pytest.raises(RegionError, match="reuse"):
        RegionSettings(reuse=-1)
    with pytest.raises(RegionError, match="scenario"):
        time_varying_gain_region("paper")


def test_region_cells_are_proven_in_ball_arithmetic(region, carried):
    """verify_all(rigorous=True): every cell's inequalities proven in balls over the
    exact parameter box; a carried-over certificate too; a tampered one fails."""
    report = region.verify_all(rigorous=True)
    assert report and report.rigorous and len(region.certificates) > 0
    assert carried.verify(rigorous=True)
    bad = dataclasses.replace(region, certificates=(dataclasses.replace(
        region.certificates[0], Q0=-region.certificates[0].Q0),))
    assert not bad.verify_all(rigorous=True)

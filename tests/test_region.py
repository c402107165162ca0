"""Tests of the robust gain region (robustyaw.region: gain_region, certified, engine).

Reference figures: ``shared/ANCHORS.md`` (same problem, window Kp [0, 70], Kd [0, 3]):
brute-force sampled robust region area about 64.1 (201 x 201 gain grid, 5 values per
actuator parameter, 17 instants), Kp up to about 50.4, Kd up to about 2.36; a verified
C++ peer (glob_stab) certified 58.3 / 61.4 / 62.9 at 64 / 128 / 256 cells per axis.
The paper's design gains (1.33, 0.2) come from its section 6.
"""

from __future__ import annotations

import dataclasses
import json

import matplotlib
import numpy as np
import pytest
import shapely
import shapely.affinity
from hypothesis import given, settings
from hypothesis import strategies as st

import robustyaw.region.yaw_kernel as K
from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.analyses.results import Verdict
from robustyaw.errors import RegionError
from robustyaw.family.frozen import characteristic_coefficients, closed_loop_matrix
from robustyaw.family.yaw import YawFamily
from robustyaw.model.scenario import Scenario
from robustyaw.region.engine import certify_cells
from robustyaw.region.gain_region import (
    PAPER_GAINS,
    RegionResolution,
    robust_gain_region,
    sampled_region,
)
from robustyaw.region.oracles import BernsteinOracle
from robustyaw.region.pair import yaw_value_set_test
from robustyaw.region.yaw_oracle import YawOracle

matplotlib.use("Agg")
SC = Scenario.paper()


FAM = YawFamily.from_scenario(SC)


def _rows(cell):
    return K.make_boxes(cell, SC.tau1, SC.tau2, SC.zeta, SC.b_range)


def _members(rng, n):
    """Random members of the box and the continuous burn window: (tau1, tau2, zeta, a)."""
    t = rng.uniform(*SC.t, n)
    return (rng.uniform(*SC.tau1, n), rng.uniform(*SC.tau2, n), rng.uniform(*SC.zeta, n),
            SC.vehicle.a_psidelta(t))


def _random_cell(rng):
    """A random gain cell ``[[kp_lo, kp_hi, kd_lo, kd_hi]]`` (Kp up to 45, Kd up to 2.5)."""
    cell = np.array([[rng.uniform(0.1, 40), 0, rng.uniform(0.01, 2), 0]])
    cell[0, 1] = cell[0, 0] + rng.uniform(0, 5)
    cell[0, 3] = cell[0, 2] + rng.uniform(0, 0.5)
    return cell


def _cell_members(rng, cell, n):
    """Random members of the box and the b range, and gains of ``cell``:
    (tau1, tau2, zeta, b, kp, kd)."""
    t1, t2, z = (rng.uniform(*SC.tau1, n), rng.uniform(*SC.tau2, n), rng.uniform(*SC.zeta, n))
    b = rng.uniform(*SC.b_range, n)
    kp, kd = rng.uniform(cell[0, 0], cell[0, 1], n), rng.uniform(cell[0, 2], cell[0, 3], n)
    return t1, t2, z, b, kp, kd


def _points_in_cells(rng, cells, n, boundary_bias=0.5):
    """Uniform points in a union of cells (area-weighted), half of them in boundary cells."""
    area = (cells[:, 1] - cells[:, 0]) * (cells[:, 3] - cells[:, 2])
    geom = shapely.union_all(shapely.box(cells[:, 0], cells[:, 2], cells[:, 1], cells[:, 3]))
    touches = shapely.intersects(geom.boundary, shapely.box(
        cells[:, 0], cells[:, 2], cells[:, 1], cells[:, 3]))
    n_b = int(n * boundary_bias) if touches.any() else 0
    idx = np.r_[rng.choice(len(cells), n - n_b, p=area / area.sum()),
                rng.choice(np.flatnonzero(touches), n_b)]
    c = cells[idx]
    u, v = rng.random(len(idx)), rng.random(len(idx))
    return c[:, 0] + u * (c[:, 1] - c[:, 0]), c[:, 2] + v * (c[:, 3] - c[:, 2])


def test_paper_gains_are_certified(paper_region):
    """Paper section 6: Kp = 1.33, Kd = 0.2 were chosen 'stable for the area at t = 0.6 s'."""
    cert = paper_region.certified
    assert bool(cert.contains(*PAPER_GAINS))
    c = cert.cells
    kp, kd = PAPER_GAINS
    i = int(np.flatnonzero((c[:, 0] <= kp) & (kp <= c[:, 1]) & (c[:, 2] <= kd)
                           & (kd <= c[:, 3]))[0])
    assert cert.verify(i)
    assert cert.verify(i, rigorous=True)
    data = cert.certificate(i)
    json.dumps(data)
    assert data["frequency_cutoff"] > 0 and min(data["margins"]) > 0
    assert len(data["codes"]) == len(data["directions"]) >= 2 ** 3  # initial splits


def test_certified_area_fraction_and_anchor_comparison(paper_region):
    ratio = paper_region.conservatism
    assert ratio >= 0.985          # the refinement target is an undecided share <= 1 %
    # the verified peer (glob_stab) certified 58.3 (64^2 cells), 61.4 (128^2), 62.9 (256^2)
    assert paper_region.certified.area >= 62.9
    assert paper_region.certified.tightness.name == "TARGET_MET"
    assert paper_region.certified.undecided_share <= 0.01


def test_sampled_area_matches_brute_force_anchor(paper_region):
    """ANCHORS.md brute force: area ~64.1, Kp up to ~50.4, Kd up to ~2.36.

    The brute force counts points of a 201 x 201 grid (spacing 0.35 in Kp, 0.015 in Kd);
    its area is quantised by about half a grid cell along the ~100 Kp-units of boundary
    (~1 % of the area) and its extents sit up to one spacing inside the exact polygon.
    Tolerances: 1.5 % on the area, one grid spacing (+ 0.1) on the extents.
    """
    s = paper_region.sampled
    assert s.area == pytest.approx(64.1, rel=0.015)
    assert 50.4 - 0.1 <= s.max_kp <= 50.4 + 0.35 + 0.1
    assert 2.36 - 0.01 <= s.max_kd <= 2.36 + 0.015 + 0.01
    assert s.provenance == "sampled evidence, not proof"


def test_certified_is_inside_sampled(paper_region):
    cert, samp = paper_region.certified, paper_region.sampled
    outside = shapely.difference(cert.geometry, samp.geometry).area
    assert outside <= 1e-9 * cert.area
    assert cert.area <= samp.area


def test_soundness_random_points_and_members(paper_region):
    """>= 2,000 certified gains x >= 500 random members: no unstable combination (Routh)."""
    rng = np.random.default_rng(20261214)
    kp, kd = _points_in_cells(rng, paper_region.certified.cells, 2000)
    t1, t2, z, a = _members(rng, 500)
    # add the box vertices at the window's extreme instants
    vt = np.array(np.meshgrid(SC.tau1, SC.tau2, SC.zeta, SC.a_range)).reshape(4, -1)
    t1, t2, z, a = (np.r_[x, y] for x, y in zip((t1, t2, z, a), vt, strict=True))
    p0, p1, p2 = characteristic_coefficients(t1, t2, z, a)
    polys = p0[None] + kp[:, None, None] * p1[None] + kd[:, None, None] * p2[None]
    assert np.all(hurwitz_stable(polys))


def test_soundness_eigenvalues_of_state_matrices(paper_region):
    """Independent check by eigenvalues of the 5x5 closed-loop matrix (family.py)."""
    rng = np.random.default_rng(11)
    kp, kd = _points_in_cells(rng, paper_region.certified.cells, 300, boundary_bias=0.8)
    t1, t2, z, a = _members(rng, 60)
    A = closed_loop_matrix(t1[None], t2[None], z[None], a[None], kp[:, None], kd[:, None])
    assert np.max(np.linalg.eigvals(A).real) < 0


def test_far_outside_sampled_has_unstable_members(paper_region):
    samp = paper_region.sampled
    rng = np.random.default_rng(5)
    kp = rng.uniform(0, 70, 4000)
    kd = rng.uniform(0, 3, 4000)
    # distance in window-normalised coordinates > 5 %
    g = shapely.affinity.scale(samp.geometry, 1 / 70, 1 / 3, origin=(0, 0))
    far = shapely.distance(g, shapely.points(kp / 70, kd / 3)) > 0.05
    kp, kd = kp[far][:300], kd[far][:300]
    assert kp.size >= 100
    m = samp.members
    assert np.allclose(m[:, 4], -SC.vehicle.a_psidelta(m[:, 0]))
    p0, p1, p2 = characteristic_coefficients(m[:, 1], m[:, 2], m[:, 3], -m[:, 4])
    polys = p0[None] + kp[:, None, None] * p1[None] + kd[:, None, None] * p2[None]
    assert np.all(~np.all(hurwitz_stable(polys), axis=1))


def test_sampled_agrees_with_brute_force_grid():
    """Cross-method: D-partition intersection vs Routh on a gain grid, same members."""
    res = RegionResolution(n_actuator=3, n_times=5)
    samp = sampled_region(SC, res)
    kp, kd = np.meshgrid(np.linspace(0.3, 69.7, 70), np.linspace(0.02, 2.98, 50))
    kp, kd = kp.ravel(), kd.ravel()
    m = samp.members
    a = SC.vehicle.a_psidelta(m[:, 0])
    p0, p1, p2 = characteristic_coefficients(m[:, 1], m[:, 2], m[:, 3], a)
    brute = np.all(hurwitz_stable(p0[None] + kp[:, None, None] * p1[None]
                                  + kd[:, None, None] * p2[None]), axis=1)
    near = shapely.distance(samp.geometry.boundary, shapely.points(kp, kd)) < 0.02
    assert np.array_equal(brute[~near], samp.contains(kp, kd)[~near])
    assert brute.sum() > 100


def test_boundary_labels_name_an_active_member(paper_region):
    """Along each member stretch, points just outside are unstable for that member."""
    checked = 0
    for s in paper_region.sampled.stretches:
        if s.kind != "member" or len(s.points) < 5:
            continue
        m = s.member
        pts = s.points[1:-1]
        scale = np.array([70.0, 3.0])
        c = np.array(paper_region.sampled.geometry.centroid.coords[0]) / scale
        u = pts / scale
        out = (u + 0.01 * (u - c) / np.linalg.norm(u - c, axis=1)[:, None]) * scale
        a = SC.vehicle.a_psidelta(m["t"])
        p0, p1, p2 = characteristic_coefficients(m["tau1"], m["tau2"], m["zeta"], a)
        ok_out = hurwitz_stable(p0 + out[:, :1] * p1 + out[:, 1:] * p2)
        assert np.mean(~ok_out) > 0.8
        checked += 1
    assert checked >= 1
    worst = paper_region.worst_members
    assert worst and abs(sum(w["boundary_share"] for w in worst) - 1) < 0.2


def test_verify_all_and_tampering(paper_region):
    cert = paper_region.certified
    assert np.all(cert.verify_all())
    cc = cert.certificates
    # enlarge one certified cell far beyond the region: its certificate must fail
    bad = cc.cells.copy()
    i = int(np.argmax(bad[:, 1]))
    bad[i, 1] = 69.0
    bad[i, 3] = 2.9
    tampered = dataclasses.replace(cert, certificates=dataclasses.replace(cc, cells=bad))
    assert not tampered.verify(i)
    # directions rotated by pi are no separating directions
    flipped = dataclasses.replace(cc, direction=-cc.direction)
    assert not np.any(dataclasses.replace(cert, certificates=flipped).verify_all())
    # a cut-off below the recomputed one leaves frequencies uncovered
    low = dataclasses.replace(cc, cutoff=0.5 * cc.cutoff)
    assert not np.any(dataclasses.replace(cert, certificates=low).verify_all())
    # dropping one box of a cell leaves a gap in its cover
    j = int(np.flatnonzero(cc.cell == 0)[3])
    keep = np.arange(cc.cell.size) != j
    gap = dataclasses.replace(cc, cell=cc.cell[keep], code=cc.code[keep],
                              length=cc.length[keep], direction=cc.direction[keep],
                              margin=cc.margin[keep])
    v = dataclasses.replace(cert, certificates=gap).verify_all()
    assert not v[0] and v[1:].all()


def test_result_object_interfaces(paper_region):
    d = paper_region.to_dict()
    text = json.dumps(d)
    assert '"conservatism"' in text and d["paper_gains_certified"] is True
    assert d["areas"]["certified"] == pytest.approx(paper_region.certified.area)
    assert "certified / sampled" in paper_region.summary()
    assert "not proof" in paper_region.sampled.summary()
    assert "proof" in paper_region.certified.summary()
    ax = paper_region.plot()
    assert ax.get_xlabel() == "Kp"
    ext = paper_region.certified.extents
    assert ext["Kp"][1] <= paper_region.sampled.max_kp and ext["Kd"][0] >= 0
    assert paper_region.timings["certified"] > 0


def test_generic_oracle_agrees_on_paper_gain_cell():
    """The generic Bernstein oracle and the exact yaw oracle, two independent bound
    computations, both certify a small cell around the paper's gains."""
    cell = np.array([[1.3, 1.36, 0.19, 0.21]])
    for oracle in (YawOracle(FAM), BernsteinOracle(FAM)):
        ok, cert = certify_cells(oracle, cell)
        assert ok[0] and cert.n_boxes >= 8


@pytest.mark.slow
def test_soundness_large_sample(paper_region):
    """Slow: 20,000 certified gains x 2,000 random members, Routh."""
    rng = np.random.default_rng(99)
    kp, kd = _points_in_cells(rng, paper_region.certified.cells, 20000)
    t1, t2, z, a = _members(rng, 2000)
    p0, p1, p2 = characteristic_coefficients(t1, t2, z, a)
    for i in range(0, kp.size, 500):
        polys = p0[None] + kp[i:i + 500, None, None] * p1[None] \
            + kd[i:i + 500, None, None] * p2[None]
        assert np.all(hurwitz_stable(polys))


def test_single_gain_pair_exact_vs_bernstein():
    """Both oracles certify gains deep inside the region; outside, both name a true
    unstable member (checked by Routh on the witness)."""
    for kp, kd in [(1.33, 0.2), (20.0, 1.0), (40.0, 1.8)]:
        assert yaw_value_set_test(SC, kp, kd).robustly_stable
        assert yaw_value_set_test(SC, kp, kd, method="bernstein").robustly_stable
    for kp, kd in [(60.0, 1.0), (10.0, 2.8), (30.0, 0.2)]:
        for method in ("exact", "bernstein"):
            res = yaw_value_set_test(SC, kp, kd, method=method)
            assert res.verdict is Verdict.UNSTABLE_MEMBER
            w = res.witness
            p0, p1, p2 = characteristic_coefficients(w["tau1"], w["tau2"], w["zeta"], -w["b"])
            assert not hurwitz_stable(p0 + kp * p1 + kd * p2)
            assert SC.tau2[0] <= w["tau2"] <= SC.tau2[1]
    with pytest.raises(RegionError, match="`method`"):
        yaw_value_set_test(SC, 1.0, 0.2, method="kernel")


def test_unstable_cell_is_not_certified():
    """Kp = 60 lies beyond every member's region (ANCHORS: Kp up to ~50.4); Kd = 0 makes
    the s coefficient vanish."""
    ok, cert = certify_cells(YawOracle(FAM), [[60.0, 61.0, 1.0, 1.1], [1.0, 2.0, 0.0, 0.1]])
    assert not ok.any() and cert.cells.shape[0] == 0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), w=st.floats(0.01, 150.0), phase=st.floats(0, 6.283))
def test_support_is_a_lower_bound_and_multilinear_is_looser(seed, w, phase):
    rng = np.random.default_rng(seed)
    cell = _random_cell(rng)
    q = _rows(cell)
    d = np.array([np.exp(1j * phase)])
    fmin, s = K.support(d, np.array([w]), q, exact=True)
    fml, _ = K.support(d, np.array([w]), q, exact=False)
    assert fml[0] <= fmin[0] + 1e-9 * (1 + abs(fmin[0]))  # multilinear over-bound: looser
    n = 3000
    t1, t2, z, b, kp, kd = _cell_members(rng, cell, n)
    vals = (np.conj(d) * K.image(w, t1, t2 * t2, z * t2, b, kp, kd)).real
    assert vals.min() >= fmin[0] - 1e-9 * (1 + np.abs(vals).max())
    # the support point is a member image (value attained)
    assert (np.conj(d) * s).real[0] == pytest.approx(fmin[0], rel=1e-9, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), wl=st.floats(0.0, 140.0), width=st.floats(1e-3, 10.0))
def test_lipschitz_and_modulus_bounds_hold_on_samples(seed, wl, width):
    rng = np.random.default_rng(seed)
    cell = _random_cell(rng)
    q = _rows(cell)
    wh = wl + width
    l_re, l_im = K.lipschitz(np.array([wl]), np.array([wh]), q)
    n = 2000
    t1, t2, z, b, kp, kd = _cell_members(rng, cell, n)
    w = rng.uniform(wl, wh, n)
    h = 1e-6 * max(1.0, wh)
    dp = (K.image(w + h, t1, t2 * t2, z * t2, b, kp, kd)
          - K.image(w - h, t1, t2 * t2, z * t2, b, kp, kd)) / (2 * h)
    assert np.all(np.abs(dp.real) <= l_re[0] * (1 + 1e-6) + 1e-6)
    assert np.all(np.abs(dp.imag) <= l_im[0] * (1 + 1e-6) + 1e-6)
    # modulus test: a_lo <= |w^2 D(jw)| and |b (Kp + j w Kd)| <= g_hi on the samples
    mm = K.modulus_margin(np.array([wl]), np.array([wh]), q)[0]
    g_hi = SC.b_range[1] * np.hypot(cell[0, 1], wh * cell[0, 3])
    a_lo = g_hi * (1 + mm) / (1 - mm)
    s = 1j * w
    d_jw = (t1 * s + 1) * (t2**2 * s**2 + 2 * z * t2 * s + 1)
    assert np.all(np.abs(s**2 * d_jw) >= a_lo * (1 - 1e-9))
    assert np.all(np.abs(b * (kp + s * kd)) <= g_hi * (1 + 1e-12))


def test_single_member_anchor_fixed_actuator_single_instant():
    """ANCHORS.md single member (t = 0.6 s, tau1 = 0.001, tau2 = 0.02, zeta = 0.4; Kp in
    [0, 400], Kd in [0, 25]): stable area about 4,840, Kp up to ~336.9, Kd up to ~21.6.
    Zero-width intervals (fixed actuator, one instant) go through the same code."""
    sc = Scenario(tau1=(0.001, 0.001), tau2=(0.02, 0.02), zeta=(0.4, 0.4), t=(0.6, 0.6),
                  kp_range=(0.0, 400.0), kd_range=(0.0, 25.0))
    g = robust_gain_region(sc, resolution=RegionResolution(n_actuator=2, n_times=2))
    assert g.sampled.area == pytest.approx(4840, rel=0.01)
    assert g.sampled.max_kp == pytest.approx(336.9, abs=0.5)
    assert g.sampled.max_kd == pytest.approx(21.6, abs=0.1)
    assert g.conservatism > 0.95
    assert np.all(g.certified.verify_all())


def test_relative_error_on_a_shrinks_the_region(paper_region):
    """More uncertainty on a_psidelta (a_rel_error = 0.2) can only shrink the robust
    region: its certified part lies inside the e = 0 sampled region, and its certified
    cells survive random members with the widened a (Routh)."""
    sc = dataclasses.replace(SC, a_rel_error=0.2)
    g = robust_gain_region(sc, resolution=RegionResolution(n_actuator=3, n_times=5,
                                                           target=0.03))
    assert shapely.difference(g.certified.geometry,
                              paper_region.sampled.geometry).area <= 1e-9
    assert g.certified.area < paper_region.certified.area
    rng = np.random.default_rng(2)
    kp, kd = _points_in_cells(rng, g.certified.cells, 500)
    t1, t2, z, _ = _members(rng, 200)
    b = np.r_[sc.b_range, rng.uniform(*sc.b_range, 198)]
    p0, p1, p2 = characteristic_coefficients(t1, t2, z, -b)
    assert np.all(hurwitz_stable(p0[None] + kp[:, None, None] * p1[None]
                                 + kd[:, None, None] * p2[None]))


def test_progress_reports_both_stages():
    calls = []
    sc = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4), t=(0.55, 0.6),
                  kp_range=(0.0, 10.0), kd_range=(0.0, 1.0))
    robust_gain_region(sc, resolution=RegionResolution(n_actuator=2, n_times=2, grid=(4, 4),
                                                       max_depth=1),
                       progress=lambda stage, done, total: calls.append((stage, done, total)))
    assert ("sampled", 8, 8) in calls
    assert [c for c in calls if c[0] == "certified"][0][1:] == (1, 2)


def test_bad_resolution_names_parameter():
    with pytest.raises(RegionError, match="`n_times`"):
        RegionResolution(n_times=1)
    with pytest.raises(RegionError, match="`scenario`"):
        robust_gain_region("paper")  # type: ignore[arg-type]


def test_window_edges_reached_agree_with_point_membership_on_the_edge():
    """A window that cuts the region is reported with the share of its edge on the
    region's boundary; cross-checked by testing points just inside that edge against
    the same Hurwitz-based sampled region (membership, an independent computation)."""
    res = RegionResolution(n_actuator=2, n_times=2)
    narrow = dataclasses.replace(SC, kd_range=(0.0, 0.5))
    r = sampled_region(narrow, res)
    edges = {e["edge"]: e for e in r.details["window_edges_reached"]}
    assert set(edges) == {"kd_max"} and edges["kd_max"]["value"] == 0.5
    kp = np.linspace(*SC.kp_range, 8001)[1:-1]
    inside = r.contains(kp, np.full(kp.size, 0.5 - 1e-7))
    assert edges["kd_max"]["share"] == pytest.approx(inside.mean(), abs=2e-3)
    # Kd = 0 is the physics (a pole at the origin), not the window: never reported
    assert "kd_min" not in edges
    # a window above the axes: its lower edges cut the region too
    lifted = dataclasses.replace(SC, kp_range=(0.5, 10.0), kd_range=(0.1, 0.5))
    got = {e["edge"] for e in sampled_region(lifted, res).details["window_edges_reached"]}
    assert {"kp_min", "kd_min", "kd_max"} <= got
    # the paper's window holds the whole region: no edge
    assert sampled_region(SC, res).details["window_edges_reached"] == []

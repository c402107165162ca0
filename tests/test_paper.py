"""Reproduction of the source paper's published numbers (`robustyaw paper`)."""

import json

import pytest

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.model.vehicle import Vehicle
from robustyaw.reproduction.paper import FIG12_T, FIG12_TAUS, FIG12_ZETA, member_region, reproduce


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """``robustyaw paper --out DIR --quiet`` run once through the CLI (``main``), with the
    exit status and what :func:`reproduce` returned to it."""
    import robustyaw.reproduction.paper as paper
    from robustyaw.cli import main

    out = tmp_path_factory.mktemp("paper")
    seen = []

    def spy(out_dir, **kw):
        seen.append(reproduce(out_dir, **kw))
        return seen[-1]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(paper, "reproduce", spy)
        rc = main(["paper", "--out", str(out), "--quiet"])
    assert len(seen) == 1
    return out, seen[0], rc


@pytest.fixture(scope="module")
def paper_out(paper_run):
    out, data, _ = paper_run
    return out, data


def test_paper_json_holds_every_number_with_published_value(paper_out):
    out, data = paper_out
    on_disk = json.loads((out / "paper.json").read_text())
    assert on_disk == json.loads(json.dumps(data))
    for key in ("sm_open_loop_roots", "sm_closed_loop_roots", "a_psidelta_at_0_3", "area_t0_6",
                "paper_gains_stable_t0_6", "simulation"):
        assert key in on_disk and f"{key}_published" in on_disk
    assert set(on_disk["area_t0_6"]) >= {"kp_max", "kd_max", "area"}
    assert set(on_disk["simulation"]) >= {"delta_min", "delta_max", "psi_final", "psi_rate_final"}
    assert len(on_disk["sm_open_loop_roots"]) == 6 and len(on_disk["sm_open_loop_roots"][0]) == 2


def test_paper_figures_written_as_png_and_svg(paper_out):
    out, data = paper_out
    names = data["figures"]
    assert any(n.startswith("fig14") and n.endswith(".png") for n in names)
    for n in names:
        assert (out / n).stat().st_size > 1000


def test_area_t0_6_matches_fig14_and_analytic_extent(paper_out):
    # Paper Fig. 14 (t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4): Kp up to about 340,
    # Kd up to about 22. Analytically the boundary Kp(w) = w^2 (1 - q4 w^2)/b peaks at 1/(4 q4 b)
    # and Kd(w) = w^2 (q3 - q5 w^2)/b at q3^2/(4 q5 b) (b = -a_psidelta(0.6)).
    _, data = paper_out
    b = -Vehicle.paper().a_psidelta(0.6)
    q5, q4, q3 = 0.001 * 0.02**2, 2 * 0.4 * 0.001 * 0.02 + 0.02**2, 0.001 + 2 * 0.4 * 0.02
    area = data["area_t0_6"]
    assert area["kp_max"] == pytest.approx(1 / (4 * q4 * b), rel=2e-3)
    assert area["kp_max"] == pytest.approx(340, rel=0.03)
    assert area["kd_max"] == pytest.approx(22, rel=0.05)
    # ANCHORS.md: stable area about 4,840 on this member
    assert area["area"] == pytest.approx(4840, rel=0.01)
    assert q3**2 / (4 * q5 * b) >= area["kd_max"]


def test_paper_gains_inside_t0_6_area(paper_out):
    # Paper section 6: Kp = 1.33, Kd = 0.2 chosen inside the area at t = 0.6 s.
    _, data = paper_out
    assert data["paper_gains_stable_t0_6"] is True
    p0, p1, p2 = characteristic_coefficients(0.001, 0.02, 0.4, Vehicle.paper().a_psidelta(0.6))
    assert hurwitz_stable(p0 + 1.33 * p1 + 0.2 * p2)


def test_simulated_delta_range_matches_published(paper_out):
    # Paper Fig. 16: delta in [-0.015, 0.081] rad.
    sim = paper_out[1]["simulation"]
    assert sim["delta_min"] == pytest.approx(-0.015, abs=0.002)
    assert sim["delta_max"] == pytest.approx(0.081, abs=0.002)


def test_areas_shrink_as_tau1_grows_and_tau2_shifts_them():
    # Paper section 5, Figs. 12-13: "the stability areas decrease as tau1 increases"; with
    # the other constant varied "the areas decrease less ... but are a little dislocated".
    # The reproduction finds both trends with tau1 and tau2 swapped (robustyaw.reproduction.paper's
    # FIG12_13_NOTE explains why we read the text as swapped): we assert what we find.
    v = Vehicle.paper()
    win = ((0.0, 400.0), (0.0, 150.0))
    r1 = [member_region(t, 0.01, FIG12_ZETA, FIG12_T, v, bounds=win) for t in FIG12_TAUS]
    r2 = [member_region(0.01, t, FIG12_ZETA, FIG12_T, v, bounds=win) for t in FIG12_TAUS]
    a1 = [r.area for r in r1]
    a2 = [r.area for r in r2]
    assert all(x > y for x, y in zip(a1, a1[1:], strict=False))   # shrink as tau1 grows
    assert all(x > y for x, y in zip(a2, a2[1:], strict=False))   # ... and as tau2 grows
    shrink1, shrink2 = 1 - a1[-1] / a1[0], 1 - a2[-1] / a2[0]
    assert 0.1 < shrink1 < 0.4 and shrink2 > 0.6
    # the tau1 family is dislocated: its Kd extent grows while its Kp extent shrinks
    assert r1[-1].max_k2 > r1[0].max_k2 and r1[-1].max_k1 < r1[0].max_k1


def test_cli_paper_command_writes_json(paper_run):
    out, _, rc = paper_run                     # the module's one run of `robustyaw paper`
    assert rc == 0
    assert json.loads((out / "paper.json").read_text())["paper_gains_stable_t0_6"] is True

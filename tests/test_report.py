"""Tests of the report (robustyaw.report) over a real study of the paper's scenario
(robustyaw.study, fast mode); test_report_user.py does the same for a user's box.

Reference numbers come from the source paper (section 3 roots, Fig. 14, section 6
simulation; docs/model.md) and from independent re-computations here (shapely on the
published polygons, eigenvalues of the witness member, the certified cells' own
``contains``). The study runs once per module and is rendered twice: the default report
(written to disk once: its PDF is the one the PDF tests read) and the ``full=True`` report
with a design study (a tolerance map).
"""

from __future__ import annotations

import copy
import dataclasses
import io
import json

import jsonschema
import numpy as np
import pytest
import shapely
from pypdf import PdfReader
from report_checks import (
    check_finite_burn_bound_is_never_below_the_monte_carlo_max,
    check_results_json_against_the_schema,
    check_status_words_follow_the_recommended_gains,
    check_witness_is_outside_the_certified_region_and_really_unstable,
    pdf_text,
)
from shapely.geometry import Polygon

from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.model.scenario import Scenario
from robustyaw.report import OUTPUT_FILES, render_report, results_schema
from robustyaw.report.answer import TV_ASYMPTOTIC, answer
from robustyaw.report.figures import MIN_FONT_PT, pdf_scale, render
from robustyaw.report.figures_answer import first_screen_figure
from robustyaw.study import run_study
from robustyaw.study.results import tv_cell_of
from robustyaw.study.witness import find_witness


@pytest.fixture(scope="module")
def paper_study():
    return run_study(Scenario.paper(), fast=True, strict=True)


@pytest.fixture(scope="module")
def paper_report(paper_study):
    return render_report(paper_study)


@pytest.fixture(scope="module")
def written(paper_report, tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "out"
    paper_report.write(out)
    return out


@pytest.fixture(scope="module")
def paper_pdf(written):
    """The report's PDF as :meth:`Report.write` wrote it (``paper_report.to_pdf()``)."""
    return (written / "report.pdf").read_bytes()


@pytest.fixture(scope="module")
def paper_pdf_pages(paper_pdf):
    """The text of every page of ``paper_pdf`` (extracted once)."""
    return pdf_text(paper_pdf)


@pytest.fixture(scope="module")
def full_report_with_sweep(paper_study, tmp_path_factory):
    """The study rendered with ``full=True`` and a finished design study (a 3 x 3 tolerance
    map from ``robustyaw sweep``): one rendering for the two tests that need one."""
    from robustyaw.sweep import load_study, run_sweep
    from robustyaw.sweep.results import load_sweep

    tmp = tmp_path_factory.mktemp("sweep")
    f = tmp / "study.toml"
    f.write_text('kind = "tolerance_map"\n[tolerance_map]\ngrid = [3, 3]\n'
                 'kp_range = [0.5, 30.0]\nkd_range = [0.1, 2.0]\ncells_per_task = 9\n'
                 'tol = 0.1\n')
    run_sweep(load_study(f), tmp / "sw", scheduler="none", quiet=True)
    return render_report(paper_study, full=True, sweep=load_sweep(tmp / "sw"))


def test_write_creates_exactly_the_three_files(written):
    assert sorted(p.name for p in written.iterdir()) == sorted(OUTPUT_FILES)


def test_results_json_validates_against_the_shipped_schema(paper_report):
    check_results_json_against_the_schema(paper_report)


def test_schema_rejects_numbers_as_strings(paper_report):
    data = json.loads(paper_report.to_json())
    data["region"]["certified"]["area_s"] = "63.7"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, results_schema())


def test_no_bulky_single_member_polygons_unless_full(paper_study, full_report_with_sweep):
    lean = paper_study.to_dict()
    full = paper_study.to_dict(full=True)
    assert all("polygons" not in a for a in lean["paper_reproduction"]["stability_areas"])
    assert all(a["polygons"] for a in full["paper_reproduction"]["stability_areas"])
    assert len(json.dumps(full)) > 2 * len(json.dumps(lean))
    rep = full_report_with_sweep       # render_report(paper_study, full=True, sweep=...)
    assert all(a["polygons"] for a in rep.data["paper_reproduction"]["stability_areas"])
    jsonschema.validate(rep.data, results_schema())


def test_certified_extents_agree_with_the_polygons_and_the_cells(paper_study):
    d = paper_study.to_dict()
    c = d["region"]["certified"]
    geom = shapely.union_all([Polygon(p) for p in c["polygons"]])
    # independent: shapely on the published rings (rounded to 6 significant digits)
    assert geom.area == pytest.approx(c["area_s"], rel=1e-5)
    x0, y0, x1, y1 = geom.bounds
    assert c["kp_extent"] == pytest.approx([x0, x1], rel=1e-5)
    assert c["kd_extent_s"] == pytest.approx([y0, y1], rel=1e-5)
    lo, hi = c["kp_interval_at_recommended_kd"]
    kp, kd = paper_study.recommended
    assert lo <= kp <= hi and x0 <= lo and hi <= x1
    cert = paper_study.region.certified
    inner = np.linspace(lo, hi, 50)
    assert cert.contains(inner, np.full(50, kd)).all()            # the cells' own test
    assert not cert.contains(hi + 1e-3 * (x1 - x0), kd)


def test_first_screen_in_the_dom_is_the_region_figure_and_the_recommended_gains(paper_report):
    html = paper_report.to_html()
    body = html[html.index("<body>"):]
    order = [body.index(s) for s in ('id="outcome"', 'id="region-figure"',
                                     'id="recommended-gains"', 'id="gain-ranges"',
                                     'id="evidence-legend"', 'id="contents"',
                                     '<section id="scenario"')]
    assert order == sorted(order)
    first = body[:body.index('id="region-figure"')]   # only the outcome's headline before
    assert "<table" not in first and first.count("<section") == 1
    # the paper reproduction comes near the end, after the analyses of the scenario
    keys = [s["key"] for s in paper_report.display["sections"]]
    assert keys[-1] == "paper_reproduction" and keys.index("region") < 3
    rows = {r["item"]: r for r in paper_report.display["answer"]["ranges"]}
    assert {"Kd extent", "certified area"} <= set(rows)
    assert any(k.startswith("Kp interval at Kd =") for k in rows)
    assert rows["Kd extent"]["value"].endswith(" s")


def test_paper_scenario_report_cites_docs_not_shared_files(paper_report, paper_pdf_pages):
    html = paper_report.to_html()
    assert "docs/citation.md" in html and "docs/model.md" in html
    pdf = " ".join(paper_pdf_pages)
    for bad in ("MODEL.md", "ANCHORS", "shared/"):
        assert bad not in html and bad not in pdf


def test_status_words_follow_the_recommended_gains(paper_report):
    check_status_words_follow_the_recommended_gains(paper_report)


def test_pdf_has_bookmarks_contents_and_no_heading_at_a_page_end(paper_report, paper_pdf,
                                                                 paper_pdf_pages):
    pdf = paper_pdf
    reader = PdfReader(io.BytesIO(pdf))
    titles = [o.title for o in reader.outline if not isinstance(o, list)]
    for n, s in enumerate(paper_report.display["sections"], start=1):
        assert f"{n}. {s['title']}" in titles
    heads = {f"{n}. {s['title']}" for n, s in enumerate(paper_report.display["sections"], 1)}
    pages = [[x.strip() for x in text.splitlines() if x.strip()
              and not x.strip().startswith("robustyaw report - page")]
             for text in paper_pdf_pages]
    # the first screen (outcome, recommendation card, requirement table) may take two pages
    contents = next(i for i, lines in enumerate(pages) if lines[0] == "Contents")
    assert contents in (1, 2) and len(pages[contents]) == len(heads) + 2
    for lines in pages:
        assert lines and lines[-1] not in heads


def test_figures_keep_fonts_readable_on_the_pdf_page(paper_study):
    d = paper_study.to_dict()
    sc = d["scenario"]
    fig = first_screen_figure("region", d["region"], (sc["kp_range"], sc["kd_range"]),
                              {"recommended": paper_study.recommended}, margin=0.1)
    render(fig, key="region", title="t", caption="c", evidence="e", dpi=40)
    scale = pdf_scale(*fig.get_size_inches())
    sizes = [t.get_fontsize() for t in fig.findobj(lambda o: hasattr(o, "get_fontsize"))
             if getattr(t, "get_text", lambda: "")()]
    assert min(sizes) * scale >= 7.0 and MIN_FONT_PT >= 7.0


def test_same_figure_set_in_html_and_pdf_and_the_pdf_figures_are_vector(paper_report,
                                                                       paper_pdf,
                                                                       paper_pdf_pages):
    html = paper_report.to_html()
    assert html.count('src="data:image/png;base64,') == len(paper_report.figures)
    pdf = paper_pdf
    reader = PdfReader(io.BytesIO(pdf))
    assert sum(len(p.images) for p in reader.pages) == 0   # no raster image at all
    text = " ".join(paper_pdf_pages)
    for i, f in enumerate(paper_report.figures, start=1):
        assert f"Figure {i}. {f.title}" in " ".join(text.split())
        assert f.pdf.startswith(b"%PDF-")
    # the figures' own text (axis labels) is in the document: they are drawn, not missing
    assert text.count("Kp (-)") >= 2


def test_figure_titles_never_repeat_a_word(paper_report):
    """A title reads as a phrase: no word twice in a row ("worst actuator (search)
    actuator", "actuator actuator" were printed once)."""
    import re

    titles = [f.title for f in paper_report.figures]
    assert any("worst actuator" in t for t in titles)
    for t in titles:
        words = re.findall(r"[A-Za-z]+", t.lower())
        assert all(a != b for a, b in zip(words, words[1:], strict=False)), t
        assert t.count("actuator") <= 1, t


def test_actuator_roots_match_the_paper_within_0_1_percent(paper_study):
    # Paper, section 3 (after eq. 9): agreement to about 0.03 % of |root| (docs/model.md)
    rows = paper_study.paper.roots
    assert len(rows) == 12 and max(r["rel_error"] for r in rows) < 1e-3


def test_fig14_area_matches_the_paper_and_the_grid_cross_check(paper_study):
    # Fig. 14: t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4 reaches Kp ~340, Kd ~22
    case = next(c for c in paper_study.paper.areas if c["figure"] == "Fig. 14")
    assert case["kp_max"] == pytest.approx(340.0, rel=0.02)
    assert case["kd_max_s"] == pytest.approx(22.0, rel=0.03)
    for c in paper_study.paper.areas:     # independent method: Hurwitz test on a grid
        assert c["grid_area_s"] == pytest.approx(c["area_s"], rel=0.03)


def test_paper_simulation_reproduces_the_published_engine_range(paper_study):
    # Paper, section 6 / Fig. 16: delta stays between -0.015 and 0.081 rad
    sim = paper_study.paper.simulation
    assert sim.delta_min == pytest.approx(-0.015, abs=0.002)
    assert sim.delta_max == pytest.approx(0.081, abs=0.002)


def test_witness_is_outside_the_certified_region_and_really_unstable(paper_study):
    check_witness_is_outside_the_certified_region_and_really_unstable(paper_study)


def test_find_witness_returns_none_when_the_window_is_stable():
    sc = Scenario.paper()
    assert find_witness(sc, np.linspace(1.2, 1.4, 3), np.linspace(0.18, 0.22, 3),
                        reference=(1.33, 0.2)) is None


def test_failed_rendering_leaves_no_partial_report(tmp_path, monkeypatch, paper_report):
    import robustyaw.report.pdf as pdf

    def broken(data, display, figures):
        raise OSError("disk full")

    monkeypatch.setattr(pdf, "render_pdf", broken)
    out = tmp_path / "out"
    with pytest.raises(OSError, match="disk full"):
        paper_report.write(out)
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_two_worker_processes_give_the_same_results(paper_study):
    skip = ("paper", "witness", "simulation")
    two = run_study(Scenario.paper(), fast=True, jobs=2, skip=skip)
    assert two.region.certified.area == paper_study.region.certified.area
    assert two.recommended == paper_study.recommended
    assert (two.time_varying["recommended"].verdict
            is paper_study.time_varying["recommended"].verdict)


def test_finite_burn_bound_is_never_below_the_monte_carlo_max(paper_report):
    check_finite_burn_bound_is_never_below_the_monte_carlo_max(paper_report)


def test_time_varying_cells_are_certified_inside_the_frozen_region(paper_study, paper_report):
    tvr = paper_study.time_varying_region
    d = paper_report.data["time_varying_region"]
    assert d["kind"] == "certified cells"
    assert d["n_cells"] == len(tvr.certificates)
    if not tvr.certificates:
        # the fast study's solve budget can be spent before a cell passes:
        # then the region must say so and show what is left, never claim a cell
        assert len(tvr.untested) + len(tvr.failed) > 0 and d["area_s"] == 0
        return
    assert d["verified"] and bool(tvr.verify_all())
    assert d["area_s"] <= d["frozen_area_s"]
    cells = np.asarray(d["cells"], float).reshape(-1, 4)
    area = float(np.sum((cells[:, 1] - cells[:, 0]) * (cells[:, 3] - cells[:, 2])))
    assert abs(area - d["area_s"]) < 1e-9
    # every cell corner and centre is frozen-time certified (a time-varying proof covers
    # the frozen members with a constant a)
    kp = np.concatenate([cells[:, 0], cells[:, 1], 0.5 * (cells[:, 0] + cells[:, 1])])
    kd = np.concatenate([cells[:, 2], cells[:, 3], 0.5 * (cells[:, 2] + cells[:, 3])])
    sc = Scenario.paper()
    corners = np.array(np.meshgrid(*sc.actuator_box, sc.a_range, indexing="ij")).reshape(4, -1)
    for k, dd in zip(kp, kd, strict=True):
        n = corners.shape[1]
        A = closed_loop_matrix(*corners, np.full(n, k), np.full(n, dd))
        assert np.linalg.eigvals(A).real.max() < 0, (k, dd)
    assert "union of cells proven by one LMI each" in paper_report.to_html()


def test_a_design_study_is_rendered_when_given(full_report_with_sweep):
    """A finished tolerance map (robustyaw sweep) becomes its own section with its figure;
    results.json keeps its summary and still validates against the schema."""
    rep = full_report_with_sweep
    keys = [s["key"] for s in rep.display["sections"]]
    assert "sweep" in keys and "sweep" in [fig.key for fig in rep.figures]
    data = json.loads(rep.to_json())
    jsonschema.validate(data, results_schema())
    assert isinstance(data["sweep"], dict) and data["sweep"]
    html = rep.to_html()
    assert "tolerance map" in html


def test_a_pair_inside_a_certified_time_varying_cell_is_certified_for_the_burn(paper_study):
    """The cell's one Lyapunov certificate covers every gain pair of the cell, so a pair
    inside it is certified for the burn even when the pair's own LMI test fails; the
    report must not say "not certified" beside a cell that proves it (it once did)."""
    tvr = paper_study.time_varying_region
    if tvr is None or not tvr.certificates:
        pytest.skip("the fast study's time-varying solve budget certified no cell")
    cert = tvr.certificates[0]
    centre = (0.5 * (cert.kp[0] + cert.kp[1]), 0.5 * (cert.kd[0] + cert.kd[1]))
    cell = tv_cell_of(tvr, centre)
    assert cell is not None and cell["verified"]
    kp0, kp1, kd0, kd1 = cell["cell"]
    assert kp0 <= centre[0] <= kp1 and kd0 <= centre[1] <= kd1
    # far outside every cell: none
    assert tv_cell_of(tvr, (1e3, 1e3)) is None
    # a tampered certificate (P negated) is not accepted as the pair's proof
    bad = dataclasses.replace(cert, Q0=-cert.Q0)
    assert not bad.verify()
    tampered = dataclasses.replace(tvr, certificates=(bad,))
    assert tv_cell_of(tampered, centre) is None
    # the answer rows follow the cell when the pair's own LMI did not certify the box
    d = copy.deepcopy(paper_study.to_dict())
    rec = next(p for p in d["gain_pairs"] if p["label"] == "recommended")
    d["recommended"] = {"kp": centre[0], "kd_s": centre[1]}
    rec.update(kp=centre[0], kd_s=centre[1], time_varying_cell=cell)
    rec["time_varying"] = {**rec["time_varying"], "certified": False,
                           "certified_fraction": 0.25, "verdict": "not certified"}
    row = next(r for r in answer(d)["recommended"] if r["item"] == TV_ASYMPTOTIC)
    assert row["evidence"] == "certified" and "inside the certified gain cell" in row["value"]
    rec["time_varying_cell"] = None
    row = next(r for r in answer(d)["recommended"] if r["item"] == TV_ASYMPTOTIC)
    assert row["evidence"] == "not certified" and "25 %" in row["value"]


def test_report_counts_only_cells_re_verified_in_ball_arithmetic(paper_study, paper_report):
    d = paper_study.to_dict()
    c = d["region"]["certified"]
    assert c["recheck"] == "rigorous" and c["dropped_by_recheck"] == 0
    # the cells the report draws pass the rigorous check again, independently of the run
    cert = paper_study.region.certified
    assert cert.cells.shape[0] == c["n_cells"] > 0
    report = cert.verify(rigorous=True)
    assert report and report.rigorous
    assert "ball arithmetic" in paper_report.to_html()


def test_actuator_map_of_the_recommended_gains_is_sound_by_eigenvalues(paper_study):
    """The (tau1, zeta) map: every point of a certified cell, with tau2 and a_psidelta
    anywhere in their ranges, is stable (eigenvalues, independent of the engine); the
    scenario's own box is covered, since the recommended gains are certified for it."""
    sc = paper_study.scenario
    d = paper_study.to_dict()
    a = d["actuator_map"]
    assert a["available"] and a["verified_rigorous"]
    assert (a["kp"], a["kd_s"]) == pytest.approx(paper_study.recommended)
    assert a["scenario_box_covered_share"] == pytest.approx(1.0)
    cells = np.asarray(a["cells"])
    rng = np.random.default_rng(11)
    c = cells[rng.integers(0, cells.shape[0], 500)]
    t1, z = rng.uniform(c[:, 0], c[:, 1]), rng.uniform(c[:, 2], c[:, 3])
    t2, b = rng.uniform(*sc.tau2, 500), rng.uniform(*sc.b_range, 500)
    A = closed_loop_matrix(t1, t2, z, -b, *paper_study.recommended)
    assert np.linalg.eigvals(A).real.max() < 0
    # a cell marked unstable holds a point that eigenvalues call unstable: its corners at
    # the slow end of tau1 (slow steering machines lose stability)
    if a["unstable_cells"]:
        u = np.asarray(a["unstable_cells"])
        k = int(np.argmax(u[:, 1]))
        worst = max(np.linalg.eigvals(closed_loop_matrix(u[k, 1], t2_, u[k, z_], -b_,
                                                         *paper_study.recommended)).real.max()
                    for t2_ in sc.tau2 for z_ in (2, 3) for b_ in sc.b_range)
        assert worst >= 0


def test_every_run_in_results_json_states_its_span_inside_the_burn(paper_report):
    """Issue 15: every simulation run, Monte Carlo, search and requirement check of
    results.json states its span, inside the burn window [0.3, 0.7] s of the paper's
    scenario; only the reproduction of the paper keeps the paper's 0-0.7 s set-up, labelled
    as the paper's."""
    d = paper_report.data
    t0, t1 = d["scenario"]["t"]
    inside = [run["t_span_s"] for run in d["simulations"]["runs"]]
    for p in d["gain_pairs"]:
        inside += [p["monte_carlo"]["t_span_s"], p["worst_case_search"]["t_span_s"],
                   p["requirements"]["t_span_s"]]
    inside.append(d["design"]["t_span_s"])
    assert inside and all(t0 <= a < b <= t1 for a, b in inside)
    sim = d["paper_reproduction"]["simulation"]
    assert sim["t_span_s"] == [0.0, 0.7] and "extrapolates" in sim["note"]
    # the first screen says which time-varying statement holds, and the requirements
    rows = {r["item"]: r for r in paper_report.display["answer"]["recommended"]}
    asym = rows[TV_ASYMPTOTIC]["value"]
    assert asym.startswith("stable for every a(t) within the rate bound, for all time: ")
    assert ("HOLDS" in asym) == (rows[TV_ASYMPTOTIC]["evidence"] == "certified")
    burn = rows["time-varying, finite burn"]["value"]
    assert burn.startswith("bounded peak |delta| over the burn window: ")
    assert "stated requirements" in rows


def test_figure_limits_come_from_the_scenarios_requirement_keys():
    """The required phase margin (Figure 'margins over the box') and the deflection-rate
    limit (Monte Carlo envelope) are drawn from the scenario's own keys in results.json;
    a phase margin of 0 removes the requirement, so no line is drawn."""
    from robustyaw.report.sections import _required_phase_margin
    from robustyaw.report.timedomain import _rate_limit

    d = Scenario.paper().to_dict()
    d["requirements"] = {"phase_margin_min_deg": 45.0, "delta_rate_limit_rad_per_s": 4.0}
    data = {"scenario": Scenario.from_dict(d).to_dict()}
    assert _required_phase_margin(data) == 45.0 and _rate_limit(data) == 4.0
    d["requirements"] = {"phase_margin_min_deg": 0.0}
    data = {"scenario": Scenario.from_dict(d).to_dict()}
    assert _required_phase_margin(data) is None and _rate_limit(data) is None
    assert _required_phase_margin({"scenario": Scenario.paper().to_dict()}) == 30.0


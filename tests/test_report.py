"""Tests of the robustness report (robustyaw.report): content of the HTML, PDF and JSON.

Reference numbers come from the source paper (section 3 roots, Fig. 14, section 6
simulation) and from shared/ANCHORS.md (single-member area at t = 0.6 s); the gain
region is replaced by a small fake with a known area so that the plumbing from
``to_dict()`` to every output is checked exactly, independently of the region module.
"""

from __future__ import annotations

import base64
import io
import json
import sys
import types
from dataclasses import dataclass

import markupsafe
import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from pypdf import PdfReader
from shapely.geometry import Polygon, box

from robustyaw.family.frozen import closed_loop_matrix
from robustyaw.model.scenario import Scenario
from robustyaw.report import OUTPUT_FILES, Report, build_report
from robustyaw.report.data import Evidence, fmt, jsonable
from robustyaw.report.timedomain import find_witness

# A fake gain region with a known geometry: certified = [1, 11] x [0.1, 1.1] (area 10),
# sampled = [0.5, 21] x [0.05, 1.6] (area 31.775).
CERT = box(1.0, 0.1, 11.0, 1.1)
SAMP = box(0.5, 0.05, 21.0, 1.6)


@dataclass(frozen=True)
class _Part:
    geometry: Polygon

    @property
    def area(self) -> float:
        return float(self.geometry.area)

    @property
    def polygons(self):
        return [np.asarray(self.geometry.exterior.coords)]

    def contains(self, kp, kd):
        return shapely.contains_xy(self.geometry, np.asarray(kp, float), np.asarray(kd, float))


@dataclass(frozen=True)
class _FakeRegion:
    sampled: _Part
    certified: _Part

    def to_dict(self):
        return {"method": "fake region for tests", "sampled": {"area": self.sampled.area},
                "certified": {"area": self.certified.area}}

    def plot(self, ax=None):
        for part, c, lab in ((self.sampled, "C1", "sampled"), (self.certified, "C2", "certified")):
            xy = part.polygons[0]
            ax.fill(xy[:, 0], xy[:, 1], color=c, alpha=0.3, label=lab)
        return ax


@dataclass(frozen=True)
class _FakeResolution:
    n_actuator: int = 5
    n_times: int = 17
    grid: tuple = (32, 32)
    max_depth: int = 4

    def to_dict(self):
        return {"n_actuator": self.n_actuator, "grid": list(self.grid)}


def _fake_region_module():
    mod = types.ModuleType("robustyaw.region.gain_region")
    mod.RegionResolution = _FakeResolution
    mod.robust_gain_region = lambda scenario, *, resolution=None, progress=None: _FakeRegion(
        _Part(SAMP), _Part(CERT))
    return mod


@pytest.fixture(scope="module")
def report() -> Report:
    """One fast report of the paper's scenario, with the fake region (design skipped)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(sys.modules, "robustyaw.region.gain_region", _fake_region_module())
        return build_report(Scenario.paper(), fast=True, strict=True, skip=("design",))


@pytest.fixture(scope="module")
def written(report, tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "out"
    report.write(out)
    return out


def _pdf_text(path) -> str:
    return "\n".join(p.extract_text() for p in PdfReader(str(path)).pages)


def test_write_creates_exactly_the_three_files(written):
    assert sorted(p.name for p in written.iterdir()) == sorted(OUTPUT_FILES)


def test_results_json_has_the_required_nested_keys(written):
    res = json.loads((written / "results.json").read_text())
    assert res["region"]["certified"]["area"] == pytest.approx(10.0)
    assert res["region"]["sampled"]["area"] == pytest.approx(20.5 * 1.55)
    poly = Polygon(res["region"]["certified"]["polygons"][0])
    assert poly.equals(CERT)
    assert res["paper_gains"]["kp"] == 1.33 and res["paper_gains"]["kd"] == 0.2
    assert "recommended_gains" in res and res["recommended_gains"] is None   # design skipped
    assert res["monte_carlo"]["delta_abs_max"] > 0.0
    mc = res["monte_carlo"]["runs"]["paper_gains"]
    assert res["monte_carlo"]["delta_abs_max"] == mc["delta_abs_max"]


def test_html_embeds_every_figure_as_a_data_uri(written, report):
    html = (written / "report.html").read_text()
    uris = html.count('src="data:image/png;base64,')
    assert uris == len(report.figures) == len(report.data["figures"]) >= 6
    # each embedded image is a real PNG
    for chunk in html.split('src="data:image/png;base64,')[1:]:
        png = base64.b64decode(chunk.split('"', 1)[0])
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert "http://" not in html.replace("http://www.w3.org", "") and "<link" not in html


def test_html_and_pdf_show_the_certified_area_from_results_json(written):
    res = json.loads((written / "results.json").read_text())
    area = fmt(res["region"]["certified"]["area"])
    html = (written / "report.html").read_text()
    assert area in html and fmt(res["region"]["sampled"]["area"]) in html
    assert area in _pdf_text(written / "report.pdf")


def test_key_findings_come_from_results_json_and_appear_in_both_documents(written):
    res = json.loads((written / "results.json").read_text())
    rows = {r[0]: r for r in res["key_findings"]["rows"]}
    area = rows["certified region area"]
    assert area[1] == fmt(res["region"]["certified"]["area"]) and area[2].startswith("CERTIFIED")
    assert rows["sampled region area"][2].startswith("SAMPLED EVIDENCE")
    assert rows["recommended gains"][2] == "NOT AVAILABLE"     # design skipped in this report
    html = (written / "report.html").read_text()
    pdf = " ".join(_pdf_text(written / "report.pdf").split())
    for item, value, _ in res["key_findings"]["rows"]:
        assert item in pdf and value.split(":")[0] in pdf
        assert str(markupsafe.escape(item)) in html


def test_pdf_holds_every_section_title_and_reference_numbers(written, report):
    text = " ".join(_pdf_text(written / "report.pdf").split())
    for s in report.data["sections"]:
        assert s["title"] in text
    assert "Reproducibility manifest" in text
    # Paper section 3: published closed-loop root -102.387 and our -102.359 (MODEL.md)
    assert "-102.387" in text and "-102.359" in text
    assert report.data["manifest"]["scenario_digest"][:16] in text


def test_certified_and_sampled_labels_are_explicit(report):
    region = next(s for s in report.data["sections"] if s["key"] == "region")
    assert region["evidence"] == "certified"
    cells = {r[0]: r[2] for r in region["tables"][0]["rows"]}
    assert cells["certified region area"].startswith("CERTIFIED")
    assert cells["sampled region area"].startswith("SAMPLED EVIDENCE")
    mc = next(s for s in report.data["sections"] if s["key"] == "monte_carlo")
    assert mc["evidence"] == Evidence.SAMPLED.value
    assert all(f["evidence"] for f in report.data["figures"])
    # a section is labelled certified only when its verdicts are proofs
    tv = next(s for s in report.data["sections"] if s["key"] == "time_varying")
    proved = all(r["certified"] for r in report.data["time_varying"].values()
                 if isinstance(r, dict))
    assert (tv["evidence"] == "certified") == proved
    ce = next(s for s in report.data["sections"] if s["key"] == "certificates")
    proved = all(r["certified_by_some_test"] for r in report.data["certificates"].values()
                 if isinstance(r, dict))
    assert (ce["evidence"] == "certified") == proved


def test_actuator_roots_match_the_paper_within_0_1_percent(report):
    # Paper, section 3 (after eq. 9); MODEL.md: agreement to about 0.03 % of |root|
    rows = report.data["actuator"]["roots"]
    assert len(rows) == 12
    assert max(r["rel_error"] for r in rows) < 1e-3


def test_fig14_area_matches_the_anchor_and_the_grid_cross_check(report):
    # shared/ANCHORS.md: t = 0.6 s, tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4, window
    # [0, 400] x [0, 25]: area about 4,840, Kp up to about 336.9, Kd up to about 21.6.
    case = next(c for c in report.data["stability_areas"]["cases"] if c["figure"] == "Fig. 14")
    assert case["area"] == pytest.approx(4840, rel=0.01)
    assert case["kp_max"] == pytest.approx(336.9, abs=1.0)
    assert case["kd_max"] == pytest.approx(21.6, abs=0.2)
    # independent method: Hurwitz test on a grid (81 x 81 in fast mode)
    for c in report.data["stability_areas"]["cases"]:
        assert c["grid_area"] == pytest.approx(c["area"], rel=0.03)


def test_simulation_reproduces_the_published_engine_range(report):
    # Paper, section 6 / Fig. 16: delta stays between -0.015 and 0.081 rad
    sim = report.data["simulation"]["paper_gains"]
    assert sim["delta_min"] == pytest.approx(-0.015, abs=0.002)
    assert sim["delta_max"] == pytest.approx(0.081, abs=0.002)


def test_witness_is_outside_the_certified_region_and_really_unstable(report):
    w = report.data["witness"]
    assert w["inside_certified_region"] is False
    # independent check of the member: eigenvalues of the closed-loop state matrix
    A = closed_loop_matrix(w["tau1"], w["tau2"], w["zeta"], w["a_psidelta"], w["kp"], w["kd"])
    assert np.linalg.eigvals(A).real.max() == pytest.approx(w["abscissa"], rel=1e-6)
    assert w["abscissa"] >= 1.0
    assert w["psi_growth"] > 10.0      # the frozen simulation diverges


def test_find_witness_returns_none_when_the_window_is_stable():
    # a small window around the paper's gains, which every member tolerates
    sc = Scenario.paper()
    assert find_witness(sc, np.linspace(1.2, 1.4, 3), np.linspace(0.18, 0.22, 3),
                        reference=(1.33, 0.2)) is None


def test_manifest_records_versions_seeds_and_digest(report):
    m = report.data["manifest"]
    assert m["versions"]["numpy"] == np.__version__
    assert m["scenario_digest"] == Scenario.paper().digest()
    assert m["seeds"]["monte_carlo"] == 0
    assert m["settings"]["fast"] is True
    assert set(m["step_times_s"]) >= {"region", "monte_carlo", "witness"}
    assert any(s.startswith("design:") for s in m["unavailable_sections"])


def test_skipped_and_failed_sections_say_not_available_without_numbers(monkeypatch):
    bad = types.ModuleType("robustyaw.region.gain_region")

    def boom(scenario, *, resolution=None, progress=None):
        raise RuntimeError("solver exploded")

    bad.RegionResolution = _FakeResolution
    bad.robust_gain_region = boom
    monkeypatch.setitem(sys.modules, "robustyaw.region.gain_region", bad)
    keep = ("scenario", "region")
    skip = tuple(k for k in ("actuator", "stability_areas", "design", "certificates",
                             "time_varying", "simulation", "monte_carlo", "witness")
                 if k not in keep)
    rep = build_report(Scenario.paper(), fast=True, skip=skip)
    reg = rep.data["region"]
    assert reg["available"] is False and "solver exploded" in reg["reason"]
    assert reg["certified"]["area"] is None and reg["certified"]["polygons"] is None
    assert rep.data["monte_carlo"]["delta_abs_max"] is None
    html = rep.to_html()
    assert "Not available:</strong> computation failed: RuntimeError: solver exploded" in html
    assert html.count("data:image/png") == 0 == len(rep.figures)
    with pytest.raises(RuntimeError, match="solver exploded"):
        build_report(Scenario.paper(), fast=True, skip=skip, strict=True)


def test_user_text_is_escaped_in_html_and_pdf(tmp_path):
    name = '<script>alert("x")</script> & <b>bold</b>'
    sc = Scenario.from_dict({**Scenario.paper().to_dict(), "name": name})
    skip = ("actuator", "stability_areas", "region", "design", "certificates",
            "time_varying", "simulation", "monte_carlo", "witness")
    rep = build_report(sc, fast=True, skip=skip)
    html = rep.to_html()
    assert "<script>" not in html and "<b>bold" not in html
    assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt; &amp; &lt;b&gt;bold&lt;/b&gt;" in html
    pdf = rep.to_pdf()
    text = " ".join(PdfReader(io.BytesIO(pdf)).pages[0].extract_text().split())
    assert '<script>alert("x")</script>' in text     # shown literally, not interpreted


def test_failed_rendering_leaves_no_partial_report(tmp_path, monkeypatch, report):
    import robustyaw.report.pdf as pdf

    def broken(data, figures):
        raise OSError("disk full")

    monkeypatch.setattr(pdf, "render_pdf", broken)
    out = tmp_path / "out"
    with pytest.raises(OSError, match="disk full"):
        report.write(out)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []      # the temporary directory is removed too


def test_build_report_rejects_bad_options():
    with pytest.raises(ValueError, match="`jobs`"):
        build_report(Scenario.paper(), jobs=0)
    with pytest.raises(ValueError, match="`skip`"):
        build_report(Scenario.paper(), skip=("nonsense",))


finite = st.floats(allow_nan=False, allow_infinity=False)
nested = st.recursive(
    st.one_of(st.none(), st.booleans(), finite, st.integers(-10**6, 10**6), st.text(max_size=5),
              st.floats().map(np.float64)),
    lambda ch: st.lists(ch, max_size=4) | st.dictionaries(st.text(max_size=4), ch, max_size=4)
    | st.tuples(ch, ch), max_leaves=20)


@settings(max_examples=60, deadline=None)
@given(nested)
def test_jsonable_always_gives_strict_json(x):
    text = json.dumps(jsonable(x), allow_nan=False)
    back = json.loads(text)
    if isinstance(x, float):
        assert back == x


def test_real_region_in_the_report_matches_the_anchor():
    # shared/ANCHORS.md, brute-force sampled robust region of the paper's problem:
    # area about 64.1, Kp up to about 50.4, Kd up to about 2.36; the certified region
    # lies inside it (glob_stab: 91 % on a 64 x 64 grid).
    pytest.importorskip("robustyaw.region.gain_region")
    skip = ("actuator", "stability_areas", "design", "certificates", "time_varying",
            "simulation", "monte_carlo")
    rep = build_report(Scenario.paper(), fast=True, strict=True, skip=skip)
    reg = rep.data["region"]
    assert reg["sampled"]["area"] == pytest.approx(64.1, rel=0.02)
    assert reg["sampled"]["max_kp"] == pytest.approx(50.4, rel=0.02)
    assert reg["sampled"]["max_kd"] == pytest.approx(2.36, rel=0.02)
    assert 0.85 * reg["sampled"]["area"] <= reg["certified"]["area"] <= reg["sampled"]["area"]
    cert = shapely.union_all([Polygon(p) for p in reg["certified"]["polygons"]])
    assert cert.area == pytest.approx(reg["certified"]["area"], rel=1e-6)
    assert rep.data["witness"]["inside_certified_region"] is False
    assert not cert.contains(shapely.Point(rep.data["witness"]["kp"], rep.data["witness"]["kd"]))
    html = rep.to_html()
    assert fmt(reg["certified"]["area"]) in html and html.count("data:image/png") == 2

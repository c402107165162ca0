"""The report's first screen in headless Chromium at 1400 x 900 (skipped without chromium).

For each outcome (the paper's scenario, another vehicle, a sliver of a region, nothing
certified) the report is rendered with the ``--fast`` settings and loaded with a small
script appended that records, after layout, the bounding boxes and text of the
first-screen blocks and the DOM order of the page's blocks; ``--dump-dom`` returns them.
The screenshot is checked for drawn data inside the figure.

Run as a script to refresh the stored screenshot::

    python tests/test_report_browser.py OUT/report.html reports/report-html.png
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
VIEWPORT = (1400, 900)
_BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

_PROBE = """
<script>
window.addEventListener("load", function () {
  var ids = ["outcome", "region-figure", "recommended-gains", "gain-ranges", "evidence-legend",
             "contents"];
  var out = {rects: {}, order: [], minFontPx: 1e9, text: {}};
  ids.forEach(function (id) {
    var e = document.getElementById(id);
    if (e) { var r = e.getBoundingClientRect();
             out.rects[id] = [r.left, r.top, r.right, r.bottom];
             out.text[id] = e.innerText; }
  });
  var img = document.querySelector("#region-figure img");
  if (img) { var r = img.getBoundingClientRect();
             out.image = [r.left, r.top, r.right, r.bottom, img.naturalWidth]; }
  out.answerText = document.getElementById("answer").innerText;
  document.querySelectorAll("[id]").forEach(function (e) { out.order.push(e.id); });
  document.querySelectorAll("#answer td, #answer figcaption, #evidence-legend").forEach(
    function (e) { out.minFontPx = Math.min(out.minFontPx,
                                            parseFloat(getComputedStyle(e).fontSize)); });
  var pre = document.createElement("pre");
  pre.id = "layout-probe";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def browser() -> str | None:
    """Path of a Chromium-like browser, or None."""
    for name in _BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(exe: str, *args: str) -> subprocess.CompletedProcess:
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--window-size={VIEWPORT[0]},{VIEWPORT[1]}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def screenshot(html: Path, png: Path) -> Path:
    """Screenshot of the first screen of ``html`` into ``png``."""
    exe = browser()
    if exe is None:
        raise RuntimeError("no chromium found")
    _run(exe, f"--screenshot={png}", html.resolve().as_uri())
    return png


def layout(html: Path) -> dict:
    """Bounding boxes and DOM order of the first-screen blocks, measured by the browser."""
    probe = html.with_name(html.stem + "-probe.html")
    text = html.read_text(encoding="utf-8")
    probe.write_text(text.replace("</body>", _PROBE + "</body>"), encoding="utf-8")
    exe = browser()
    if exe is None:
        raise RuntimeError("no chromium found")
    dom = _run(exe, "--virtual-time-budget=5000", "--dump-dom", probe.resolve().as_uri()).stdout
    start = dom.index('<pre id="layout-probe">') + len('<pre id="layout-probe">')
    raw = dom[start:dom.index("</pre>", start)]
    return json.loads(raw.replace("&quot;", '"').replace("&amp;", "&"))


#: The four outcomes a first screen must state (scenario, words its headline must hold).
_SLIVER = dict(tau1=(0.2, 1.0), tau2=(0.01, 0.03), zeta=(0.001, 0.4), t=(0.3, 0.7),
               kp_range=(0.0, 70.0), kd_range=(0.0, 3.0))
CASES = {
    "paper": (None, "Certified gain region"),
    "other vehicle": ("examples/scenarios/other_vehicle.toml", "Certified gain region"),
    "sliver": (dict(_SLIVER, name="nearly hopeless box"), "A thin certified region"),
    "nothing certified": (dict(_SLIVER, kp_range=(2.0, 70.0), name="hopeless window"),
                          "Nothing is certified"),
}
#: Words that mean a failure; a first screen that states a result never shows them.
FAILURE_WORDS = ("computation failed", "not available", "Error", "Traceback")


def _scenario(spec):
    from robustyaw.model.scenario import Scenario

    if spec is None:
        return Scenario.paper()
    if isinstance(spec, str):
        return Scenario.from_toml(ROOT / spec)
    return Scenario(**spec)


def _render(case: str, tmp_path_factory) -> Path:
    from robustyaw.report import render_report
    from robustyaw.study import run_study

    study = run_study(_scenario(CASES[case][0]), fast=True,
                      skip=("paper", "checks", "simulation", "actuator_map"))
    path = tmp_path_factory.mktemp("browser") / "report.html"
    path.write_text(render_report(study).to_html(), encoding="utf-8")
    return path


def _saturated_pixels(png: Path, rect) -> int:
    """Coloured (not grey) pixels of the screenshot inside ``rect``: data, not axes."""
    from PIL import Image

    im = Image.open(png).convert("RGB")
    left, top, right, bottom = (int(round(v)) for v in rect[:4])
    crop = np.asarray(im.crop((max(left, 0), max(top, 0), min(right, VIEWPORT[0]),
                               min(bottom, VIEWPORT[1]))), dtype=int)
    return int(((crop.max(axis=2) - crop.min(axis=2)) > 60).sum())


@pytest.mark.slow
@pytest.mark.skipif(browser() is None, reason="chromium is not installed")
@pytest.mark.parametrize("case", list(CASES))
def test_first_screen_states_the_outcome_with_a_figure_and_no_failure(case, tmp_path_factory):
    html_file = _render(case, tmp_path_factory)
    png = screenshot(html_file, html_file.with_suffix(".png"))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    width = int.from_bytes(png.read_bytes()[16:20], "big")
    height = int.from_bytes(png.read_bytes()[20:24], "big")
    assert (width, height) == VIEWPORT
    got = layout(html_file)
    rects = got["rects"]
    # the outcome, the figure and the recommendation card start on the first screen
    for key in ("outcome", "region-figure", "recommended-gains"):
        left, top, right, bottom = rects[key]
        assert 0 <= top < VIEWPORT[1] and right <= VIEWPORT[0], (key, rects[key])
    left, top, right, bottom = rects["outcome"]
    assert bottom <= VIEWPORT[1]
    assert CASES[case][1] in got["text"]["outcome"], got["text"]["outcome"]
    for word in FAILURE_WORDS:
        assert word not in got["answerText"], (word, got["answerText"])
    # the figure is drawn and holds data (coloured regions or marks), on screen
    assert got["image"][4] > 0
    visible = [got["image"][0], got["image"][1], got["image"][2],
               min(got["image"][3], VIEWPORT[1])]
    assert _saturated_pixels(png, visible) >= 100
    order = [i for i in got["order"] if i in ("outcome", "region-figure", "recommended-gains",
                                              "gain-ranges", "contents", "scenario", "region")]
    assert order[:3] == ["outcome", "region-figure", "recommended-gains"]
    assert got["minFontPx"] >= 12.0       # about 9 pt: readable


if __name__ == "__main__":  # pragma: no cover
    print(screenshot(Path(sys.argv[1]), Path(sys.argv[2])))

"""The report's first screen in headless Chromium at 1400 x 900 (skipped without chromium).

The page is loaded with a small script appended that records, after layout, the
bounding boxes of the first-screen blocks and the DOM order of the page's top-level
blocks; ``--dump-dom`` returns them. A screenshot is taken as well.

Run as a script to refresh the stored screenshot::

    python tests/test_report_browser.py OUT/report.html reports/report-html.png
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

VIEWPORT = (1400, 900)
_BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

_PROBE = """
<script>
window.addEventListener("load", function () {
  var ids = ["region-figure", "recommended-gains", "gain-ranges", "evidence-legend",
             "contents"];
  var out = {rects: {}, order: [], minFontPx: 1e9};
  ids.forEach(function (id) {
    var e = document.getElementById(id);
    if (e) { var r = e.getBoundingClientRect();
             out.rects[id] = [r.left, r.top, r.right, r.bottom]; }
  });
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


@pytest.fixture(scope="module")
def html_file(tmp_path_factory):
    from robustyaw.model.scenario import Scenario
    from robustyaw.report import render_report
    from robustyaw.study import run_study

    sc = Scenario(tau1=(0.002, 0.02), tau2=(0.01, 0.03), zeta=(0.45, 0.6), t=(0.35, 0.65),
                  kp_range=(0.0, 40.0), kd_range=(0.0, 2.5), name="user box")
    study = run_study(sc, fast=True, skip=("paper", "witness", "checks", "time_varying",
                                           "finite_burn", "time_varying_region", "simulation"))
    path = tmp_path_factory.mktemp("browser") / "report.html"
    path.write_text(render_report(study).to_html(), encoding="utf-8")
    return path


@pytest.mark.skipif(browser() is None, reason="chromium is not installed")
def test_first_screen_shows_the_region_figure_and_the_recommended_gains(html_file):
    png = screenshot(html_file, html_file.with_suffix(".png"))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    width = int.from_bytes(png.read_bytes()[16:20], "big")
    height = int.from_bytes(png.read_bytes()[20:24], "big")
    assert (width, height) == VIEWPORT
    got = layout(html_file)
    rects = got["rects"]
    for key in ("region-figure", "recommended-gains", "gain-ranges", "evidence-legend"):
        left, top, right, bottom = rects[key]
        assert 0 <= top and bottom <= VIEWPORT[1] and right <= VIEWPORT[0], (key, rects[key])
    # the region figure and the recommended gains come before anything else in the DOM
    order = [i for i in got["order"] if i in ("region-figure", "recommended-gains",
                                              "gain-ranges", "contents", "scenario", "region")]
    assert order[:2] == ["region-figure", "recommended-gains"]
    assert got["minFontPx"] >= 12.0       # about 9 pt: readable


if __name__ == "__main__":  # pragma: no cover
    print(screenshot(Path(sys.argv[1]), Path(sys.argv[2])))

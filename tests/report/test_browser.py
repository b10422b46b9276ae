"""The demo report as a reader sees it, in headless Chromium: every image loads, every section
anchor resolves, no table is wider than the page, and the run keeps a screenshot.

The demo runs once, in its ``tiny`` mode: the real code of every stage but the spring study
(a minute of FEA, tested in ``tests/spring/test_demo.py``), on a 4-subject cohort with
2-epoch networks.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from anklegait.demo import TINY_OURS, DemoConfig, DemoResult, run_demo
from anklegait.report import Report
from anklegait.report.browser import PageCheck, check_page, find_browser

pytestmark = pytest.mark.skipif(
    find_browser() is None, reason="Chromium not installed (Debian: apt-get install chromium)"
)


def test_the_tiny_demo_report(tmp_path: Path) -> None:
    """One demo run (the slow part), every check on it: one test so it runs once under
    xdist too."""
    out = tmp_path / "report"
    result = run_demo(
        DemoConfig(out=out, real_data=None, spring=False, backend="serial", tiny=True)
    )
    _gait_recognition_ran(result)
    page = check_page(result.index)
    assert page is not None
    html = result.index.read_text()
    _images_load(result, page)
    assert len(page.anchors) == html.count("<h2 id=") >= 4
    assert len(page.tables) == html.count("<table>") >= 4
    assert page.problems() == []  # no broken image, dead anchor or table wider than the page
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", html)
    assert len(captions) == html.count("<img ") and all("Look for" in c for c in captions)
    _screenshot_kept(result)


def _gait_recognition_ran(result: DemoResult) -> None:
    """Every estimator on held-out subjects of the tiny cohort, and the saved model."""
    out = result.results["models"]
    assert out["protocol"]["folds"] == 4  # one per subject of the 4-subject cohort (max 5)
    assert out["protocol"]["ours_params"] == TINY_OURS
    assert {"ours (default)", "paper network", "oracle (true phase+speed)"} <= set(out["rmse"])
    assert out["personalized_last60"]["phase_pct"] is not None
    assert (Path(out["model_dir"]) / "weights.safetensors").exists()
    assert set(result.timings_s) == {
        "synthetic cohort",
        "real recordings",
        "gait recognition",
        "streaming runtime",
        "board export (M4F)",
        "prosthesis simulation",
        "hardware loop (simulated devices)",
    }


def _images_load(result: DemoResult, page: PageCheck) -> None:
    pngs = {p.name for p in result.index.parent.glob("*.png")} - {"screenshot.png"}
    assert {"gait_ours_fig5.png", "gait_ours_errors.png", "data_synthetic_phase.png"} <= pngs
    assert {str(i["src"]) for i in page.images} == pngs
    assert all(i["ok"] and int(str(i["width"])) > 100 for i in page.images), page.images


def _screenshot_kept(result: DemoResult) -> None:
    shot = result.index.parent / "screenshot.png"
    assert result.results["screenshot"] == str(shot)
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 1280  # the rendered page width (px)


def test_the_check_finds_broken_pages(tmp_path: Path) -> None:
    report = Report(tmp_path)
    sec = report.section("broken")
    sec.figure("missing.png", "an image that is not there")
    sec.raw('<a href="#nowhere">dead link</a>')
    sec.table(["words"], [[" ".join(["word"] * 2000)]])  # long text wraps: fits
    sec.table(["number"], [[10**1000 // 3]])  # a 1000-digit number does not wrap
    check = check_page(report.write())
    assert check is not None
    problems = check.problems()
    assert "image missing.png did not load" in problems
    assert "anchor #nowhere has no target" in problems
    assert [p.split(" is ")[0] for p in problems if p.startswith("table")] == ["table 1"]

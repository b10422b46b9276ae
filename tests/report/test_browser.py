"""The demo report as a reader sees it, in headless Chromium: every image loads, every section
anchor resolves, no table is wider than the page, and the run keeps a screenshot.

The demo runs once (module fixture) in its ``tiny`` mode: the real code of every stage but
the spring study (a minute of FEA, tested in ``tests/spring/test_demo.py``), on a 4-subject
cohort with 2-epoch networks.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from anklegait.demo import DemoConfig, DemoResult, run_demo
from anklegait.report import Report
from anklegait.report.browser import PageCheck, check_page, find_browser

pytestmark = pytest.mark.skipif(
    find_browser() is None, reason="Chromium not installed (Debian: apt-get install chromium)"
)


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> DemoResult:
    out = tmp_path_factory.mktemp("demo") / "report"
    cfg = DemoConfig(out=out, real_data=None, spring=False, backend="serial", tiny=True)
    return run_demo(cfg)


@pytest.fixture(scope="module")
def page(demo_run: DemoResult) -> PageCheck:
    check = check_page(demo_run.index)
    assert check is not None
    return check


def test_every_image_loads(demo_run: DemoResult, page: PageCheck) -> None:
    pngs = {p.name for p in demo_run.index.parent.glob("*.png")} - {"screenshot.png"}
    assert {str(i["src"]) for i in page.images} == pngs and len(pngs) >= 3
    assert all(i["ok"] and int(str(i["width"])) > 100 for i in page.images), page.images


def test_every_anchor_resolves_and_tables_fit(demo_run: DemoResult, page: PageCheck) -> None:
    html = demo_run.index.read_text()
    assert len(page.anchors) == html.count("<h2 id=") >= 4
    assert len(page.tables) == html.count("<table>") >= 4
    assert page.problems() == []


def test_every_figure_says_what_to_look_for(demo_run: DemoResult) -> None:
    html = demo_run.index.read_text()
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", html)
    assert len(captions) == html.count("<img ") and all("Look for" in c for c in captions)


def test_the_run_keeps_a_screenshot(demo_run: DemoResult) -> None:
    shot = demo_run.index.parent / "screenshot.png"
    assert demo_run.results["screenshot"] == str(shot)
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 1280  # the rendered page width (px)


def test_the_check_finds_broken_pages(tmp_path: Path) -> None:
    report = Report(tmp_path)
    sec = report.section("broken")
    sec.figure("missing.png", "an image that is not there")
    sec.raw('<a href="#nowhere">dead link</a>')
    sec.table([f"column {i}" for i in range(3)], [["x" * 4000, "y", "z"]])
    sec.raw('<table><tr><td style="white-space:nowrap">' + "w" * 3000 + "</td></tr></table>")
    check = check_page(report.write())
    assert check is not None
    problems = check.problems()
    assert "image missing.png did not load" in problems
    assert "anchor #nowhere has no target" in problems
    assert [p for p in problems if p.startswith("table 1 is")], problems

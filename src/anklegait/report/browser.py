"""The report in a real browser: headless Chromium renders ``index.html`` for a screenshot and
for a check of what a reader would see (broken images, dead anchors, tables wider than the
page). Chromium is optional (Debian's ``chromium`` package); without it both return None.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

#: Executable names tried in order.
BROWSERS: tuple[str, ...] = ("chromium", "chromium-browser", "google-chrome", "chrome")
#: Page width (CSS px) the report is rendered at; a table wider than the body overflows.
WINDOW_PX: tuple[int, int] = (1280, 2400)
TIMEOUT_S = 60.0

_FLAGS: tuple[str, ...] = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--hide-scrollbars",
    "--allow-file-access-from-files",
    "--virtual-time-budget=10000",
)

#: Run after load; writes its findings as JSON into <pre id="anklegait-check">.
_CHECK_JS = """
<script>
window.addEventListener('load', function () {
  var out = {images: [], anchors: [], tables: []};
  var limit = document.body.clientWidth;
  document.querySelectorAll('img').forEach(function (im) {
    out.images.push({src: im.getAttribute('src'), ok: im.complete && im.naturalWidth > 0,
                     width: im.naturalWidth});
  });
  document.querySelectorAll('a[href^="#"]').forEach(function (a) {
    var id = a.getAttribute('href').slice(1);
    out.anchors.push({href: '#' + id, ok: document.getElementById(id) !== null});
  });
  document.querySelectorAll('table').forEach(function (t, i) {
    var w = t.getBoundingClientRect().width;
    out.tables.push({index: i, width: w, page: limit, ok: w <= limit + 0.5});
  });
  var pre = document.createElement('pre');
  pre.id = 'anklegait-check';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


@dataclass(frozen=True)
class PageCheck:
    """What Chromium found on the page: per image, anchor and table, whether it is fine."""

    images: list[dict[str, object]]
    anchors: list[dict[str, object]]
    tables: list[dict[str, object]]

    def problems(self) -> list[str]:
        """One line per broken image, dead anchor or overflowing table."""
        bad = [f"image {i['src']} did not load" for i in self.images if not i["ok"]]
        bad += [f"anchor {a['href']} has no target" for a in self.anchors if not a["ok"]]
        bad += [
            f"table {t['index']} is {t['width']:.0f} px wide on a {t['page']:.0f} px page"
            for t in self.tables
            if not t["ok"]
        ]
        return bad


def find_browser() -> str | None:
    """Path of a Chromium-like executable, or None."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(args: list[str]) -> subprocess.CompletedProcess[str] | None:
    browser = find_browser()
    if browser is None:
        return None
    size = f"--window-size={WINDOW_PX[0]},{WINDOW_PX[1]}"
    with tempfile.TemporaryDirectory(prefix="anklegait-chromium-") as profile:
        cmd = [browser, *_FLAGS, size, f"--user-data-dir={profile}", *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, check=False)


def screenshot(index: Path, out: Path) -> Path | None:
    """Save a PNG of the top of the rendered ``index`` to ``out``; None without Chromium or
    when it fails (the report itself is unaffected)."""
    out = Path(out).resolve()
    try:
        proc = _run([f"--screenshot={out}", Path(index).resolve().as_uri()])
    except (OSError, subprocess.TimeoutExpired):
        return None
    if proc is None or not out.exists():
        return None
    return out


def check_page(index: Path) -> PageCheck | None:
    """Render a copy of ``index`` (same folder, so images resolve) with a checking script;
    None without Chromium. Raises RuntimeError when Chromium runs but reports nothing."""
    index = Path(index).resolve()
    page = index.read_text(encoding="utf-8").replace("</body>", _CHECK_JS + "</body>")
    probe = index.with_name(f".check-{index.name}")
    probe.write_text(page, encoding="utf-8")
    try:
        proc = _run(["--dump-dom", probe.as_uri()])
    finally:
        probe.unlink(missing_ok=True)
    if proc is None:
        return None
    found = re.search(r'<pre id="anklegait-check">(.*?)</pre>', proc.stdout, re.S)
    if not found:
        raise RuntimeError(f"chromium gave no check result: {proc.stderr[-500:]}")
    data = json.loads(html.unescape(found.group(1)))
    return PageCheck(data["images"], data["anchors"], data["tables"])

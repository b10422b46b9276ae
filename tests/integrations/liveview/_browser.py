"""Headless Chromium holding a page open, with a screenshot over its DevTools protocol."""

from __future__ import annotations

import base64
import json
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from types import TracebackType

from anklegait.report.browser import find_browser


class OpenPage:
    """``with OpenPage(url) as page: ...; page.screenshot(path)``: Chromium keeps the page
    (its websocket, its drawing) live until the block ends."""

    def __init__(self, url: str, size: tuple[int, int] = (1280, 1000)) -> None:
        self.url, self.size = url, size
        self._profile = tempfile.TemporaryDirectory(prefix="anklegait-liveview-")
        self._proc: subprocess.Popen[bytes] | None = None

    def __enter__(self) -> OpenPage:
        browser = find_browser()
        assert browser is not None
        self._proc = subprocess.Popen(
            [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
             f"--window-size={self.size[0]},{self.size[1]}", "--remote-debugging-port=0",
             f"--user-data-dir={self._profile.name}", self.url],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        return self

    def _devtools_port(self, timeout_s: float = 20.0) -> int:
        marker = Path(self._profile.name) / "DevToolsActivePort"
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if marker.exists() and marker.read_text().strip():
                return int(marker.read_text().split()[0])
            time.sleep(0.1)
        raise RuntimeError("chromium opened no DevTools port")

    def screenshot(self, out: Path) -> Path:
        """A PNG of the page as it is now."""
        from websockets.sync.client import connect

        port = self._devtools_port()
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
            pages = [p for p in json.loads(r.read()) if p.get("type") == "page"]
        with connect(pages[0]["webSocketDebuggerUrl"], max_size=2**26) as ws:
            ws.send(json.dumps({"id": 1, "method": "Page.captureScreenshot"}))
            while True:
                msg = json.loads(ws.recv(timeout=20))
                if msg.get("id") == 1:
                    break
        out.write_bytes(base64.b64decode(msg["result"]["data"]))
        return out

    def __exit__(
        self, et: type[BaseException] | None, e: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._proc is not None:
            self._proc.terminate()
            try:
                self._proc.wait(10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait(5)
        self._profile.cleanup()

"""``LiveView``: the live web page of a running loop, as a context manager.

    with LiveView(port=8765) as view:
        print(view.url)
        run_session(cfg, est, on_tick=view.on_tick)

``on_tick`` only writes a row into shared memory; the web server (starlette + uvicorn, the
``view`` extra) runs in a spawned process, so serving pages and websockets never takes the
loop's interpreter lock.
"""

from __future__ import annotations

import json
import subprocess
import sys
import urllib.request
from typing import Any

from anklegait._extras import require
from anklegait.errors import AnkleGaitError
from anklegait.hardware.loop import TickView
from anklegait.integrations.liveview.feed import RING_ROWS, TickFeed

#: The extra that brings the web server.
VIEW_EXTRA = "view"
START_TIMEOUT_S = 30.0


class LiveView:
    """Serves the page at ``http://host:port/`` while open (``port=0``: any free port)."""

    def __init__(
        self,
        *,
        host: str = "127.0.0.1",
        port: int = 8765,
        push_hz: float = 30.0,
        title: str = "anklegait run",
        ring_rows: int = RING_ROWS,
    ) -> None:
        if not 0 <= port <= 65535:
            raise AnkleGaitError(f"--port: {port} is not a TCP port (0-65535)")
        if not 20.0 <= push_hz <= 100.0:
            raise AnkleGaitError(f"LiveView.push_hz: {push_hz} Hz is outside 20-100")
        self.host, self.port, self.push_hz, self.title = host, port, push_hz, title
        self.ring_rows = ring_rows
        self.feed: TickFeed | None = None
        self._proc: Any = None
        self.port_: int | None = None

    # --- lifecycle ---------------------------------------------------------------------------
    def start(self) -> LiveView:
        """Create the feed, start the server process, wait until it listens."""
        require("starlette", VIEW_EXTRA)
        require("uvicorn", VIEW_EXTRA)
        require("websockets", VIEW_EXTRA)
        self.feed = TickFeed(self.ring_rows)
        spec = self.feed.spec
        args = [
            spec.name,
            str(spec.rows),
            str(spec.writer_pid),
            self.host,
            str(self.port),
            str(self.push_hz),
        ]
        # a process of its own (not a fork of the loop's threads, not multiprocessing's
        # spawn, which re-imports the user's main script)
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "anklegait.integrations.liveview.server", *args, self.title],
            stdout=subprocess.PIPE,
            text=True,
        )
        line = self._first_line()
        try:
            reply = json.loads(line)
        except ValueError:
            reply = {"error": f"the server said {line!r}"}
        if "port" not in reply:
            self.stop()
            raise AnkleGaitError(
                f"live view: cannot serve on {self.host}:{self.port}: {reply.get('error')}"
            )
        self.port_ = int(reply["port"])
        return self

    def _first_line(self) -> str:
        """The server's first stdout line (its port), or a clear error after the timeout."""
        import selectors

        assert self._proc is not None and self._proc.stdout is not None
        sel = selectors.DefaultSelector()
        sel.register(self._proc.stdout, selectors.EVENT_READ)
        ready = sel.select(START_TIMEOUT_S)
        sel.close()
        if not ready:
            self.stop()
            raise AnkleGaitError(f"live view: the server did not start in {START_TIMEOUT_S} s")
        return self._proc.stdout.readline().strip() or '{"error": "the server exited"}'

    def stop(self) -> None:
        """Stop the server (SIGTERM, then kill) and remove the feed."""
        if self._proc is not None:
            self._proc.terminate()
            try:
                self._proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait(2.0)
            if self._proc.stdout is not None:
                self._proc.stdout.close()
            self._proc = None
        if self.feed is not None:
            self.feed.close()
            self.feed = None

    def __enter__(self) -> LiveView:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- use ---------------------------------------------------------------------------------
    def on_tick(self, v: TickView) -> None:
        """The loop's callback: one row into the feed."""
        if self.feed is not None:
            self.feed.on_tick(v)

    @property
    def url(self) -> str:
        """The page's address."""
        if self.port_ is None:
            raise AnkleGaitError("live view: not started")
        return f"http://{self.host}:{self.port_}/"

    def acks(self) -> list[dict[str, Any]]:
        """The page's reports so far (``GET /acks``)."""
        with urllib.request.urlopen(self.url + "acks", timeout=5.0) as r:
            data: list[dict[str, Any]] = json.loads(r.read())
        return data

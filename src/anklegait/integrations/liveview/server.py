"""The live view's web server (starlette + uvicorn), run in its own process.

``GET /`` is the page; ``/ws`` a websocket that pushes the ticks the loop wrote since the
last push (``push_hz`` times a second, every tick in order) and takes the page's reports
(what it drew, when it showed a fault); ``GET /meta`` the columns and code names;
``GET /acks`` the page's reports, each stamped with the server's monotonic clock (the same
clock the loop stamps its rows with, so a test can time a fault from the loop to the page).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import time
from importlib import resources
from typing import Any

from anklegait.integrations.liveview.feed import (
    COLUMNS,
    FeedReader,
    FeedSpec,
    code_names,
    rows_to_json,
)

#: Rows sent at most per push (a client that fell behind gets the newest ones).
MAX_ROWS_PER_PUSH = 400
#: Page reports kept for ``/acks``.
MAX_ACKS = 10_000
#: The server's niceness (Linux): below the loop and the devices' process in the scheduler.
VIEW_NICENESS = 10


def page_html() -> str:
    """The page (one file, no external scripts: the leg's computer may be offline)."""
    return resources.files(__package__).joinpath("page.html").read_text(encoding="utf-8")


def meta(push_hz: float, title: str) -> dict[str, Any]:
    """What the page needs before the first row."""
    return {
        "type": "meta",
        "columns": list(COLUMNS),
        "codes": code_names(),
        "push_hz": push_hz,
        "title": title,
    }


def make_app(spec: FeedSpec, push_hz: float = 30.0, title: str = "anklegait run") -> Any:
    """The starlette app reading the feed ``spec``."""
    from starlette.applications import Starlette
    from starlette.responses import HTMLResponse, JSONResponse
    from starlette.routing import Route, WebSocketRoute
    from starlette.websockets import WebSocket, WebSocketDisconnect

    acks: list[dict[str, Any]] = []
    html = page_html()

    async def index(request: Any) -> HTMLResponse:
        return HTMLResponse(html)

    async def meta_route(request: Any) -> JSONResponse:
        return JSONResponse(meta(push_hz, title))

    async def acks_route(request: Any) -> JSONResponse:
        return JSONResponse(acks)

    async def receive(ws: WebSocket) -> None:
        while True:
            text = await ws.receive_text()
            try:
                msg = json.loads(text)
            except ValueError:
                continue  # a page's bad report never stops the view
            if isinstance(msg, dict) and len(acks) < MAX_ACKS:
                msg["recv_s"] = time.monotonic()
                acks.append(msg)

    async def stream(ws: WebSocket) -> None:
        await ws.accept()
        reader = FeedReader(spec)
        reader.next = max(0, reader.written - MAX_ROWS_PER_PUSH)  # a late page: recent rows
        rx = asyncio.create_task(receive(ws))
        try:
            await ws.send_text(json.dumps(meta(push_hz, title)))
            period, due = 1.0 / push_hz, time.monotonic()
            while not rx.done():
                rows = reader.read(limit=MAX_ROWS_PER_PUSH)
                if len(rows):
                    msg = {"type": "ticks", "rows": rows_to_json(rows), "skipped": reader.skipped}
                    await ws.send_text(json.dumps(msg, allow_nan=False))
                due = max(due + period, time.monotonic() - period)  # a fixed rate, no burst
                await asyncio.sleep(max(0.0, due - time.monotonic()))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            rx.cancel()
            reader.close()

    routes = [
        Route("/", index),
        Route("/meta", meta_route),
        Route("/acks", acks_route),
        WebSocketRoute("/ws", stream),
    ]
    return Starlette(routes=routes)


def serve(spec: FeedSpec, host: str, port: int, push_hz: float, title: str) -> None:
    """Bind, print the port (or the error) as one JSON line for the parent, serve until
    SIGTERM."""
    import signal
    import socket

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C stops the loop; the loop stops us
    with contextlib.suppress(OSError):  # the view yields the CPU to the loop and the devices
        os.nice(VIEW_NICENESS)
    try:
        import uvicorn

        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(16)
        app = make_app(spec, push_hz, title)
        config = uvicorn.Config(app, log_level="warning", timeout_graceful_shutdown=1, ws="auto")
        server = uvicorn.Server(config)
    except Exception as exc:  # reported to the parent, which raises it with the port named
        print(json.dumps({"error": f"{type(exc).__name__}: {exc}"}), flush=True)
        return
    print(json.dumps({"port": sock.getsockname()[1]}), flush=True)
    server.run(sockets=[sock])


def main(argv: list[str] | None = None) -> None:
    """``python -m anklegait.integrations.liveview.server FEED ROWS PID HOST PORT HZ TITLE``
    (started by :class:`~anklegait.integrations.liveview.view.LiveView`)."""
    import sys

    a = sys.argv[1:] if argv is None else argv
    serve(FeedSpec(a[0], int(a[1]), int(a[2])), a[3], int(a[4]), float(a[5]), a[6])


if __name__ == "__main__":
    main()

"""The live view's server, from a websocket client: every tick in order at >= 20 pushes a
second, a fault on the client within 200 ms of the loop writing it, clear errors for a port
in use and a missing extra."""

from __future__ import annotations

import json
import socket
import sys
import threading
import time
import urllib.request
from collections.abc import Iterator

import numpy as np
import pytest

from anklegait._extras import MissingExtraError
from anklegait.errors import AnkleGaitError
from anklegait.hardware.loop import TickView
from anklegait.integrations.liveview import LiveView
from anklegait.integrations.liveview.feed import COLUMNS, FeedReader

ws_client = pytest.importorskip("websockets.sync.client", reason="the 'view' extra")
T, STATE, PUB = (COLUMNS.index(c) for c in ("t_s", "state", "published_s"))
FAULT_TICK = 150


@pytest.fixture(scope="module")
def view() -> Iterator[LiveView]:
    with LiveView(port=0) as v:
        yield v


def _feed(view: LiveView, n: int, stop: threading.Event) -> None:
    """A 100 Hz loop's ticks; from FAULT_TICK on the supervisor holds the ankle (imu-stale)."""
    t0 = time.monotonic()
    for k in range(n):
        if stop.is_set():
            return
        v = TickView(t_s=k * 0.01, measured_deg=10 * np.sin(k / 20), desired_deg=0.0)
        if k >= FAULT_TICK:
            v.state, v.reason = "safe", "imu-stale"
        view.on_tick(v)
        time.sleep(max(0.0, t0 + (k + 1) * 0.01 - time.monotonic()))


def test_every_tick_arrives_in_order_and_a_fault_within_200_ms(view: LiveView) -> None:
    url = view.url.replace("http://", "ws://") + "ws"
    stop = threading.Event()
    with ws_client.connect(url) as ws:
        meta = json.loads(ws.recv(timeout=10))
        assert meta["type"] == "meta" and meta["columns"] == list(COLUMNS)
        feeder = threading.Thread(target=_feed, args=(view, 300, stop), daemon=True)
        feeder.start()
        rows, pushes, fault_latency_s = [], 0, None
        t_end = time.monotonic() + 3.5
        while time.monotonic() < t_end and (not rows or rows[-1][T] < 2.99):
            msg = json.loads(ws.recv(timeout=5))
            now = time.monotonic()
            pushes += 1
            for r in msg["rows"]:
                if r[STATE] == 1 and fault_latency_s is None:
                    fault_latency_s = now - r[PUB]
            rows += msg["rows"]
        stop.set()
        feeder.join()
    t = np.array([r[T] for r in rows])
    np.testing.assert_allclose(np.diff(t), 0.01, atol=1e-6)  # every tick, once, in order
    assert len(rows) == 300
    assert pushes / (t[-1] - t[0]) >= 20.0  # refreshed at >= 20 Hz
    assert fault_latency_s is not None and 0.0 <= fault_latency_s < 0.2


def test_the_page_is_served_whole_and_offline(view: LiveView) -> None:
    with urllib.request.urlopen(view.url, timeout=5) as r:
        html = r.read().decode()
    for id_ in ("c-angle", "c-phase", "c-speed", "c-torque", "c-current", "c-temp", "banner"):
        assert f'id="{id_}"' in html
    assert "<script src" not in html  # nothing fetched from the internet
    with urllib.request.urlopen(view.url + "meta", timeout=5) as r:
        meta = json.loads(r.read())
    assert "over-temperature" in meta["codes"]["reason"]


def test_a_port_in_use_is_named() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        with pytest.raises(AnkleGaitError, match=f"cannot serve on 127.0.0.1:{port}"):
            LiveView(port=port).start()


def test_a_bad_port_or_rate_is_refused() -> None:
    with pytest.raises(AnkleGaitError, match="--port: 70000"):
        LiveView(port=70000)
    with pytest.raises(AnkleGaitError, match="push_hz: 5"):
        LiveView(push_hz=5)


def test_a_missing_extra_names_the_pip_command(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "uvicorn", None)  # import uvicorn now raises ImportError
    with pytest.raises(MissingExtraError, match=r"pip install 'anklegait\[view\]'"):
        LiveView(port=0).start()


def test_stop_removes_the_feed() -> None:
    v = LiveView(port=0).start()
    assert v.feed is not None
    spec = v.feed.spec
    v.stop()
    with pytest.raises(AnkleGaitError, match="no tick feed"):
        FeedReader(spec)

"""The live view as the person tuning a prosthesis sees it, in headless Chromium, during a
real ``anklegait run --sim`` with an injected fault: the page connects, the angle trace moves,
and the fault is on screen within 200 ms of the loop writing it. Its frame rate (>= 20 Hz) is
a speed target: ``benchmarks/bench_hardware.py`` measures it on quiet cores."""

from __future__ import annotations

import statistics
import time
from pathlib import Path
from typing import Any

import pytest

from anklegait.hardware.loop import LoopConfig
from anklegait.hardware.session import SessionConfig, run_session
from anklegait.hardware.simulated.faults import parse_fault
from anklegait.integrations.liveview import LiveView
from anklegait.report.browser import find_browser

from ._browser import OpenPage

pytestmark = pytest.mark.skipif(
    find_browser() is None, reason="Chromium not installed (Debian: apt-get install chromium)"
)
FAULT_S = 4.0


def _wait_connected(view: LiveView, timeout_s: float = 30.0) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if any(a["type"] == "status" for a in view.acks()):
            return
        time.sleep(0.2)
    raise AssertionError("the page sent no report: it did not connect")


def test_the_page_follows_a_run_and_shows_its_fault(tmp_path: Path) -> None:
    cfg = SessionConfig(
        loop=LoopConfig(duration_s=7.0), faults=[parse_fault(f"imu-silence@{FAULT_S}:1.0")]
    )
    with LiveView(port=0) as view, OpenPage(view.url) as page:
        _wait_connected(view)
        summary: dict[str, Any] = {}
        run_session(cfg, on_tick=view.on_tick, keep_sims=summary)
        shot = page.screenshot(tmp_path / "liveview.png")
        time.sleep(1.2)  # the last status report
        acks = view.acks()
    status = [a for a in acks if a["type"] == "status" and a["rows"] > 0]
    assert len(status) >= 5
    last_t = [a["last_t_s"] for a in status]
    assert last_t == sorted(last_t) and last_t[-1] > 6.0  # the trace moved with the run
    assert status[-1]["angle_max"] - status[-1]["angle_min"] > 5.0  # a gait, not a line
    running = [a["fps"] for a in status if a["last_t_s"] < 6.5][1:]  # whole seconds of the run
    assert statistics.median(running) >= 5.0  # redrawn through the run (rate: the benchmark)
    faults = [a for a in acks if a["type"] == "shown" and a["state"] == "safe"]
    assert faults, "the injected fault never showed"
    first = faults[0]
    assert first["reason"] == "imu-stale" and first["t_s"] >= FAULT_S
    assert first["recv_s"] - first["published_s"] < 0.2
    assert shot.stat().st_size > 20_000  # a drawn page, not a blank one

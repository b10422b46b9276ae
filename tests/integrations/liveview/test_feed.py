"""The loop's shared-memory ring: rows arrive in order and whole, a lapped reader skips ahead
and counts what it missed, codes map back to names."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.errors import AnkleGaitError
from anklegait.hardware.loop import TickView
from anklegait.hardware.safety import REASONS
from anklegait.integrations.liveview.feed import (
    COLUMNS,
    FeedReader,
    FeedSpec,
    TickFeed,
    code_names,
    rows_to_json,
)

T, STATE, REASON, FAULT = (COLUMNS.index(c) for c in ("t_s", "state", "reason", "motor_fault"))


def _tick(k: int, **kw: object) -> TickView:
    v = TickView(t_s=k * 0.01, phase_pct=k % 100, measured_deg=math.sin(k), torque_nm=2.0 * k)
    for name, value in kw.items():
        setattr(v, name, value)
    return v


@pytest.fixture
def feed() -> TickFeed:
    f = TickFeed(rows=64)
    yield f
    f.close()


def test_rows_arrive_in_order_once(feed: TickFeed) -> None:
    reader = FeedReader(feed.spec)
    for k in range(10):
        feed.on_tick(_tick(k))
    first = reader.read()
    for k in range(10, 25):
        feed.on_tick(_tick(k))
    second = reader.read()
    assert reader.read().shape == (0, len(COLUMNS))  # nothing new: nothing sent
    t = np.concatenate([first[:, T], second[:, T]])
    np.testing.assert_allclose(t, np.arange(25) * 0.01)
    assert second[-1, COLUMNS.index("torque_nm")] == 48.0
    assert reader.skipped == 0
    reader.close()


def test_a_lapped_reader_skips_to_the_rows_still_whole(feed: TickFeed) -> None:
    reader = FeedReader(feed.spec)
    for k in range(200):  # over three rings while the reader slept
        feed.on_tick(_tick(k))
    rows = reader.read()
    assert len(rows) == 63  # the ring less the row the writer writes next
    np.testing.assert_allclose(rows[:, T], np.arange(137, 200) * 0.01)
    assert reader.skipped == 137
    reader.close()


def test_limit_keeps_the_newest(feed: TickFeed) -> None:
    reader = FeedReader(feed.spec)
    for k in range(30):
        feed.on_tick(_tick(k))
    rows = reader.read(limit=5)
    np.testing.assert_allclose(rows[:, T], np.arange(25, 30) * 0.01)


def test_codes_name_the_state_reason_and_fault(feed: TickFeed) -> None:
    reader = FeedReader(feed.spec)
    feed.on_tick(_tick(0, state="safe", reason="imu-stale", motor_fault=4, health="degraded"))
    row = reader.read()[0]
    names = code_names()
    assert names["state"][int(row[STATE])] == "safe"
    assert names["reason"][int(row[REASON])] == "imu-stale"
    assert names["motor_fault"][int(row[FAULT])] == "over-current"
    assert names["health"][int(row[COLUMNS.index("health")])] == "degraded"
    assert names["reason"] == list(REASONS)


def test_nan_goes_to_json_as_null() -> None:
    rows = np.array([[1.23456789, math.nan, -math.inf]])
    assert rows_to_json(rows) == [[1.2346, None, None]]


def test_a_missing_feed_is_named() -> None:
    with pytest.raises(AnkleGaitError, match="no tick feed named 'nope-not-here'"):
        FeedReader(FeedSpec("nope-not-here"))


def test_a_ring_too_small_is_refused() -> None:
    with pytest.raises(AnkleGaitError, match=r"FeedSpec\.rows: 4"):
        FeedSpec("x", rows=4)

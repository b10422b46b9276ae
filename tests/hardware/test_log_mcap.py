"""Tick log → MCAP: read back with the plain ``mcap`` reader, every tick on every channel."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from anklegait._extras import MissingExtraError
from anklegait.cli import app
from anklegait.hardware.log import LogFormatError, TickLog, read_log
from anklegait.hardware.log_mcap import CHANNELS, log_to_mcap
from tests.hardware.test_log import killed_run_log

mcap_reader = pytest.importorskip("mcap.reader")

PER_TICK = ("/imu", "/estimate", "/reference", "/motor", "/loop")


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real 2 s simulated run with an IMU dropout (a safe-state event), ended normally."""
    log = tmp_path_factory.mktemp("mcap") / "run.aglog"
    res = CliRunner().invoke(
        app,
        [
            "run", "--sim", "--duration", "2", "--inject", "imu-silence@1.0:0.2",
            "--no-dashboard", "--log", str(log),
        ],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    return log


def _read(path: Path) -> tuple[dict[str, list[tuple[int, int, dict[str, Any]]]], dict[str, Any]]:
    """topic → [(log_time, publish_time, decoded message)], and topic → JSON Schema."""
    msgs: dict[str, list[tuple[int, int, dict[str, Any]]]] = {}
    schemas: dict[str, Any] = {}
    with path.open("rb") as fh:
        reader = mcap_reader.make_reader(fh)
        for schema, channel, m in reader.iter_messages(log_time_order=False):
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            schemas[channel.topic] = json.loads(schema.data)
            msgs.setdefault(channel.topic, []).append(
                (m.log_time, m.publish_time, json.loads(m.data))
            )
    return msgs, schemas


def _same(value: Any, x: float, column: str) -> bool:
    if not math.isfinite(x):
        return value is None
    if column == "command_sent":
        return value is bool(x)
    return value == x  # floats go through JSON exactly (repr round trip)


def _check_every_tick(frame: pd.DataFrame, msgs: dict[str, list[Any]], topics: Any) -> None:
    ns = [max(0, round(t * 1e9)) for t in frame["t_s"]]
    for topic in topics:
        got = msgs[topic]
        assert len(got) == len(frame), topic
        assert [m["tick"] for _, _, m in got] == frame["tick"].astype(int).tolist(), topic
        assert [lt for lt, _, _ in got] == ns and [pt for _, pt, _ in got] == ns, topic
        for column in (c for c in frame.columns if c in got[0][2] and c != "tick"):
            values = frame[column].to_numpy()
            bad = [k for k, (_, _, m) in enumerate(got) if not _same(m[column], values[k], column)]
            assert not bad, f"{topic}.{column}: rows {bad[:5]} differ"


def test_every_tick_on_every_channel(run_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    s = log_to_mcap(run_log, out)
    c = read_log(run_log)
    f = c.frame
    assert s.ticks == len(f) > 150 and c.summary is not None and not s.notes
    msgs, schemas = _read(out)
    assert set(msgs) == {*PER_TICK, "/safety", "/meta"}
    assert s.messages == {t: len(v) for t, v in msgs.items()}
    _check_every_tick(f, msgs, PER_TICK)
    # NaN ↔ null is checked on every row above (_same); whether the first tick already has an
    # IMU sample depends on the machine's timing, so no row is assumed to be NaN here (the
    # hand-made log test below holds NaN and inf for certain)
    assert {m["state_name"] for _, _, m in msgs["/loop"]} >= {"run", "safe"}
    # every log column is on a channel
    carried = {k for topic in PER_TICK for k in msgs[topic][0][2]}
    assert set(c.columns) <= carried
    # the schemas are JSON Schema objects naming every field the messages carry
    for topic, schema in schemas.items():
        assert schema["type"] == "object" and schema["title"].startswith("anklegait.")
        fields = set(schema["properties"])
        for _, _, m in msgs[topic]:
            assert set(m) <= fields, topic
        for prop in schema["properties"].values():  # one type per field (what Foxglove reads)
            assert prop["type"] in ("number", "integer", "boolean", "string", "array")


def test_safety_and_meta(run_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    log_to_mcap(run_log, out)
    c = read_log(run_log)
    msgs, _ = _read(out)
    (meta,) = [m for _, _, m in msgs["/meta"]]
    assert meta["columns"] == c.columns and json.loads(meta["meta_json"]) == c.meta
    assert json.loads(meta["summary_json"])["ticks"] == len(c.frame)
    safety = msgs["/safety"]
    times = [lt for lt, _, _ in safety]
    assert times == sorted(times)
    ticks = [m for _, _, m in safety if m["source"] == "ticks"]
    f = c.frame
    changed = f[["state", "reason"]].ne(f[["state", "reason"]].shift()).any(axis=1)
    assert [m["tick"] for m in ticks] == f.loc[changed, "tick"].astype(int).tolist()
    assert [m["reason_name"] for m in ticks][:4] == ["startup", "", "imu-stale", ""]
    summary = [m for _, _, m in safety if m["source"] == "summary"]
    assert [m["reason_name"] for m in summary] == [e["reason"] for e in c.summary["events"]]
    assert summary[-1]["state_name"] == "stop" and summary[1]["recovered_s"] is not None


def test_torn_tail_converts_every_complete_tick(run_log: Path, tmp_path: Path) -> None:
    torn = tmp_path / "torn.aglog"
    data = run_log.read_bytes()
    cut = data.rfind(b"AGCK", 0, len(data) // 2) + 30  # inside a row chunk's payload
    torn.write_bytes(data[:cut])
    c = read_log(torn)
    assert c.torn_tail_bytes > 0 and c.summary is None
    s = log_to_mcap(torn, tmp_path / "torn.mcap")
    assert s.ticks == len(c.frame) and any("torn tail" in n for n in s.notes)
    msgs, _ = _read(tmp_path / "torn.mcap")
    _check_every_tick(c.frame, msgs, PER_TICK)
    assert {m["source"] for _, _, m in msgs["/safety"]} == {"ticks"}


@pytest.mark.slow
def test_kill_9_log_converts(tmp_path: Path) -> None:
    log = killed_run_log(tmp_path)
    c = read_log(log)
    assert c.summary is None and len(c.frame) >= 100
    s = log_to_mcap(log, tmp_path / "killed.mcap")
    assert s.ticks == len(c.frame) and s.notes  # torn tail, or at least no summary
    msgs, _ = _read(tmp_path / "killed.mcap")
    _check_every_tick(c.frame, msgs, PER_TICK)


def test_a_small_log_and_its_extra_columns(tmp_path: Path) -> None:
    p = tmp_path / "small.aglog"
    with TickLog(p, ["t_s", "tick", "x", "motor_current_a"], {"note": "test"}) as log:
        for k in range(25):
            x = math.inf if k == 3 else math.nan if k == 4 else np.sin(k)
            log.append((k * 0.01, k, x, 1.5))
    s = log_to_mcap(p, tmp_path / "small.mcap")
    assert set(s.messages) == {"/motor", "/loop", "/safety", "/meta"}
    msgs, schemas = _read(tmp_path / "small.mcap")
    _check_every_tick(read_log(p).frame, msgs, ("/motor", "/loop"))
    assert msgs["/loop"][3][2]["x"] is None and msgs["/loop"][4][2]["x"] is None  # inf, NaN
    assert "x" in schemas["/loop"]["properties"]
    assert "/safety" not in msgs and s.messages["/safety"] == 0  # no state column


def test_channel_table_covers_the_loop_columns() -> None:
    from anklegait.hardware.loop import LOG_COLUMNS

    named = {c for _, _, fields in CHANNELS.values() for c, _, _ in fields}
    assert named | {"t_s", "tick"} == set(LOG_COLUMNS)


def test_bad_inputs_are_clean_errors(run_log: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.aglog"
    bad.write_bytes(b"hello world, this is not a log at all")
    with pytest.raises(LogFormatError, match=r"bad\.aglog: byte 0"):
        log_to_mcap(bad, tmp_path / "x.mcap")
    runner = CliRunner()
    res = runner.invoke(app, ["log", "to-mcap", str(bad), str(tmp_path / "x.mcap")])
    assert res.exit_code == 2 and "error: " in res.output and "bad.aglog: byte 0" in res.output
    blocked = tmp_path / "file"
    blocked.write_text("a file where a folder should be")
    res = runner.invoke(app, ["log", "to-mcap", str(run_log), str(blocked / "x.mcap")])
    assert res.exit_code == 2 and "cannot write" in res.output
    res = runner.invoke(app, ["log", "to-mcap", str(run_log), str(tmp_path)])
    assert res.exit_code == 2 and "is a folder" in res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.aglog", "file"]  # no leftovers


def test_cli_prints_ticks_and_messages(run_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.mcap"
    res = CliRunner().invoke(app, ["log", "to-mcap", str(run_log), str(out)])
    assert res.exit_code == 0, res.output
    n = len(read_log(run_log).frame)
    assert f"{n} ticks" in res.output and f"/imu {n}" in res.output and out.exists()


def test_missing_mcap_names_the_extra(
    run_log: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "mcap.writer", None)  # import fails
    with pytest.raises(MissingExtraError, match=r"pip install 'anklegait\[hardware\]'"):
        log_to_mcap(run_log, tmp_path / "x.mcap")


def test_the_health_names_are_the_loops() -> None:
    """log_mcap copies the loop's health codes (importing the loop costs seconds): hold the
    copy to the original so it cannot drift silently."""
    from anklegait.hardware.log_mcap import HEALTH_NAMES
    from anklegait.hardware.loop import HEALTH_CODES

    assert {code: name for name, code in HEALTH_CODES.items()} == HEALTH_NAMES

"""Benchmark: protocol parser throughput and the simulated closed loop's step time.

Targets: each parser decodes at least 10x the frames a 921600-baud line can carry (8 N 1,
so 92,160 bytes/s: 8,378 WIT frames/s, 1,181 CubeMars "all values" replies/s); the loop's
p99 step time is well under its 10 ms period. Both are given per wall second and per CPU
second: on a shared machine the wall figures also measure how much of a core the OS gave
the process (the load average is recorded beside them); the CPU figures measure the code.
The loop runs against the simulated IMU and motor (a child process, real pty framing, the
prosthesis plant at 1 kHz), so its step times include the serial reads and writes.
The live view (``anklegait run --view``) must not slow the loop: its p99 step time with
the view served and a page open (headless Chromium when installed, else a websocket client
process) is within 10 % of a run without it, runs interleaved off/on so drift hits both.
Writes benchmarks/results/bench_hardware.json.

    PYTHONPATH=src .venv/bin/python benchmarks/bench_hardware.py [--loop-s 20] [--repeats 3]
        [--view-s 10 --view-repeats 3 | --view-s 0]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from anklegait.hardware.protocols import cubemars as cm
from anklegait.hardware.protocols import wit

RESULTS = Path(__file__).resolve().parent / "results" / "bench_hardware.json"
LINE_BYTES_S = 921600 / 10
LOOP_PERIOD_MS = 10.0


def _wit_stream(n_frames: int, seed: int = 0) -> bytes:
    """Accel/gyro/angle triplets with random words, 1 % of frames preceded by 3 junk bytes."""
    rng = np.random.default_rng(seed)
    words = rng.integers(-32768, 32768, (n_frames, 4))
    out = bytearray()
    for k in range(n_frames):
        if k % 100 == 0:
            out += bytes([0x00, 0x13, 0x37])
        out += wit.encode_words(0x51 + k % 3, tuple(int(x) for x in words[k]))  # type: ignore[arg-type]
    return bytes(out)


def _values_stream(n_frames: int) -> bytes:
    v = cm.MotorValues(40.0, 50.0, 3.2, 1.1, 0.0, 3.2, 0.1, 1000, 24.0, 0, 12.5, 1, 0.0, 1.0)
    return cm.values_reply(v) * n_frames


def _throughput(parser_cls: Any, data: bytes, chunk: int, repeats: int) -> tuple[float, float, int]:
    """Frames per wall second and per CPU second (median of ``repeats``), frames decoded."""
    rates, cpu_rates, frames = [], [], 0
    for _ in range(repeats):
        p = parser_cls()
        t0, c0 = time.perf_counter(), time.process_time()
        n = 0
        for i in range(0, len(data), chunk):
            n += len(p.feed(data[i : i + chunk]))
        rates.append(n / (time.perf_counter() - t0))
        cpu_rates.append(n / max(time.process_time() - c0, 1e-9))
        frames = n
    return statistics.median(rates), statistics.median(cpu_rates), frames


def _noisy(data: bytes, frame_len: int, junk: int = 20, seed: int = 0) -> bytes:
    """``data`` (whole frames of ``frame_len``) with ``junk`` bytes before every frame, two
    thirds of them frame-start bytes (0xAA, 0x02): noise that looks like frames (seeded)."""
    rng = np.random.default_rng(seed)
    out = bytearray()
    for k in range(0, len(data), frame_len):
        noise = rng.integers(0, 256, junk)
        starts = rng.random(junk) < 2 / 3
        noise[starts] = rng.choice([0xAA, 0x02], int(starts.sum()))
        out += bytes(noise.astype(np.uint8)) + data[k : k + frame_len]
    return bytes(out)


def _entry(fps: float, cpu: float, n: int, line: float) -> dict[str, Any]:
    return {
        "frames": n,
        "frames_per_s": fps,
        "frames_per_cpu_s": cpu,
        "line_rate_frames_per_s": line,
        "x_line_rate": fps / line,
        "x_line_rate_cpu": cpu / line,
        "meets_10x": cpu >= 10 * line,
        "meets_10x_wall": fps >= 10 * line,
    }


def bench_parsers(repeats: int) -> dict[str, Any]:
    """Frames per second of the WIT and CubeMars parsers (median of ``repeats``): 256-byte
    reads, and for CubeMars also one byte per read, clean and with start-like noise (the
    line rate of a noisy stream counts its junk bytes too)."""
    wit_data = _wit_stream(60_000)
    cm_data = _values_stream(10_000)
    frame = len(cm.values_reply(_dummy()))
    noisy = _noisy(cm_data[: 2000 * frame], frame)
    cm_line = LINE_BYTES_S / frame
    mixes = {
        "wit": (wit.WitParser, wit_data, 256, LINE_BYTES_S / wit.FRAME_LEN),
        "cubemars_values": (cm.CubeMarsParser, cm_data, 256, cm_line),
        "cubemars_values_bytewise": (cm.CubeMarsParser, cm_data[: 2000 * frame], 1, cm_line),
        "cubemars_values_noisy_bytewise": (
            cm.CubeMarsParser, noisy, 1, LINE_BYTES_S / (frame + 20),
        ),
    }  # fmt: skip
    return {
        name: _entry(*_throughput(cls, data, chunk, repeats), line)
        for name, (cls, data, chunk, line) in mixes.items()
    }


def _dummy() -> cm.MotorValues:
    return cm.MotorValues(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)


def bench_loop(seconds: float, rt_priority: int | None = None) -> dict[str, Any]:
    """Step-time percentiles of ``anklegait run --sim`` for ``seconds``."""
    from anklegait.hardware.loop import LoopConfig
    from anklegait.hardware.session import SessionConfig, run_session

    s = run_session(SessionConfig(loop=LoopConfig(duration_s=seconds), rt_priority=rt_priority))
    t = s.timing_ms
    return {
        "duration_s": seconds,
        "rt_priority": rt_priority,
        "realtime": s.realtime,
        "ticks": s.ticks,
        "expected_ticks": s.expected_ticks,
        "overruns": s.overruns,
        "p50_step_ms": t["p50_step_ms"],
        "p99_step_ms": t["p99_step_ms"],
        "max_step_ms": t["max_step_ms"],
        "p50_step_cpu_ms": t["p50_step_cpu_ms"],
        "p99_step_cpu_ms": t["p99_step_cpu_ms"],
        "p99_lag_ms": t["p99_lag_ms"],
        "tracking_rmse_deg": s.tracking_rmse_deg,
        "p99_under_half_period": t["p99_step_ms"] < LOOP_PERIOD_MS / 2,
        "p99_cpu_under_half_period": t["p99_step_cpu_ms"] < LOOP_PERIOD_MS / 2,
    }


_WS_CLIENT = """
import json, sys, time
from websockets.sync.client import connect
with connect(sys.argv[1]) as ws:
    end = time.monotonic() + float(sys.argv[2])
    while time.monotonic() < end:
        json.loads(ws.recv(timeout=5))
"""


def _page(url: str, seconds: float, client: str) -> Any:
    """A client on the view for ``seconds``: "chromium" (headless, on this machine),
    "chromium-nice" (the same at niceness 10) or "remote" (a websocket client in its own
    process: what a browser on the tuner's laptop costs the leg's computer)."""
    import subprocess
    import sys
    import tempfile

    from anklegait.report.browser import find_browser

    browser = find_browser()
    if client == "remote" or browser is None:
        ws = url.replace("http://", "ws://") + "ws"
        return subprocess.Popen([sys.executable, "-c", _WS_CLIENT, ws, str(seconds + 5)])
    profile = tempfile.mkdtemp(prefix="anklegait-bench-view-")
    nice = ["nice", "-n", "10"] if client == "chromium-nice" else []
    return subprocess.Popen(
        [*nice, browser, "--headless", "--no-sandbox", "--disable-gpu", "--window-size=1280,1000",
         "--remote-debugging-port=0", f"--user-data-dir={profile}", url],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip


def _view_run(seconds: float, view: bool, client: str = "remote") -> dict[str, Any]:
    """One simulated run, with or without the live view and a ``client`` on it."""
    from anklegait.hardware.loop import LoopConfig, TickView
    from anklegait.hardware.session import SessionConfig, run_session
    from anklegait.hardware.simulated.faults import parse_fault
    from anklegait.integrations.liveview import LiveView

    # the same fault in both arms: the page's time to show it is measured with the view
    fault = parse_fault(f"imu-silence@{seconds / 2:.2f}:0.5")
    cfg = SessionConfig(loop=LoopConfig(duration_s=seconds), faults=[fault])
    if not view:
        t = run_session(cfg).timing_ms
        return {"p99_step_ms": t["p99_step_ms"], "p99_lag_ms": t["p99_lag_ms"]}
    cost_us: list[float] = []
    with LiveView(port=0) as live:
        page = _page(live.url, seconds, client)
        time.sleep(3.0)  # the page loaded and connected before the loop starts

        def on_tick(v: TickView) -> None:
            t0 = time.perf_counter()
            live.on_tick(v)
            cost_us.append((time.perf_counter() - t0) * 1e6)

        t = run_session(cfg, on_tick=on_tick).timing_ms
        time.sleep(1.2)  # the page's last status report
        acks = live.acks()
        page.terminate()
        page.wait(10)
    status = [a for a in acks if a.get("type") == "status" and a.get("rows")]
    shown = [a for a in acks if a.get("type") == "shown" and a.get("state") == "safe"]
    fps = [a["fps"] for a in status[1:-2]]  # whole seconds of the run
    return {
        "p99_step_ms": t["p99_step_ms"],
        "p99_lag_ms": t["p99_lag_ms"],
        "p99_publish_us": float(np.percentile(cost_us, 99)),
        "page_reports": len(status),
        "page_fps_median": statistics.median(fps) if fps else None,
        "fault_shown_ms": (shown[0]["recv_s"] - shown[0]["published_s"]) * 1e3 if shown else None,
    }


def bench_view(seconds: float, repeats: int) -> dict[str, Any]:
    """p99 step time without the live view, with it and a remote page (a websocket client
    process: the tuner's laptop), and with it and headless Chromium on this machine (when
    installed), interleaved; ratios of the medians to the run without."""
    from anklegait.report.browser import find_browser

    clients = ["remote", *(["chromium", "chromium-nice"] if find_browser() else [])]
    runs: dict[str, list[dict[str, Any]]] = {"off": [], **{c: [] for c in clients}}
    for _ in range(repeats):
        runs["off"].append(_view_run(seconds, view=False))
        for c in clients:
            runs[c].append(_view_run(seconds, view=True, client=c))
    p_off = statistics.median(r["p99_step_ms"] for r in runs["off"])
    out: dict[str, Any] = {"seconds": seconds, "repeats": repeats, "runs": runs,
                           "p99_step_ms_off": p_off}  # fmt: skip
    for c in clients:
        p_on = statistics.median(r["p99_step_ms"] for r in runs[c])
        out[c] = {
            "p99_step_ms": p_on,
            "ratio_to_off": p_on / p_off,
            "within_10_percent": p_on <= 1.10 * p_off,
            "p99_publish_us": statistics.median(r["p99_publish_us"] for r in runs[c]),
            "page_fps_median": _median([r["page_fps_median"] for r in runs[c]]),
            "fault_shown_ms_max": max((r["fault_shown_ms"] or math.inf) for r in runs[c]),
        }
    return out


def _median(xs: list[float | None]) -> float | None:
    ok = [x for x in xs if x is not None]
    return statistics.median(ok) if ok else None


def main() -> None:
    """Run both benchmarks; print a table; write the JSON result."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loop-s", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rt-priority", type=int, default=None, help="also run under SCHED_FIFO")
    ap.add_argument("--view-s", type=float, default=10.0, help="live-view runs (0: none)")
    ap.add_argument("--view-repeats", type=int, default=3)
    args = ap.parse_args()
    parsers = bench_parsers(args.repeats)
    loop = bench_loop(args.loop_s)
    loop_rt = bench_loop(args.loop_s, args.rt_priority) if args.rt_priority else None
    view = bench_view(args.view_s, args.view_repeats) if args.view_s > 0 else None
    result = {
        "parsers": parsers,
        "loop": loop,
        "loop_rt": loop_rt,
        "view": view,
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count()},
        "load_average": os.getloadavg(),
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2), encoding="utf-8")
    print(f"{'quantity':38s} {'value':>14s}")
    for name, r in parsers.items():
        print(f"{name + ' frames/s':38s} {r['frames_per_s']:14,.0f}")
        print(f"{name + ' frames/CPU-s':38s} {r['frames_per_cpu_s']:14,.0f}")
        print(f"{name + ' x line rate (wall)':38s} {r['x_line_rate']:14.1f}")
        print(f"{name + ' x line rate (CPU)':38s} {r['x_line_rate_cpu']:14.1f}")
    keys = ("ticks", "overruns", "p50_step_ms", "p99_step_ms", "max_step_ms", "p99_lag_ms",
            "p50_step_cpu_ms", "p99_step_cpu_ms")  # fmt: skip
    for key in keys:
        print(f"{'loop ' + key:38s} {loop[key]:14.3f}")
    if loop_rt is not None:
        print(f"{'loop_rt realtime':38s} {loop_rt['realtime']!s:>14s}")
        for key in keys:
            print(f"{'loop_rt ' + key:38s} {loop_rt[key]:14.3f}")
    if view is not None:
        print(f"{'view p99_step_ms without the view':38s} {view['p99_step_ms_off']:14.3f}")
        for c in ("remote", "chromium", "chromium-nice"):
            if c not in view:
                continue
            for key in ("p99_step_ms", "ratio_to_off", "p99_publish_us", "page_fps_median",
                        "fault_shown_ms_max"):  # fmt: skip
                print(f"{'view ' + c + ' ' + key:38s} {view[c][key] or math.nan:14.3f}")
            print(f"{'view ' + c + ' within 10 %':38s} {view[c]['within_10_percent']!s:>14s}")
    print(f"load average {os.getloadavg()}; wrote {RESULTS}")


if __name__ == "__main__":
    main()

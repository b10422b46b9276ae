"""Benchmark: protocol parser throughput and the simulated closed loop's step time.

Targets: each parser decodes at least 10x the frames a 921600-baud line can carry (8 N 1,
so 92,160 bytes/s: 8,378 WIT frames/s, 1,181 CubeMars "all values" replies/s); the loop's
p99 step time is well under its 10 ms period. Both are given per wall second and per CPU
second: on a shared machine the wall figures also measure how much of a core the OS gave
the process (the load average is recorded beside them); the CPU figures measure the code.
The loop runs against the simulated IMU and motor (a child process, real pty framing, the
prosthesis plant at 1 kHz), so its step times include the serial reads and writes.
Writes benchmarks/results/bench_hardware.json.

    PYTHONPATH=src .venv/bin/python benchmarks/bench_hardware.py [--loop-s 20] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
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


def main() -> None:
    """Run both benchmarks; print a table; write the JSON result."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loop-s", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rt-priority", type=int, default=None, help="also run under SCHED_FIFO")
    args = ap.parse_args()
    parsers = bench_parsers(args.repeats)
    loop = bench_loop(args.loop_s)
    loop_rt = bench_loop(args.loop_s, args.rt_priority) if args.rt_priority else None
    result = {
        "parsers": parsers,
        "loop": loop,
        "loop_rt": loop_rt,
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
    print(f"load average {os.getloadavg()}; wrote {RESULTS}")


if __name__ == "__main__":
    main()

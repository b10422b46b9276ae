"""Prosthesis simulation speed: 30 gait cycles at one speed against real time, one core.

Per actuator (rigid, SEA) at ``--speed`` (default 1.2 m/s):

1. the whole field test (``run_field_test``: synthetic trial, estimator, middle level, the
   1 kHz driver loop + plant, evaluation) — simulated seconds per second of wall time and of
   process CPU time;
2. the 1 kHz driver loop alone (``run_servo``, the fused scalar loop);
3. side by side in the same run, the same loop written with the objects
   (``Plant.step`` + ``PositionPid.step`` per period) — the ratio shows what fusing bought.

Target: >= 100x real time for 30 cycles. Best of ``--repeats``. The machine is shared: CPU
time is the per-core figure; wall time is printed beside it.

Run: ``python benchmarks/bench_sim.py [--speed 1.2] [--repeats 3]``; writes
benchmarks/results/bench_sim.json and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import math
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from anklegait.control.fieldtest import FieldTestConfig, run_field_test, tuned
from anklegait.control.lowlevel import PositionPid
from anklegait.control.servo import run_servo
from anklegait.sim.plant import Plant

RESULTS = Path(__file__).resolve().parent / "results" / "bench_sim.json"
TARGET = 100.0
CYCLES = 30


def _best(fn: Callable[[], Any], repeats: int) -> tuple[float, float]:
    walls, cpus = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus)


def _objects_loop(p: Any, ra: np.ndarray, rv: np.ndarray, load: np.ndarray) -> None:
    g = tuned(p).gains
    plant, pid = Plant(p), PositionPid(g)
    q = 2 * math.pi / p.encoder_counts_per_rev
    u_prev = 0.0
    for k in range(load.size):
        s = plant.state
        enc = round(s.motor_angle_rad / q) * q / p.ratio
        f = k // 10
        u = pid.step(float(ra[f]), float(rv[f]), enc - s.spring_deflection_rad, enc)
        plant.step(u_prev, g.dt_s, float(load[k]))
        u_prev = u


def bench(actuator: str, speed: float, repeats: int) -> dict[str, Any]:
    cfg = FieldTestConfig(speed_mps=speed, actuator=actuator, cycles=CYCLES)  # type: ignore[arg-type]
    res = run_field_test(cfg)  # warm-up: imports, tuning cache
    sim_s = res.metrics["strides"] * res.metrics["stride_time_s"]
    total_s = float(res.metrics["loop_cpu_s"] * res.metrics["realtime_factor"])  # simulated
    wall, cpu = _best(lambda: run_field_test(cfg), repeats)
    p = cfg.prosthesis()
    g = tuned(p).gains
    n = round(total_s * g.rate_hz)
    t = np.arange(n // 10 + 1) / 100.0
    w = 2 * np.pi / res.metrics["stride_time_s"]
    ra, rv = 0.25 * np.sin(w * t), 0.25 * w * np.cos(w * t)
    load = 80.0 * np.clip(np.sin(w * np.arange(n) / 1000.0), 0, None)
    lw, lc = _best(lambda: run_servo(Plant(p), g, ra, rv, load), repeats)
    _, oc = _best(lambda: _objects_loop(p, ra, rv, load), max(1, repeats // 2))
    return {
        "actuator": actuator,
        "speed_mps": speed,
        "cycles": CYCLES,
        "simulated_s": total_s,
        "analysed_s": sim_s,
        "field_test_wall_s": wall,
        "field_test_cpu_s": cpu,
        "field_test_rtf_wall": total_s / wall,
        "field_test_rtf_cpu": total_s / cpu,
        "loop_rtf_wall": total_s / lw,
        "loop_rtf_cpu": total_s / lc,
        "objects_loop_rtf_cpu": total_s / oc,
        "fused_speedup_cpu": oc / lc,
        "us_per_step_cpu": lc / n * 1e6,
        "meets_target_cpu": total_s / cpu >= TARGET,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=1.2)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    rows = [bench(a, args.speed, args.repeats) for a in ("rigid", "sea")]
    out = {
        "target_rtf": TARGET,
        "machine": platform.platform(),
        "python": platform.python_version(),
        "load_avg": os.getloadavg(),
        "results": rows,
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2), encoding="utf-8")
    table = Table(title=f"30 cycles at {args.speed} m/s vs real time (target {TARGET:g}x)")
    for h in ("actuator", "field test x (cpu)", "(wall)", "1 kHz loop x (cpu)", "(wall)",
              "objects loop x (cpu)", "fused speed-up", "us/step"):  # fmt: skip
        table.add_column(h)
    for r in rows:
        table.add_row(r["actuator"], f"{r['field_test_rtf_cpu']:.0f}",
                      f"{r['field_test_rtf_wall']:.0f}",
                      f"{r['loop_rtf_cpu']:.0f}", f"{r['loop_rtf_wall']:.0f}",
                      f"{r['objects_loop_rtf_cpu']:.0f}", f"{r['fused_speedup_cpu']:.1f}",
                      f"{r['us_per_step_cpu']:.1f}")  # fmt: skip
    Console().print(table)
    Console().print(f"load average {out['load_avg']}; wrote {RESULTS}")


if __name__ == "__main__":
    main()

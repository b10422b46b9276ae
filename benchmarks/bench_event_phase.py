"""What the event-timed phase costs per streaming step, side by side with the plain runtime.

The same ``ours`` runtime model (width 128, the board's default; random weights: the speed
does not depend on them), post-filter on, steps a gait-like stream (``--samples``, 100 Hz)
with and without ``RuntimeModel.event_phase`` (a ``TimeBasedEstimator`` fitted on the toy
cohort), alternating ``--repeats`` times; the table gives the best CPU time per step of each
and their ratio. With the GNU Arm toolchain installed, the same two models also run as
generated C on the emulated Cortex-M4F (``--m4f-samples``, 0: skip): cycles per step
(median and worst; deterministic, so one run each) and the state's bytes. Run:
``PYTHONPATH=src python benchmarks/bench_event_phase.py``; writes
``benchmarks/results/event_phase.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results" / "event_phase.json"


def _models() -> tuple[Any, Any]:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from tests.models.models_toydata import toy_cohort
    from tests.runtime.export.export_models import random_model

    from anklegait.models.baselines.time_based import TimeBasedEstimator
    from anklegait.streaming.event_phase import event_phase_params

    plain = random_model(width=128)
    params = event_phase_params(TimeBasedEstimator().fit(toy_cohort()))
    return plain, plain.with_event_phase(params)


def _per_step_us(model: Any, t: np.ndarray, imu: np.ndarray) -> float:
    from anklegait.runtime.stream import StreamingEstimator

    est = StreamingEstimator(model)
    t0 = time.thread_time()
    for i in range(len(t)):
        est.step(float(t[i]), imu[i])
    return 1e6 * (time.thread_time() - t0) / len(t)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=6000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--m4f-samples", type=int, default=300)
    args = parser.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from tests.runtime.export.export_models import jittered_times, sine_imu

    plain, fused = _models()
    t, imu = jittered_times(args.samples), sine_imu(args.samples)
    runs: dict[str, list[float]] = {"plain": [], "event_phase": []}
    for _ in range(args.repeats):
        runs["plain"].append(_per_step_us(plain, t, imu))
        runs["event_phase"].append(_per_step_us(fused, t, imu))
    best = {k: min(v) for k, v in runs.items()}
    result = {
        "samples": args.samples,
        "repeats": args.repeats,
        "step_us_best": best,
        "step_us_all": runs,
        "ratio_event_phase_over_plain": best["event_phase"] / best["plain"],
        "m4f": _m4f({"plain": plain, "event_phase": fused}, t, imu, args.m4f_samples),
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2))
    print(f"{'runtime step':<28}{'best CPU us/step':>18}")
    for name, value in best.items():
        print(f"{name:<28}{value:>18.1f}")
    print(f"{'ratio event_phase / plain':<28}{result['ratio_event_phase_over_plain']:>18.2f}")
    m4f = result["m4f"]
    if "skipped" in m4f:
        print(f"M4F: skipped ({m4f['skipped']})")
    else:
        print(f"{'M4F (generated C)':<28}{'cycles median':>14}{'worst ms':>10}{'state B':>9}")
        for name in ("plain", "event_phase"):
            r = m4f[name]
            print(
                f"{name:<28}{r['cycles_median']:>14.0f}{r['worst_ms']:>10.3f}{r['state_bytes']:>9}"
            )
        print(f"{'ratio event_phase / plain':<28}{m4f['ratio_cycles_median']:>14.3f}")
    print(f"wrote {RESULTS}")


def _m4f(models: dict[str, Any], t: np.ndarray, imu: np.ndarray, n: int) -> dict[str, Any]:
    """Cycles per step of each model's generated C on the emulated M4F (first ``n``
    samples), or why it was skipped."""
    import tempfile

    from anklegait.runtime.export.toolchain import FETCH_HINT, arm_toolchain

    if n <= 0:
        return {"skipped": "--m4f-samples 0"}
    if arm_toolchain() is None:
        return {"skipped": f"no GNU Arm toolchain; {FETCH_HINT}"}
    from anklegait.runtime.export.cgen import generate_c
    from anklegait.runtime.export.host import write_sources
    from anklegait.runtime.export.m4f import M4FEmulator, build_m4f

    out: dict[str, Any] = {"samples": n}
    for name, model in models.items():
        with tempfile.TemporaryDirectory() as d:
            write_sources(generate_c(model), Path(d))
            emu = M4FEmulator(build_m4f(Path(d)))
            _o, _h, stats = emu.run(t[:n], imu[:n])
            cycles = [s.cycles for s in stats]
            out[name] = {
                "cycles_median": float(np.median(cycles)),
                "worst_ms": max(cycles) / emu.cost.clock_hz * 1e3,
                "state_bytes": emu.build.state_bytes,
            }
    out["ratio_cycles_median"] = out["event_phase"]["cycles_median"] / out["plain"]["cycles_median"]
    return out


if __name__ == "__main__":
    main()

"""Per-sample latency of the numpy streaming estimator (for ``benchmarks/bench_runtime.py``)."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from anklegait.runtime.filter import FilterParams
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import StreamingEstimator


def step_times_ns(
    model: RuntimeModel,
    imu: NDArray[np.floating],
    rate_hz: float = 100.0,
    post_filter: FilterParams | bool = False,
    warmup: int = 200,
) -> NDArray[np.int64]:
    """Wall time (ns) of :meth:`StreamingEstimator.step` for each row of ``imu`` ``(n, 6)``
    after ``warmup`` untimed steps (samples ``rate_hz`` apart)."""
    est = StreamingEstimator(model, rate_hz=rate_hz, post_filter=post_filter)
    x = np.asarray(imu, dtype=float)
    dt = 1.0 / rate_hz
    for i in range(min(warmup, len(x))):
        est.step(i * dt, x[i])
    est.reset()
    out = np.empty(len(x), dtype=np.int64)
    clock = time.perf_counter_ns
    step = est.step
    for i in range(len(x)):
        t0 = clock()
        step(i * dt, x[i])
        out[i] = clock() - t0
    return out

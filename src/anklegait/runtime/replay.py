"""Replay a dataset through the streaming estimator, sample by sample, as the board would.

Each trial starts from a reset estimator running at the trial's own rate. Samples lost in a
dropout are not fed; for them the row gets what a controller would read at that instant
(:meth:`StreamingEstimator.peek`: the coasting estimate). Step times are measured around
every :meth:`StreamingEstimator.step` call.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS
from anklegait.runtime.filter import FilterParams
from anklegait.runtime.health import Health, SampleFlag
from anklegait.runtime.inject import Injection
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import STREAM_OUTPUTS, StreamingEstimator
from anklegait.streaming.smoothing import SmootherConfig

#: Flags of a faulty input sample (counted as ``flagged_samples``).
INPUT_FAULTS = (
    SampleFlag.NONFINITE | SampleFlag.OUT_OF_RANGE | SampleFlag.GAP | SampleFlag.TIME_BACKWARDS
)


@dataclass
class ReplayResult:
    """Predictions (``STREAM_OUTPUTS`` columns, the dataset's row order), the network's raw
    (unfiltered, clamped) estimates, counters and step times."""

    pred: pd.DataFrame
    raw: pd.DataFrame
    n_steps: int = 0
    rejected_samples: int = 0
    flagged_samples: int = 0
    dropped_samples: int = 0
    health: dict[str, int] = field(default_factory=dict)
    rejected_by_output: dict[str, int] = field(default_factory=dict)
    max_step_us: float = 0.0
    median_step_us: float = 0.0

    def held_raw(self, dataset: Dataset) -> pd.DataFrame:
        """The network's raw estimate held through samples where it did not run (0 before
        the first): what a replay with ``post_filter=False, speed_tau_s=0`` outputs."""
        held = self.raw.copy()
        for _, g in dataset.trials():
            held.loc[g.index] = self.raw.loc[g.index].ffill().fillna(0.0).to_numpy()
        return held

    def summary(self) -> dict[str, Any]:
        """The counters as JSON."""
        return {
            "n_steps": self.n_steps,
            "rejected_samples": self.rejected_samples,
            "flagged_samples": self.flagged_samples,
            "dropped_samples": self.dropped_samples,
            "health": self.health,
            "rejected_by_output": self.rejected_by_output,
            "max_step_us": self.max_step_us,
            "median_step_us": self.median_step_us,
        }


def trial_rate_hz(time_s: np.ndarray) -> float:
    """A trial's sample rate: 1 / the median time step (100 Hz if undefined)."""
    dt = np.diff(np.asarray(time_s, dtype=float))
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(1.0 / np.median(dt)) if len(dt) else 100.0


def replay(
    model: RuntimeModel,
    dataset: Dataset,
    *,
    post_filter: FilterParams | bool = True,
    inject: Injection | None = None,
    seed: int = 0,
    stale_after_s: float = 0.05,
    speed_tau_s: float = SmootherConfig().speed_tau_s,
    stage2: str = "network",
) -> ReplayResult:
    """Stream every trial of ``dataset`` through a :class:`StreamingEstimator` (its
    keyword arguments as there)."""
    frame = dataset.frame
    pred = np.full((len(frame), len(STREAM_OUTPUTS)), np.nan)
    raw = np.full_like(pred, np.nan)
    pos = pd.Series(np.arange(len(frame)), index=frame.index)
    estimators: dict[float, StreamingEstimator] = {}
    health = {h.value: 0 for h in Health}
    steps: list[float] = []
    res = ReplayResult(pd.DataFrame(), pd.DataFrame())
    by_output = np.zeros(len(STREAM_OUTPUTS), dtype=int)
    for n_trial, (_, g) in enumerate(dataset.trials()):
        t = g["time_s"].to_numpy(dtype=float)
        imu = g[list(IMU_COLUMNS)].to_numpy(dtype=float)
        arrive = np.ones(len(g), bool)
        if inject is not None and inject.kinds:
            imu, arrive = inject.apply(imu, seed, n_trial)
        rate = round(trial_rate_hz(t), 3)
        if rate not in estimators:
            estimators[rate] = StreamingEstimator(
                model,
                rate_hz=rate,
                post_filter=post_filter,
                stale_after_s=stale_after_s,
                speed_tau_s=speed_tau_s,
                stage2=stage2,
            )
        est = estimators[rate]
        est.reset()
        rows = pos.loc[g.index].to_numpy()
        for i in range(len(g)):
            if not arrive[i]:
                values, h = est.peek(t[i])
                pred[rows[i]] = values
                health[h.value] += 1
                res.dropped_samples += 1
                continue
            t0 = time.perf_counter_ns()
            e = est.step(t[i], imu[i])
            steps.append(time.perf_counter_ns() - t0)
            pred[rows[i]] = e.values
            raw[rows[i]] = e.raw
            health[e.health.value] += 1
            res.flagged_samples += int(bool(e.flags & INPUT_FAULTS))
            if e.flags & SampleFlag.REJECTED and est.filter is not None:
                by_output += est.filter.rejected
        res.rejected_samples += est.n_rejected
    res.pred = pd.DataFrame(pred, columns=list(STREAM_OUTPUTS), index=frame.index)
    res.raw = pd.DataFrame(raw, columns=list(STREAM_OUTPUTS), index=frame.index)
    res.n_steps = len(steps)
    res.rejected_by_output = {c: int(n) for c, n in zip(STREAM_OUTPUTS, by_output, strict=True)}
    res.health = health
    if steps:
        res.max_step_us = float(np.max(steps)) / 1e3
        res.median_step_us = float(np.median(steps)) / 1e3
    return res


def fit_filter_params(model: RuntimeModel, train: Dataset, **kw: Any) -> FilterParams:
    """Fit the post-filter on ``train`` (labels) and ``model``'s own clean predictions."""
    from anklegait.runtime.filter import PostFilterFit
    from anklegait.streaming.windows import WindowSpec, window_inputs

    spec = WindowSpec(model.history_s, _step(model), model.signals)
    out = model.predict_windows(window_inputs(train.frame, spec))
    pred = pd.DataFrame({c: out[c] for c in STREAM_OUTPUTS}, index=train.frame.index)
    return PostFilterFit(**kw).fit(train.frame, pred).params_


def _step(model: RuntimeModel) -> float:
    return float(model.lags_s[1]) if model.n_taps > 1 else 0.04

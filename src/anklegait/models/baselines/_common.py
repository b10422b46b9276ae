"""Shared pieces of the baselines: per-trial row indices, sample rates, running ranges,
circular statistics and a learned map from a raw phase to the labelled gait phase."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait._phase import wrap_phase_error_pct
from anklegait.data.dataset import TRIAL_KEY, Dataset
from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import ParameterError

#: The two shank signals the baselines use: sagittal angle (deg) and rate (deg/s).
ANGLE = IMU_COLUMNS[0]
RATE = IMU_COLUMNS[3]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def trial_rows(frame: pd.DataFrame) -> list[IntArray]:
    """Positional row indices of every trial, each in time order."""
    groups = frame.groupby(list(TRIAL_KEY), sort=True, observed=True).indices
    time = frame["time_s"].to_numpy(dtype=float)
    out = []
    for idx in groups.values():
        rows = np.asarray(idx, dtype=np.int64)
        out.append(rows[np.argsort(time[rows], kind="stable")])
    return out


def sample_rate_hz(time_s: FloatArray) -> float:
    """Sampling rate from the median time step (100 Hz for fewer than two samples)."""
    if time_s.size < 2:
        return 100.0
    step = float(np.median(np.diff(time_s)))
    if not step > 0:
        raise ParameterError("time_s must increase within a trial")
    return 1.0 / step


def running_range(
    values: FloatArray, window: int, min_periods: int
) -> tuple[FloatArray, FloatArray]:
    """Causal running centre ``(max + min) / 2`` and half-range over the last ``window``
    samples; NaN before ``min_periods`` samples."""
    series = pd.Series(values)
    roll = series.rolling(window, min_periods=min_periods)
    hi, lo = roll.max().to_numpy(), roll.min().to_numpy()
    return (hi + lo) / 2.0, (hi - lo) / 2.0


def circular_mean_pct(values_pct: FloatArray) -> float:
    """Circular mean of phases (%) in ``[0, 100)``; 0 for an empty input."""
    if values_pct.size == 0:
        return 0.0
    ang = values_pct * (2 * np.pi / 100.0)
    mean = np.arctan2(np.sin(ang).mean(), np.cos(ang).mean())
    return float(np.mod(mean * 100.0 / (2 * np.pi), 100.0))


def circular_spread_pct(values_pct: FloatArray) -> float:
    """Circular standard deviation (%) of phases; inf for an empty input."""
    if values_pct.size == 0:
        return float("inf")
    ang = values_pct * (2 * np.pi / 100.0)
    r = float(np.hypot(np.sin(ang).mean(), np.cos(ang).mean()))
    return float(np.sqrt(-2.0 * np.log(max(r, 1e-12))) * 100.0 / (2 * np.pi))


@dataclass(frozen=True)
class PhaseMap:
    """Raw phase (%) -> gait phase (%): ``raw + offset(raw)``, offset periodic-interpolated
    between bin centres (one bin: a constant shift)."""

    centres_pct: FloatArray
    offsets_pct: FloatArray

    def __call__(self, raw_pct: FloatArray) -> FloatArray:
        """Map raw phases; NaN stays NaN."""
        if self.offsets_pct.size == 1:
            off = np.full_like(raw_pct, self.offsets_pct[0])
        else:
            off = np.interp(raw_pct, self.centres_pct, self.offsets_pct, period=100.0)
        return np.mod(raw_pct + off, 100.0)


def learn_phase_map(raw_pct: FloatArray, true_pct: FloatArray, n_bins: int = 1) -> PhaseMap:
    """Fit a :class:`PhaseMap` on finite pairs: circular mean of ``true - raw`` per bin of
    ``raw`` (empty bins take the overall mean)."""
    ok = np.isfinite(raw_pct) & np.isfinite(true_pct)
    raw, diff = raw_pct[ok], np.mod(true_pct[ok] - raw_pct[ok], 100.0)
    overall = circular_mean_pct(diff)
    if n_bins <= 1:
        return PhaseMap(np.array([50.0]), np.array([overall]))
    edges = np.linspace(0.0, 100.0, n_bins + 1)
    which = np.clip(np.digitize(raw, edges) - 1, 0, n_bins - 1)
    offsets = np.full(n_bins, overall)
    for b in range(n_bins):
        sel = diff[which == b]
        if sel.size:
            offsets[b] = (
                overall + wrap_phase_error_pct(np.array([circular_mean_pct(sel) - overall]))[0]
            )
    return PhaseMap((edges[:-1] + edges[1:]) / 2.0, offsets)


def labelled(dataset: Dataset, column: str) -> FloatArray:
    """A label column as floats, NaN outside valid strides."""
    values = dataset.frame[column].to_numpy(dtype=float).copy()
    values[~dataset.frame["stride_valid"].to_numpy(dtype=bool)] = np.nan
    return values


def require_columns(dataset: Dataset, columns: tuple[str, ...], who: str) -> None:
    """Raise a clear error when ``dataset`` lacks a column ``who`` needs."""
    missing = [c for c in columns if c not in dataset.frame.columns]
    if missing:
        raise ParameterError(f"{who}: dataset lacks column(s) {', '.join(missing)}")
    if len(dataset.frame) == 0:
        raise ParameterError(f"{who}: empty dataset")

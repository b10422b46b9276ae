"""Strides within trials, and curves over the gait cycle (mean ± sd over strides).

:func:`stride_curves` resamples every complete stride (``stride_valid``) at ``n_points``
phases 0, 1/n, ... (heel strike excluded at the end) by one ``np.interp`` per column over
keys ``stride_number * 100 + phase_pct``, which keeps consecutive strides continuous across
the heel strike. The data plot, the template fit and the validation all use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY

Array = NDArray[np.float64]


def stride_ids(frame: pd.DataFrame) -> NDArray[np.int64]:
    """A stride number per row, unique over the whole frame; -1 outside valid strides.

    A stride starts where ``phase_pct`` wraps (drops by more than 50 %) or where a valid
    run starts; rows must be in time order within each trial.
    """
    valid = frame["stride_valid"].to_numpy(dtype=bool)
    phase = frame["phase_pct"].to_numpy(dtype=float)
    trial = frame.groupby(list(TRIAL_KEY), sort=False, observed=True).ngroup().to_numpy()
    new_trial = np.r_[True, trial[1:] != trial[:-1]]
    prev_valid = np.r_[False, valid[:-1]]
    wrapped = np.r_[False, np.diff(phase) < -50.0]
    start = valid & (new_trial | ~prev_valid | wrapped)
    ids = np.cumsum(start) - 1
    return np.where(valid, ids, -1).astype(np.int64)


@dataclass(frozen=True)
class StrideCurves:
    """Curves (n_strides, n_points) per column and per-stride metadata."""

    phase_frac: Array
    values: dict[str, Array]
    subject: NDArray[np.str_]
    trial: NDArray[np.str_]
    side: NDArray[np.str_]
    task: NDArray[np.str_]
    speed_mps: Array
    speed_span_mps: Array
    duration_s: Array

    @property
    def n_strides(self) -> int:
        """Number of strides."""
        return int(self.speed_mps.size)

    def select(self, mask: NDArray[np.bool_]) -> StrideCurves:
        """The strides where ``mask`` is true."""
        m = np.asarray(mask, dtype=bool)
        return StrideCurves(
            self.phase_frac,
            {k: v[m] for k, v in self.values.items()},
            self.subject[m], self.trial[m], self.side[m], self.task[m],
            self.speed_mps[m], self.speed_span_mps[m], self.duration_s[m],
        )  # fmt: skip


def stride_curves(
    frame: pd.DataFrame, columns: tuple[str, ...] | list[str], n_points: int = 100
) -> StrideCurves:
    """Resample ``columns`` of every complete stride with at least 4 samples."""
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise KeyError(f"missing column(s) {', '.join(missing)}")
    frame = frame.sort_values([*TRIAL_KEY, "time_s"], kind="stable").reset_index(drop=True)
    ids = stride_ids(frame)
    keep = ids >= 0
    sub = frame.loc[keep]
    sid = ids[keep]
    counts = np.bincount(sid)
    good = counts >= 4
    phase = sub["phase_pct"].to_numpy(float)
    keys = sid * 100.0 + np.clip(phase, 0.0, 99.999)
    order = np.argsort(keys, kind="stable")
    keys = keys[order]
    strides = np.flatnonzero(good)
    grid = np.arange(n_points) / n_points
    query = (strides[:, None] * 100.0 + grid[None, :] * 100.0).ravel()
    values = {
        c: np.interp(query, keys, sub[c].to_numpy(float)[order]).reshape(strides.size, n_points)
        for c in columns
    }
    first = np.r_[0, np.cumsum(counts)[:-1]][strides]
    last = np.cumsum(counts)[strides] - 1
    speed = sub["speed_mps"].to_numpy(float)
    time = sub["time_s"].to_numpy(float)
    sums = np.bincount(sid, weights=speed)[strides]
    vmax = pd.Series(speed).groupby(sid).max().to_numpy()[strides]
    vmin = pd.Series(speed).groupby(sid).min().to_numpy()[strides]
    span = np.maximum(phase[last] - phase[first], 1.0) / 100.0
    meta = {c: sub[c].astype(str).to_numpy()[first] for c in (*TRIAL_KEY, "task")}
    return StrideCurves(
        grid, values, meta["subject"], meta["trial"], meta["side"], meta["task"],
        sums / counts[strides], vmax - vmin, (time[last] - time[first]) / span,
    )  # fmt: skip


def mean_sd_by_speed(
    curves: StrideCurves,
    column: str,
    speed_resolution_mps: float = 0.1,
    max_span_mps: float = 0.05,
) -> dict[float, tuple[Array, Array, int]]:
    """Mean and sd curves of ``column`` over constant-speed strides grouped by speed
    (rounded to the resolution): ``{speed: (mean, sd, n_strides)}``. Strides whose speed
    changes by more than ``max_span_mps`` (ramps) are left out."""
    steady = curves.speed_span_mps <= max_span_mps
    rounded = np.round(curves.speed_mps / speed_resolution_mps) * speed_resolution_mps
    out: dict[float, tuple[Array, Array, int]] = {}
    for speed in np.unique(rounded[steady]):
        sel = steady & (rounded == speed)
        block = curves.values[column][sel]
        sd = block.std(axis=0, ddof=1) if block.shape[0] > 1 else np.zeros(block.shape[1])
        out[round(float(speed), 3)] = (block.mean(axis=0), sd, int(sel.sum()))
    return out

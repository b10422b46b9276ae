"""Per-stride curves of several columns on a common phase grid, vectorised over strides.

Used by the template fit and the validation: every complete stride (``stride_valid``) is
resampled at ``n_points`` phases 0, 1/n, ... (heel strike excluded at the end) by one
``np.interp`` per column over keys ``stride_number * 100 + phase_pct``, which keeps
consecutive strides continuous across the heel strike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY
from anklegait.data.strides import stride_ids

Array = NDArray[np.float64]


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

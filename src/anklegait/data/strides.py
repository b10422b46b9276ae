"""Strides within trials, and curves over the gait cycle (mean ± sd over strides)."""

from __future__ import annotations

import itertools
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
class PhaseCurves:
    """Per-stride curves of one column resampled on a phase grid (0-100 %)."""

    phase_pct: Array  # (n_points,)
    curves: Array  # (n_strides, n_points)
    speed_mps: Array  # (n_strides,) mean speed of each stride
    subject: NDArray[np.str_]  # (n_strides,)
    speed_span_mps: Array  # (n_strides,) max - min speed within the stride


def phase_curves(frame: pd.DataFrame, column: str, n_points: int = 101) -> PhaseCurves:
    """Resample ``column`` of every complete stride onto ``n_points`` phases."""
    ids = stride_ids(frame)
    keep = ids >= 0
    ids, sub = ids[keep], frame.loc[keep]
    grid = np.linspace(0.0, 100.0, n_points)
    phase = sub["phase_pct"].to_numpy(float)
    values = sub[column].to_numpy(float)
    speed = sub["speed_mps"].to_numpy(float)
    subjects = sub["subject"].astype(str).to_numpy()
    bounds = np.flatnonzero(np.r_[True, np.diff(ids) != 0, True])
    curves, speeds, spans, subj = [], [], [], []
    for a, b in itertools.pairwise(bounds):
        if b - a < 4:
            continue
        curves.append(np.interp(grid, phase[a:b], values[a:b]))
        speeds.append(speed[a:b].mean())
        spans.append(np.ptp(speed[a:b]))
        subj.append(subjects[a])
    n = len(curves)
    return PhaseCurves(
        grid,
        np.array(curves).reshape(n, n_points),
        np.array(speeds, dtype=float),
        np.array(subj, dtype=str),
        np.array(spans, dtype=float),
    )


def mean_sd_by_speed(
    curves: PhaseCurves, speed_resolution_mps: float = 0.1, max_span_mps: float = 0.05
) -> dict[float, tuple[Array, Array, int]]:
    """Mean and sd curves of constant-speed strides grouped by speed (rounded to the
    resolution): ``{speed: (mean, sd, n_strides)}``. Strides whose speed changes by more
    than ``max_span_mps`` (ramps) are left out."""
    steady = curves.speed_span_mps <= max_span_mps
    rounded = np.round(curves.speed_mps / speed_resolution_mps) * speed_resolution_mps
    out: dict[float, tuple[Array, Array, int]] = {}
    for speed in np.unique(rounded[steady]):
        sel = steady & (rounded == speed)
        block = curves.curves[sel]
        sd = block.std(axis=0, ddof=1) if block.shape[0] > 1 else np.zeros(block.shape[1])
        out[round(float(speed), 3)] = (block.mean(axis=0), sd, int(sel.sum()))
    return out

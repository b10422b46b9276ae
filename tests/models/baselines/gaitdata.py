"""Helpers of the baseline tests: a gait-like synthetic cohort with known phase (strides of
varying length, two shank harmonics, a speed-dependent cadence per subject, seeded noise)
and checks of causality and row order."""

from __future__ import annotations

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS


def gait_trial(
    subject: str,
    speed_mps: float,
    seed: int,
    duration_s: float = 12.0,
    rate_hz: float = 100.0,
    cadence_scale: float = 1.0,
    noise: float = 1.0,
) -> pd.DataFrame:
    """One trial: phase 0 % at the heel strike, the shank peaking forward just before it."""
    rng = np.random.default_rng(seed)
    stride_hz = cadence_scale * (0.75 + 0.22 * speed_mps)
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    n_strides = int(duration_s * stride_hz) + 3
    durations = rng.normal(1.0 / stride_hz, 0.03 / stride_hz, n_strides)
    starts = np.r_[0.0, np.cumsum(durations)] - rng.uniform(0, durations[0])
    k = np.searchsorted(starts, t, side="right") - 1
    phase = (t - starts[k]) / durations[k]  # 0..1
    amp = 25.0 + 6.0 * speed_mps
    w = 2 * np.pi * phase
    dw = 2 * np.pi / durations[k]
    angle = amp * (np.cos(w + 0.3) + 0.2 * np.cos(2 * w + 1.0)) + 5.0
    rate = -amp * dw * (np.sin(w + 0.3) + 0.4 * np.sin(2 * w + 1.0))
    angle = angle + noise * rng.normal(0, 0.5, t.size)
    rate = rate + noise * rng.normal(0, 5.0, t.size)
    ankle = 10 * np.sin(w + 1.0) + 5 * np.sin(2 * w) + 2.0 * speed_mps * np.cos(w)
    ankle_rate = dw * (10 * np.cos(w + 1.0) + 10 * np.cos(2 * w) - 2.0 * speed_mps * np.sin(w))
    valid = (k >= 0) & (t >= starts[max(k[0], 0) + 1]) & (t < starts[k[-1]])
    return pd.DataFrame(
        {
            "subject": subject,
            "trial": f"v{speed_mps:.1f}",
            "task": "walk" if speed_mps < 2 else "run",
            "side": "right",
            "time_s": t,
            IMU_COLUMNS[0]: angle,
            IMU_COLUMNS[1]: 3 * np.sin(w),
            IMU_COLUMNS[2]: 4 * np.cos(w),
            IMU_COLUMNS[3]: rate,
            IMU_COLUMNS[4]: 3 * dw * np.cos(w),
            IMU_COLUMNS[5]: -4 * dw * np.sin(w),
            "phase_pct": np.where(valid, phase * 100.0, np.nan),
            "speed_mps": speed_mps,
            "ankle_angle_deg": ankle,
            "ankle_velocity_dps": ankle_rate,
            "stride_valid": valid,
        }
    )


def gait_cohort(subjects: list[str], speeds: list[float], seed: int) -> Dataset:
    """Several subjects (own cadence scale) at several speeds."""
    parts = []
    for i, subject in enumerate(subjects):
        scale = 1.0 + 0.06 * (i - len(subjects) / 2) / max(len(subjects), 1)
        for j, v in enumerate(speeds):
            parts.append(gait_trial(subject, v, seed + 100 * i + j, cadence_scale=scale))
    return Dataset(pd.concat(parts, ignore_index=True), {"source": "test-synthetic"})


SPEEDS = [0.8, 1.2, 1.6, 2.5, 3.2, 4.0]


def first_trial(dataset: Dataset) -> Dataset:
    """The first trial of ``dataset`` alone."""
    f = dataset.frame
    key = (f["subject"] == f["subject"].iloc[0]) & (f["trial"] == f["trial"].iloc[0])
    return dataset.select(key.to_numpy())


def assert_causal(estimator: object, dataset: Dataset, k: int, seed: int = 0) -> None:
    """Predictions for the first ``k`` samples of a trial do not change when the IMU signals
    after them are replaced by noise."""
    one = first_trial(dataset)
    before = estimator.predict(one)  # type: ignore[attr-defined]
    changed = one.frame.copy()
    rng = np.random.default_rng(seed)
    for col in IMU_COLUMNS:
        changed.loc[k:, col] = rng.normal(0.0, 50.0, len(changed) - k)
    after = estimator.predict(Dataset(changed))  # type: ignore[attr-defined]
    pd.testing.assert_frame_equal(before.iloc[:k], after.iloc[:k])
    assert not before.iloc[k:].equals(after.iloc[k:]), "the later samples had no effect"


def assert_row_order(estimator: object, dataset: Dataset, seed: int = 0) -> None:
    """Predictions follow the rows of the frame they are given, whatever their order, and
    carry exactly ``outputs_``."""
    pred = estimator.predict(dataset)  # type: ignore[attr-defined]
    assert list(pred.columns) == list(estimator.outputs_)  # type: ignore[attr-defined]
    assert len(pred) == len(dataset.frame)
    order = np.random.default_rng(seed).permutation(len(dataset.frame))
    shuffled = Dataset(dataset.frame.iloc[order].reset_index(drop=True))
    pred_shuffled = estimator.predict(shuffled)  # type: ignore[attr-defined]
    np.testing.assert_allclose(
        pred_shuffled.to_numpy(float), pred.to_numpy(float)[order], equal_nan=True
    )

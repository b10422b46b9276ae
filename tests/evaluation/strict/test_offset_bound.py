"""The per-person offset bound: a subject's constant offset goes, the rest stays."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.evaluation.metrics import compute_metrics
from anklegait.evaluation.strict.offset_bound import offset_removed


def _frame() -> pd.DataFrame:
    t = np.arange(200) / 100.0
    curve = 10.0 * np.sin(2 * np.pi * t)
    return pd.DataFrame(
        {
            "subject": np.repeat(["a", "b"], 100),
            "time_s": t,
            "ankle_angle_deg": curve,
            "ankle_velocity_dps": 20 * np.pi * np.cos(2 * np.pi * t),
            "stride_valid": True,
        }
    )


def test_a_constant_offset_per_subject_is_removed_and_shape_error_stays() -> None:
    frame = _frame()
    pred = frame[["ankle_angle_deg", "ankle_velocity_dps"]].copy()
    pred.loc[frame["subject"] == "a", "ankle_angle_deg"] += 4.0
    pred.loc[frame["subject"] == "b", "ankle_angle_deg"] -= 3.0
    wiggle = np.where(np.arange(200) % 2 == 0, 1.0, -1.0)  # zero mean per subject
    pred["ankle_velocity_dps"] += 7.0 + wiggle
    mask = np.ones(len(frame), bool)
    out = offset_removed(frame, pred, mask)
    assert np.allclose(out["ankle_angle_deg"], frame["ankle_angle_deg"])
    assert np.allclose(out["ankle_velocity_dps"] - frame["ankle_velocity_dps"], wiggle)
    rmse = compute_metrics(frame, out)["rmse"]
    assert rmse["ankle_angle_deg"] == pytest.approx(0.0, abs=1e-9)
    assert rmse["ankle_velocity_dps"] == pytest.approx(1.0)


def test_the_offset_is_the_mean_over_the_scored_rows_only() -> None:
    frame = _frame()
    pred = frame[["ankle_angle_deg", "ankle_velocity_dps"]].copy()
    pred["ankle_angle_deg"] += 2.0
    pred.loc[:9, "ankle_angle_deg"] += 100.0  # outside the mask: not part of the mean
    frame.loc[10:19, "stride_valid"] = False  # not scored either
    pred.loc[10:19, "ankle_angle_deg"] -= 50.0
    frame.loc[20, "ankle_angle_deg"] = np.nan  # no label: not scored
    mask = np.arange(len(frame)) >= 10
    out = offset_removed(frame, pred, mask)
    err = out["ankle_angle_deg"] - frame["ankle_angle_deg"]
    assert np.allclose(err[21:], 0.0)
    assert np.allclose(err[:10], 100.0)  # corrected by the same offset, not scored
    assert list(out.columns) == ["ankle_angle_deg", "ankle_velocity_dps"]

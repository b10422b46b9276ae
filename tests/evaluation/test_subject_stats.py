"""Per-subject RMSE and bootstrap intervals over subjects."""

from __future__ import annotations

import numpy as np
import pandas as pd

from anklegait.evaluation.subject_stats import subject_scores
from tests.models.models_toydata import toy_cohort


def test_pooled_matches_and_interval_brackets_it() -> None:
    frame = toy_cohort(n_subjects=5).frame
    rng = np.random.default_rng(1)
    pred = frame[["phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps"]].copy()
    scale = frame["subject"].map({f"p{i}": 1.0 + i for i in range(5)}).to_numpy()
    pred["ankle_angle_deg"] += rng.normal(0, 1, len(frame)) * scale
    out = subject_scores(frame, pred, n_boot=500, seed=0).to_json()
    err = pred["ankle_angle_deg"] - frame["ankle_angle_deg"]
    assert np.isclose(out["pooled"]["ankle_angle_deg"], np.sqrt(np.mean(err**2)))
    per = [out["per_subject"][f"p{i}"]["ankle_angle_deg"] for i in range(5)]
    assert np.all(np.diff(per) > 0)  # the noisier subjects show as such
    lo, hi = out["ci"]["ankle_angle_deg"]
    assert min(per) < lo < out["pooled"]["ankle_angle_deg"] < hi < max(per)
    again = subject_scores(frame, pred, n_boot=500, seed=0).to_json()
    assert again["ci"] == out["ci"]  # seeded
    half = subject_scores(frame, pred, pd.Series(frame["subject"] == "p0").to_numpy()).to_json()
    assert half["n_subjects"] == 1
    np.testing.assert_allclose(half["ci"]["ankle_angle_deg"], [per[0], per[0]])

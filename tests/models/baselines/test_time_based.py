"""Time-based baseline: event detection, accuracy, causality, row order."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.baselines.time_based import (
    EventDetector,
    TimeBasedEstimator,
    stride_time_estimates,
    time_based_phase,
)
from tests.models.baselines.gaitdata import assert_causal, assert_row_order, first_trial


def test_detector_finds_one_event_per_cycle() -> None:
    t = np.arange(0, 10, 0.01)
    rate = np.cos(2 * np.pi * t) + 0.3 * np.cos(6 * np.pi * t)  # extra wiggles, 1 Hz
    events = EventDetector("max", min_stride_s=0.4).detect(t, rate)
    assert np.allclose(np.diff(t[events]), 1.0, atol=0.011)
    assert events.size in (9, 10)


def test_phase_from_events() -> None:
    t = np.arange(0, 3, 0.1)
    events = np.array([0, 10, 20])
    stride = stride_time_estimates(t, events, n_strides=3, prior_s=2.0)
    assert np.allclose(stride, [2.0, 1.0, 1.0])
    phase = time_based_phase(t, events, stride, event_phase_pct=90.0)
    assert phase[0] == pytest.approx(90.0) and phase[5] == pytest.approx(15.0)  # 90 + 25 wraps
    assert phase[15] == pytest.approx(40.0)


def test_accuracy_on_unseen_subjects(gait_train: Dataset, gait_test: Dataset) -> None:
    est = TimeBasedEstimator().fit(gait_train)
    assert est.event_kind_ in ("max", "min")
    assert est.event_spread_pct_ < 2.0
    m = compute_metrics(gait_test.frame, est.predict(gait_test))
    assert m["rmse"]["phase_pct"] < 2.8
    assert m["relative_error"]["phase_pct"]["within_5"] > 0.9


def test_prior_gives_estimates_earlier(gait_train: Dataset, gait_test: Dataset) -> None:
    one = first_trial(gait_test)
    plain = TimeBasedEstimator().fit(gait_train).predict(one)["phase_pct"]
    prior = TimeBasedEstimator(use_prior=True).fit(gait_train).predict(one)["phase_pct"]
    assert prior.notna().sum() > plain.notna().sum()


def test_causal_and_row_order(gait_train: Dataset, gait_test: Dataset) -> None:
    est = TimeBasedEstimator().fit(gait_train)
    assert_causal(est, gait_test, k=500)
    assert_row_order(est, gait_test)


def test_no_events_is_a_clear_error(gait_train: Dataset) -> None:
    flat = gait_train.frame.copy()
    flat["shank_rate_sagittal_dps"] = 0.0
    with pytest.raises(ValueError, match="no gait events"):
        TimeBasedEstimator().fit(Dataset(flat))

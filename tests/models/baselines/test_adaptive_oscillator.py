"""Adaptive-oscillator baseline: lock-in, accuracy, causality, row order."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.baselines.adaptive_oscillator import (
    AdaptiveOscillatorEstimator,
    run_oscillator,
)
from tests.models.baselines.gaitdata import assert_causal, assert_row_order, first_trial


def test_oscillator_locks_to_a_sine_frequency() -> None:
    t = np.arange(0, 20, 0.01)
    signal = 30 * np.sin(2 * np.pi * 1.3 * t) + 5
    _, omegas = run_oscillator([signal], np.array([0.01]), 2 * np.pi * 1.0, 20.0, 2, 8, 8, 1)
    assert omegas[0][-500:].mean() / (2 * np.pi) == pytest.approx(1.3, rel=0.02)


def test_accuracy_on_unseen_subjects(gait_train: Dataset, gait_test: Dataset) -> None:
    est = AdaptiveOscillatorEstimator().fit(gait_train)
    m = compute_metrics(gait_test.frame, est.predict(gait_test))
    assert m["rmse"]["phase_pct"] < 2.0
    freq = est.stride_frequency_hz(gait_test)
    assert np.nanmedian(freq) == pytest.approx(1.1, rel=0.25)


def test_startup_is_nan(gait_train: Dataset) -> None:
    est = AdaptiveOscillatorEstimator(startup_s=2.0).fit(gait_train)
    phase = est.predict(first_trial(gait_train))["phase_pct"].to_numpy()
    assert np.isnan(phase[:200]).all() and np.isfinite(phase[200:]).all()


def test_causal_and_row_order(gait_train: Dataset, gait_test: Dataset) -> None:
    est = AdaptiveOscillatorEstimator().fit(gait_train)
    assert_causal(est, gait_test, k=600)
    assert_row_order(est, gait_test)


def test_fixed_seed_regression(gait_train: Dataset) -> None:
    a = AdaptiveOscillatorEstimator().fit(gait_train)
    b = AdaptiveOscillatorEstimator().fit(gait_train)
    assert a.omega0_rps_ == b.omega0_rps_
    np.testing.assert_array_equal(a.phase_map_.offsets_pct, b.phase_map_.offsets_pct)
    with pytest.raises(ValueError, match="calibrate"):
        AdaptiveOscillatorEstimator(calibrate="x").fit(gait_train)  # type: ignore[arg-type]

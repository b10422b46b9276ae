"""Stance/swing state-machine baseline: event alternation, accuracy, causality, row order."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.baselines.state_machine import (
    StateMachineEstimator,
    alternating_events,
    state_machine_phase,
)
from tests.models.baselines.gaitdata import assert_causal, assert_row_order


def test_alternating_events_drop_repeats() -> None:
    idx, kinds = alternating_events(np.array([0, 100, 130, 200]), np.array([60, 160, 170]))
    assert idx.tolist() == [0, 60, 100, 160, 200]
    assert kinds.tolist() == [0, 1, 0, 1, 0]


def test_phase_runs_between_event_phases() -> None:
    t = np.arange(0, 4, 0.1)
    events, kinds = np.array([0, 6, 10, 16, 20, 26, 30]), np.array([0, 1, 0, 1, 0, 1, 0])
    phase = state_machine_phase(t, events, kinds, (90.0, 50.0), n_strides=3)
    assert np.isnan(phase[:10]).all()  # each state timed once first
    assert phase[20] == pytest.approx(90.0) and phase[23] == pytest.approx(20.0)
    assert phase[26] == pytest.approx(50.0) and phase[28] == pytest.approx(70.0)


def test_accuracy_on_unseen_subjects(gait_train: Dataset, gait_test: Dataset) -> None:
    est = StateMachineEstimator().fit(gait_train)
    m = compute_metrics(gait_test.frame, est.predict(gait_test))
    assert m["rmse"]["phase_pct"] < 1.8


def test_causal_and_row_order(gait_train: Dataset, gait_test: Dataset) -> None:
    est = StateMachineEstimator().fit(gait_train)
    assert_causal(est, gait_test, k=500)
    assert_row_order(est, gait_test)

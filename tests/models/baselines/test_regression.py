"""Fixed-seed regression: every baseline's score on the seeded synthetic cohort is pinned,
so that an unintended change of behaviour shows up (update the numbers deliberately)."""

from __future__ import annotations

import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.baselines import (
    AdaptiveOscillatorEstimator,
    CadenceSpeedEstimator,
    PhasePortraitEstimator,
    StateMachineEstimator,
    TimeBasedEstimator,
)

PINNED = [
    (PhasePortraitEstimator, "phase_pct", 12087, 1.0583913),
    (TimeBasedEstimator, "phase_pct", 12276, 2.1100935),
    (StateMachineEstimator, "phase_pct", 12533, 1.2218109),
    (AdaptiveOscillatorEstimator, "phase_pct", 10275, 1.2793896),
    (CadenceSpeedEstimator, "speed_mps", 12276, 0.13022137),
]


@pytest.mark.parametrize(("cls", "output", "n_samples", "rmse"), PINNED)
def test_pinned_scores(
    gait_train: Dataset, gait_test: Dataset, cls: type, output: str, n_samples: int, rmse: float
) -> None:
    m = compute_metrics(gait_test.frame, cls().fit(gait_train).predict(gait_test))
    assert m["n_samples"] == n_samples
    assert m["rmse"][output] == pytest.approx(rmse, rel=1e-5)

"""Speed-from-cadence baseline: accuracy, outputs, causality, row order."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.baselines.cadence_speed import CadenceSpeedEstimator, stride_features
from tests.models.baselines.gaitdata import assert_causal, assert_row_order


def test_stride_features() -> None:
    t = np.arange(0, 4, 0.01)
    angle = 20 * np.sin(2 * np.pi * t)
    events = np.array([0, 100, 200, 300])
    f = stride_features(t, angle, events, n_strides=2)
    assert np.isnan(f[0]).all()
    assert f[2, 0] == pytest.approx(1.0)
    assert f[2, 1] == pytest.approx(np.radians(40.0), rel=0.01)


@pytest.mark.parametrize(
    ("kwargs", "max_rmse"),
    [({}, 0.2), ({"features": "cadence_range"}, 0.08), ({"regime": "none"}, 0.2)],
)
def test_accuracy_on_unseen_subjects(
    gait_train: Dataset, gait_test: Dataset, kwargs: dict, max_rmse: float
) -> None:
    est = CadenceSpeedEstimator(**kwargs).fit(gait_train)
    m = compute_metrics(gait_test.frame, est.predict(gait_test))
    assert m["outputs"] == ["speed_mps"]  # it does not claim phase or the ankle
    assert m["rmse"]["speed_mps"] < max_rmse
    assert set(est.coef_) == {"walk", "run"}


def test_causal_and_row_order(gait_train: Dataset, gait_test: Dataset) -> None:
    est = CadenceSpeedEstimator().fit(gait_train)
    assert_causal(est, gait_test, k=500)
    assert_row_order(est, gait_test)


def test_bad_parameters(gait_train: Dataset) -> None:
    with pytest.raises(ValueError, match="regime"):
        CadenceSpeedEstimator(regime="guess").fit(gait_train)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="features"):
        CadenceSpeedEstimator(features="x").fit(gait_train)  # type: ignore[arg-type]

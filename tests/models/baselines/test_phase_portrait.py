"""Phase-portrait baseline: accuracy on synthetic gait with known phase, causality, order."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.baselines.phase_portrait import PhasePortraitEstimator
from tests.models.baselines.gaitdata import assert_causal, assert_row_order


@pytest.mark.parametrize(
    ("kwargs", "max_rmse_pct"),
    [
        ({"calibrate": "map"}, 1.6),
        ({"calibrate": "shift"}, 7.0),
        ({"second": "integral", "calibrate": "map"}, 3.5),
    ],
)
def test_accuracy_on_unseen_subjects(
    gait_train: Dataset, gait_test: Dataset, kwargs: dict, max_rmse_pct: float
) -> None:
    est = PhasePortraitEstimator(**kwargs).fit(gait_train)
    m = compute_metrics(gait_test.frame, est.predict(gait_test))
    assert m["outputs"] == ["phase_pct"]
    assert m["rmse"]["phase_pct"] < max_rmse_pct
    assert m["n_samples"] > 0.75 * len(gait_test.frame)


def test_startup_is_nan_then_estimates(gait_train: Dataset) -> None:
    est = PhasePortraitEstimator(startup_s=1.0).fit(gait_train)
    one = gait_train.select((gait_train.frame["trial"] == "v1.2").to_numpy()
                            & (gait_train.frame["subject"] == "a").to_numpy())  # fmt: skip
    phase = est.predict(one)["phase_pct"].to_numpy()
    assert np.isnan(phase[:99]).all() and np.isfinite(phase[100:]).all()
    assert ((phase[100:] >= 0) & (phase[100:] < 100)).all()


def test_causal_and_row_order(gait_train: Dataset, gait_test: Dataset) -> None:
    for second in ("rate", "integral"):
        est = PhasePortraitEstimator(second=second, calibrate="map").fit(gait_train)  # type: ignore[arg-type]
        assert_causal(est, gait_test, k=400)
        assert_row_order(est, gait_test)


def test_bad_parameters_and_input(gait_train: Dataset) -> None:
    with pytest.raises(ValueError, match="second"):
        PhasePortraitEstimator(second="bogus").fit(gait_train)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="startup_s"):
        PhasePortraitEstimator(startup_s=5.0, window_s=2.0).fit(gait_train)
    no_rate = Dataset(gait_train.frame.drop(columns=["shank_rate_sagittal_dps"]))
    with pytest.raises(ValueError, match="shank_rate_sagittal_dps"):
        PhasePortraitEstimator().fit(no_rate)

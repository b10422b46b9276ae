"""NetworkEstimator: protocol, fixed-seed regression, bad input, out-of-range speed."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.schema import LABEL_COLUMNS, DataFormatError
from anklegait.evaluation.metrics import compute_metrics
from anklegait.models.base import GaitEstimator
from anklegait.models.estimator import NetworkEstimator, OutOfRangeWarning
from anklegait.models.networks import NetConfig, default_config
from tests.models.models_toydata import toy_cohort


def _ours(**fields: int) -> NetConfig:
    return default_config("ours", **fields)


def _rmse(truth: Dataset, pred: pd.DataFrame) -> dict[str, float]:
    return dict(compute_metrics(truth.frame, pred)["rmse"])


def test_fit_predict_protocol_and_seed_regression(cohort: Dataset) -> None:
    test = toy_cohort(2, seed=5)
    est = NetworkEstimator(config=_ours(epochs=8), seed=3).fit(cohort)
    assert isinstance(est, GaitEstimator)
    pred = est.predict(test)
    assert list(pred.columns) == list(LABEL_COLUMNS) and pred.index.equals(test.frame.index)
    assert pred["phase_pct"].between(0, 100).all()
    again = NetworkEstimator(config=_ours(epochs=8), seed=3).fit(cohort).predict(test)
    pd.testing.assert_frame_equal(pred, again)  # same seed -> identical
    other = NetworkEstimator(config=_ours(epochs=8), seed=4).fit(cohort).predict(test)
    assert not np.allclose(other.to_numpy(), pred.to_numpy())
    rmse = _rmse(test, pred)
    # the toy gait is learnable: 8 epochs already beat these loose bounds
    assert rmse["phase_pct"] < 5.0 and rmse["speed_mps"] < 0.6
    assert rmse["ankle_angle_deg"] < 5.0 and rmse["ankle_velocity_dps"] < 40.0


def test_ours_beats_paper_on_the_same_budget(cohort: Dataset) -> None:
    test = toy_cohort(2, seed=5)
    ours = _rmse(test, NetworkEstimator(config=_ours(epochs=6), seed=0).fit(cohort).predict(test))
    paper = NetworkEstimator(config=default_config("paper", epochs=6, width=32), seed=0).fit(cohort)
    assert paper.config_.history_s == 0.0
    theirs = _rmse(test, paper.predict(test))
    assert ours["phase_pct"] < theirs["phase_pct"]


def test_bad_input_gives_clear_errors(cohort: Dataset) -> None:
    with pytest.raises(DataFormatError, match=r"missing column.*ankle_angle_deg"):
        NetworkEstimator(config=_ours(epochs=1)).fit(
            Dataset(cohort.frame.drop(columns=["ankle_angle_deg"]))
        )
    bad = cohort.frame.copy()
    bad.loc[3, "shank_rate_coronal_dps"] = np.nan
    with pytest.raises(DataFormatError, match="shank_rate_coronal_dps"):
        NetworkEstimator(config=_ours(epochs=1)).fit(Dataset(bad))
    with pytest.raises(DataFormatError, match="no samples"):
        NetworkEstimator(config=_ours(epochs=1)).fit(Dataset(cohort.frame.iloc[:0]))
    none_valid = cohort.frame.assign(stride_valid=False)
    with pytest.raises(DataFormatError, match="no valid-stride"):
        NetworkEstimator(config=_ours(epochs=1)).fit(Dataset(none_valid))
    with pytest.raises(RuntimeError, match="before fit"):
        NetworkEstimator().predict(cohort)


def test_speed_outside_the_trained_range_is_flagged(cohort: Dataset) -> None:
    est = NetworkEstimator(config=_ours(epochs=1)).fit(cohort)
    assert est.speed_range_mps_ == (1.0, 3.0)
    fast = toy_cohort(1, speeds=(5.0,), seed=2)
    with pytest.warns(OutOfRangeWarning, match=r"5\.00 m/s is outside the trained range"):
        est.predict(fast)
    with warnings.catch_warnings():
        warnings.simplefilter("error", OutOfRangeWarning)
        est.predict(toy_cohort(1, seed=2))  # inside the range: no warning


def test_shank_mean_input_trains_and_predicts(cohort: Dataset) -> None:
    est = NetworkEstimator(config=_ours(epochs=1, shank_mean_tau_s=1.0)).fit(cohort)
    assert est.config_.window.n_inputs == 23 and len(est.input_norm_.mean) == 23
    assert np.isfinite(est.predict(cohort).to_numpy()).all()

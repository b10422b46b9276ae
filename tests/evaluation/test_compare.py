"""Comparing estimators on the same split: "n/a" for outputs an estimator cannot give."""

from __future__ import annotations

import json
from typing import Self

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.evaluation.compare import compare_cv, compare_estimators
from anklegait.models.base import BaseEstimator
from anklegait.models.oracle import OracleEstimator
from anklegait.report.sections.models_tables import comparison_rows, comparison_table


class _LateSpeed(BaseEstimator):
    """Predicts the training mean speed, NaN for the first 100 samples of the frame."""

    outputs_ = ("speed_mps",)

    def fit(self, dataset: Dataset) -> Self:
        self.mean_ = float(dataset.frame["speed_mps"].mean())
        return self

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        out = np.full(len(dataset.frame), self.mean_)
        out[:100] = np.nan
        return pd.DataFrame({"speed_mps": out})


def test_compare_on_common_rows(tiny_frame: pd.DataFrame) -> None:
    ds = Dataset(tiny_frame)
    is_s1 = (tiny_frame["subject"] == "s1").to_numpy()
    train, test = ds.select(is_s1), ds.select(~is_s1)
    ests = {"mean speed": _LateSpeed(), "oracle": OracleEstimator()}
    common = compare_estimators(ests, train, test)
    separate = compare_estimators(ests, train, test, common_rows=False)
    assert common["oracle"]["n_samples"] == common["mean speed"]["n_samples"]
    assert separate["oracle"]["n_samples"] > common["oracle"]["n_samples"]
    assert common["mean speed"]["rmse"]["speed_mps"] > 0.9  # 1 and 3 m/s around a 2 m/s mean
    rows = comparison_rows(common)
    assert rows[0][0] == "mean speed" and rows[0][3] == "n/a" and rows[0][4] != "n/a"
    assert rows[1][4] == "n/a" and rows[1][5] != "n/a"
    header, table = comparison_table(common)
    assert len(header) == len(table[0]) == 3 + 8
    json.dumps(common, allow_nan=False)


def test_compare_cv_on_subject_folds(tiny_frame: pd.DataFrame) -> None:
    ests = {"mean speed": _LateSpeed(), "oracle": OracleEstimator()}
    res = compare_cv(ests, Dataset(tiny_frame), folds=2, split="subjects", seed=0)
    assert set(res) == {"mean speed", "oracle"}
    for merged in res.values():
        assert merged["n_folds"] == 2
        assert merged["pooled"]["n_samples"] == sum(f["n_samples"] for f in merged["folds"])
    assert res["oracle"]["pooled"]["rmse"]["ankle_angle_deg"] < 0.2
    assert ests["oracle"].__dict__ == OracleEstimator().__dict__  # the given ones stay unfitted
    _, rows = comparison_table(res)
    assert rows[0][2] == "100 %"  # common rows: every estimator estimated every scored sample
    alone = compare_cv(ests, Dataset(tiny_frame), folds=2, common_rows=False)
    assert alone["mean speed"]["pooled"]["coverage"] < 1.0

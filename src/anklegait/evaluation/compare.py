"""Several estimators on the same data, the same split and the same metrics.

An estimator that cannot estimate an output shows "n/a" in the table (it is absent from its
metrics, never zero). With ``common_rows=True`` every estimator is scored on the same
samples: those where every estimator gives all of its outputs (start-up samples of the
slowest baseline are dropped for all).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.errors import ParameterError
from anklegait.evaluation.metrics import OUTPUTS, compute_metrics, merge_fold_metrics
from anklegait.models.base import BaseEstimator, GaitEstimator


def predictions_of(
    estimators: Mapping[str, GaitEstimator], train: Dataset, test: Dataset, fit: bool = True
) -> dict[str, pd.DataFrame]:
    """Fit each estimator on ``train`` (unless ``fit`` is false) and predict ``test``."""
    preds: dict[str, pd.DataFrame] = {}
    for name, est in estimators.items():
        model = est.fit(train) if fit else est
        pred = model.predict(test)
        if len(pred) != len(test.frame):
            raise ParameterError(f"{name}: predicted {len(pred)} rows for {len(test.frame)}")
        preds[name] = pred.reset_index(drop=True)
    return preds


def common_mask(preds: Mapping[str, pd.DataFrame], n_rows: int) -> np.ndarray:
    """Rows where every prediction has all of its label columns finite."""
    mask = np.ones(n_rows, bool)
    for pred in preds.values():
        for col in pred.columns:
            if col in OUTPUTS:
                mask &= np.isfinite(pred[col].to_numpy(dtype=float))
    return mask


def compare_estimators(
    estimators: Mapping[str, GaitEstimator],
    train: Dataset,
    test: Dataset,
    common_rows: bool = True,
    fit: bool = True,
) -> dict[str, dict[str, Any]]:
    """Fit every estimator on ``train``, score it on ``test``: ``{name: metrics}``."""
    preds = predictions_of(estimators, train, test, fit=fit)
    truth = test.frame.reset_index(drop=True)
    mask = common_mask(preds, len(truth)) if common_rows else None
    return {name: compute_metrics(truth, pred, mask) for name, pred in preds.items()}


def compare_cv(
    estimators: Mapping[str, BaseEstimator],
    dataset: Dataset,
    folds: int = 5,
    split: str = "subjects",
    seed: int = 0,
    common_rows: bool = True,
    backend: str = "serial",
    test_source: list[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """k-fold comparison on the same folds (:func:`anklegait.evaluation.cv.sweep`: a clone of
    every estimator per fold); ``{name: merge_fold_metrics(...)}``, with ``common_rows``
    re-scored on the test rows where every estimator gives all of its outputs."""
    from anklegait.evaluation.cv import sweep

    names = list(estimators)
    results = sweep(
        [estimators[n] for n in names], dataset, folds, split, seed, backend,
        test_source=test_source,
    )  # fmt: skip
    if not common_rows:
        return {name: res.merged for name, res in zip(names, results, strict=True)}
    truth = results[0].truth()
    preds = {name: res.estimates() for name, res in zip(names, results, strict=True)}
    mask = common_mask(preds, len(truth))
    fold = truth["fold"].to_numpy()
    out = {}
    for name, pred in preds.items():
        per_fold = [
            compute_metrics(
                truth.loc[fold == i].reset_index(drop=True),
                pred.loc[fold == i].reset_index(drop=True),
                mask[fold == i],
            )
            for i in np.unique(fold)
        ]
        out[name] = merge_fold_metrics(per_fold)
    return out

"""Several estimators on the same data, the same split and the same metrics.

An estimator that cannot estimate an output shows "n/a" in the table (it is absent from its
metrics, never zero). With ``common_rows=True`` every estimator is scored on the same
samples: those where every estimator gives all of its outputs (start-up samples of the
slowest baseline are dropped for all).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.models.base import GaitEstimator
from anklegait.models.metrics import OUTPUTS, compute_metrics, merge_fold_metrics


def predictions_of(
    estimators: Mapping[str, GaitEstimator], train: Dataset, test: Dataset, fit: bool = True
) -> dict[str, pd.DataFrame]:
    """Fit each estimator on ``train`` (unless ``fit`` is false) and predict ``test``."""
    preds: dict[str, pd.DataFrame] = {}
    for name, est in estimators.items():
        model = est.fit(train) if fit else est
        pred = model.predict(test)
        if len(pred) != len(test.frame):
            raise ValueError(f"{name}: predicted {len(pred)} rows for {len(test.frame)}")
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


def fold_split(dataset: Dataset, test: np.ndarray) -> tuple[Dataset, Dataset, np.ndarray]:
    """Training set, test trials and the test mask within them, for one fold's test mask.

    Like the networks' CV: trials stay whole (estimators are causal per trial); the test rows
    of a trial that also has training rows (``frames`` split) lose their labels in training.
    """
    frame = dataset.frame.reset_index(drop=True)
    trial_id = frame.groupby(["subject", "trial", "side"], observed=True).ngroup().to_numpy()
    train_frame = frame.copy()
    train_frame["stride_valid"] = frame["stride_valid"].to_numpy(dtype=bool) & ~test
    train_rows = np.isin(trial_id, np.unique(trial_id[~test]))
    test_rows = np.isin(trial_id, np.unique(trial_id[test]))
    train = Dataset(train_frame.loc[train_rows].reset_index(drop=True), dict(dataset.provenance))
    test_ds = Dataset(frame.loc[test_rows].reset_index(drop=True), dict(dataset.provenance))
    return train, test_ds, test[test_rows]


def compare_cv(
    estimators: Mapping[str, GaitEstimator],
    dataset: Dataset,
    folds: int = 5,
    split: str = "subjects",
    seed: int = 0,
    common_rows: bool = True,
) -> dict[str, dict[str, Any]]:
    """k-fold comparison on the networks' folds (``anklegait.models.cv.make_folds``): a fresh
    copy of every (unfitted) estimator per fold; ``{name: merge_fold_metrics(...)}``."""
    from anklegait.models.cv import make_folds

    per_fold: dict[str, list[dict[str, Any]]] = {name: [] for name in estimators}
    for test_mask in make_folds(dataset.frame.reset_index(drop=True), folds, split, seed):
        train, test, mask = fold_split(dataset, test_mask)
        fresh = {name: copy.deepcopy(est) for name, est in estimators.items()}
        preds = predictions_of(fresh, train, test)
        scored = mask & common_mask(preds, len(mask)) if common_rows else mask
        for name, pred in preds.items():
            per_fold[name].append(compute_metrics(test.frame, pred, scored))
    return {name: merge_fold_metrics(f) for name, f in per_fold.items()}

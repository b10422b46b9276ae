"""Several estimators on the same data, the same split and the same metrics.

An estimator that cannot estimate an output shows "n/a" in the table (it is absent from its
metrics, never zero). With ``common_rows=True`` every estimator is scored on the same
samples: those where every estimator gives all of its outputs (start-up samples of the
slowest baseline are dropped for all).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.models.base import GaitEstimator
from anklegait.models.metrics import OUTPUTS, UNITS, compute_metrics, merge_fold_metrics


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


def _coverage_cell(m: Mapping[str, Any]) -> Any:
    cov = m.get("coverage")
    return "n/a" if cov is None else f"{100 * cov:.0f} %"


def comparison_header(stat: str = "rmse") -> list[str]:
    """Header of :func:`comparison_rows`."""
    return ["estimator", "n", "coverage", *[f"{stat.upper()} {o} ({UNITS[o]})" for o in OUTPUTS]]


def comparison_rows(
    results: Mapping[str, Mapping[str, Any]], stat: str = "rmse", digits: int = 3
) -> list[list[Any]]:
    """One row per estimator: name, n_samples, coverage (share of the labelled samples it
    estimated) and ``stat`` per output ("n/a" if absent);
    ``results`` values are :func:`compute_metrics` dicts or merged folds (``pooled`` used)."""
    rows: list[list[Any]] = []
    for name, m in results.items():
        m = m.get("pooled", m)
        cells: list[Any] = [name, int(m["n_samples"]), _coverage_cell(m)]
        for out in OUTPUTS:
            value = m[stat].get(out)
            cells.append("n/a" if value is None else round(float(value), digits))
        rows.append(cells)
    return rows


def comparison_table(
    results: Mapping[str, Mapping[str, Any]], stats: Sequence[str] = ("rmse", "mae")
) -> tuple[list[str], list[list[Any]]]:
    """Header and rows with ``stat output`` columns for every stat (RMSE then MAE)."""
    header = ["estimator", "n", "coverage"]
    for stat in stats:
        header += [f"{stat.upper()} {o} ({UNITS[o]})" for o in OUTPUTS]
    rows = []
    for name, m in results.items():
        m = m.get("pooled", m)
        row: list[Any] = [name, int(m["n_samples"]), _coverage_cell(m)]
        for stat in stats:
            row += comparison_rows({name: m}, stat)[0][3:]
        rows.append(row)
    return header, rows

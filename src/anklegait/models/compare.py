"""Several estimators on the same data, the same split and the same metrics.

An estimator that cannot estimate an output shows "n/a" in the table (it is absent from its
metrics, never zero). With ``common_rows=True`` every estimator is scored on the same
samples: those where every estimator gives all of its outputs (start-up samples of the
slowest baseline are dropped for all).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.models.base import GaitEstimator
from anklegait.models.metrics import OUTPUTS, UNITS, compute_metrics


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


def comparison_header(stat: str = "rmse") -> list[str]:
    """Header of :func:`comparison_rows`."""
    return ["estimator", "n", *[f"{stat.upper()} {o} ({UNITS[o]})" for o in OUTPUTS]]


def comparison_rows(
    results: Mapping[str, Mapping[str, Any]], stat: str = "rmse", digits: int = 3
) -> list[list[Any]]:
    """One row per estimator: name, n_samples and ``stat`` per output ("n/a" if absent)."""
    rows: list[list[Any]] = []
    for name, m in results.items():
        cells: list[Any] = [name, int(m["n_samples"])]
        for out in OUTPUTS:
            value = m[stat].get(out)
            cells.append("n/a" if value is None else round(float(value), digits))
        rows.append(cells)
    return rows


def comparison_table(
    results: Mapping[str, Mapping[str, Any]], stats: Sequence[str] = ("rmse", "mae")
) -> tuple[list[str], list[list[Any]]]:
    """Header and rows with ``stat output`` columns for every stat (RMSE then MAE)."""
    header = ["estimator", "n"]
    for stat in stats:
        header += [f"{stat.upper()} {o} ({UNITS[o]})" for o in OUTPUTS]
    rows = []
    for name, m in results.items():
        row: list[Any] = [name, int(m["n_samples"])]
        for stat in stats:
            row += comparison_rows({name: m}, stat)[0][2:]
        rows.append(row)
    return header, rows

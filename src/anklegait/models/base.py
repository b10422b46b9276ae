"""The estimator interface shared by the networks, the baselines and the oracle.

An estimator is configured by keyword arguments to ``__init__`` (stored, nothing else),
learns in ``fit(dataset)`` (results in attributes ending in ``_``, returns ``self``) and
predicts with ``predict(dataset)``: a DataFrame with the same row order as
``dataset.frame`` and a subset of the label columns; an output the estimator cannot give is
absent (listed in ``outputs_``), a sample it cannot estimate yet (start-up) is NaN.
Predictions are causal: a sample's estimate uses only that trial's samples up to it.
"""

from __future__ import annotations

from typing import Protocol, Self, runtime_checkable

import pandas as pd

from anklegait.data.dataset import Dataset


@runtime_checkable
class GaitEstimator(Protocol):
    """Protocol of every gait estimator."""

    outputs_: tuple[str, ...]

    def fit(self, dataset: Dataset) -> Self:
        """Learn from a labelled dataset; return ``self``."""
        ...

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal estimates for every row of ``dataset.frame`` (columns: ``outputs_``)."""
        ...

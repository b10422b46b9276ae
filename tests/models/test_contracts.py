"""The estimator contract, checked for every estimator we ship (networks, baselines, oracle).

``__init__`` only stores its keyword arguments, every parameter is documented, ``fit``
returns ``self``, ``clone()`` gives an unfitted equal, predictions keep the row order and
are causal (changing a trial's future samples never changes its past estimates).
"""

from __future__ import annotations

import inspect

import numpy as np
import pandas as pd
import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS, LABEL_COLUMNS
from anklegait.models.base import BaseEstimator
from anklegait.models.baselines import default_baselines
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from anklegait.models.oracle import OracleEstimator
from tests.models.models_toydata import toy_cohort

TINY = {"epochs": 1, "width": 8, "epoch_samples": 2000}


def _estimators() -> dict[str, BaseEstimator]:
    return {
        "ours": NetworkEstimator(config=default_config("ours", **TINY)),
        "paper": NetworkEstimator(config=default_config("paper", depth=2, **TINY)),
        **default_baselines(),
        "oracle": OracleEstimator(),
    }


NAMES = list(_estimators())


@pytest.fixture(scope="module")
def train() -> Dataset:
    return toy_cohort(3, speeds=(1.0, 3.0), seed=0)


@pytest.fixture(scope="module")
def test_data() -> Dataset:
    return toy_cohort(2, speeds=(1.0, 3.0), seed=4)


@pytest.fixture(scope="module")
def fitted(train: Dataset) -> dict[str, BaseEstimator]:
    return {name: est.fit(train) for name, est in _estimators().items()}


@pytest.mark.parametrize("name", NAMES)
def test_init_only_stores_its_keyword_arguments(name: str) -> None:
    cls = type(_estimators()[name])
    sig = inspect.signature(cls.__init__)
    params = list(sig.parameters.values())[1:]
    assert params and all(p.kind is p.KEYWORD_ONLY for p in params)
    assert all(p.default is not p.empty for p in params)  # real defaults, stated once
    sentinels = {p.name: object() for p in params}
    est = cls(**sentinels)  # nothing is validated or derived in __init__
    assert vars(est).keys() == sentinels.keys()
    assert all(getattr(est, k) is v for k, v in sentinels.items())


@pytest.mark.parametrize("name", NAMES)
def test_every_parameter_is_documented(name: str) -> None:
    cls = type(_estimators()[name])
    doc = inspect.getdoc(cls) or ""
    missing = [p for p in cls.param_names() if f"{p}:" not in doc and f"{p}," not in doc]
    assert not missing, f"{cls.__name__}: undocumented parameter(s) {missing}"


@pytest.mark.parametrize("name", NAMES)
def test_fit_returns_self_and_clone_is_an_unfitted_equal(name: str, train: Dataset) -> None:
    est = _estimators()[name]
    assert est.fit(train) is est and est.fitted_attributes()
    twin = est.clone()
    assert type(twin) is type(est) and twin is not est
    assert twin.get_params() == est.get_params()
    assert twin.fitted_attributes() == {}


@pytest.mark.parametrize("name", NAMES)
def test_predictions_keep_the_row_order(
    name: str, fitted: dict[str, BaseEstimator], test_data: Dataset
) -> None:
    est = fitted[name]
    pred = est.predict(test_data)
    assert len(pred) == len(test_data.frame)
    assert set(pred.columns) == set(est.outputs_) <= set(LABEL_COLUMNS)
    perm = np.random.default_rng(0).permutation(len(test_data.frame))
    shuffled = Dataset(test_data.frame.iloc[perm].reset_index(drop=True))
    again = est.predict(shuffled)
    np.testing.assert_allclose(
        again[list(est.outputs_)].to_numpy(),
        pred[list(est.outputs_)].to_numpy()[perm],
        rtol=1e-5,
        atol=1e-4,
    )


@pytest.mark.parametrize("name", NAMES)
def test_predictions_are_causal(
    name: str, fitted: dict[str, BaseEstimator], test_data: Dataset
) -> None:
    est = fitted[name]
    frame = test_data.frame
    future = (frame["time_s"] > 3.0).to_numpy()
    changed = frame.copy()
    rng = np.random.default_rng(1)
    for col in [*IMU_COLUMNS, *LABEL_COLUMNS]:
        values = changed[col].to_numpy(dtype=float, copy=True)
        values[future] = values[future][::-1] * 1.7 + rng.normal(0, 5, future.sum())
        changed[col] = values
    before = est.predict(test_data)
    after = est.predict(Dataset(changed))
    past = ~future
    pd.testing.assert_frame_equal(
        after.loc[past].reset_index(drop=True), before.loc[past].reset_index(drop=True)
    )
    changed_any = not np.allclose(
        after.loc[future].to_numpy(dtype=float), before.loc[future].to_numpy(dtype=float),
        equal_nan=True,
    )  # fmt: skip
    assert changed_any  # the test would see a change if the past read the future

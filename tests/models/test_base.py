"""The estimator base class: parameters from the signature, nested config fields, clone."""

from __future__ import annotations

import pytest

from anklegait.data.dataset import Dataset
from anklegait.models.baselines import TimeBasedEstimator
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import OURS, PAPER, default_config


def test_params_come_from_the_signature_with_real_defaults() -> None:
    est = NetworkEstimator()
    assert NetworkEstimator.param_names() == ("config", "seed", "threads", "progress")
    assert est.get_params(deep=False) == {
        "config": OURS,
        "seed": 0,
        "threads": 1,
        "progress": False,
    }
    deep = est.get_params()
    assert deep["width"] == OURS.width == 192 and deep["arch"] == "ours"
    assert repr(NetworkEstimator(seed=3)) == "NetworkEstimator(seed=3)"


def test_set_params_replaces_config_fields_and_validates() -> None:
    est = NetworkEstimator(config=PAPER)
    assert est.set_params(width=48, seed=2) is est
    assert est.config == default_config("paper", width=48) and est.seed == 2
    with pytest.raises(ValueError, match="width must be >= 1"):
        est.set_params(width=0)
    with pytest.raises(ValueError, match="unknown parameter 'colour'"):
        est.set_params(colour=1)
    base = TimeBasedEstimator().set_params(n_strides=5)
    assert base.n_strides == 5


def test_clone_is_unfitted_and_equal(cohort: Dataset) -> None:
    est = NetworkEstimator(config=default_config("ours", epochs=1, width=8), seed=4).fit(cohort)
    twin = est.clone()
    assert twin.get_params() == est.get_params() and twin is not est
    assert twin.fitted_attributes() == {} and "net_" in est.fitted_attributes()
    copy = est.fitted_copy()
    assert copy.net_ is not est.net_
    mine, theirs = copy.net_.state_dict(), est.net_.state_dict()
    assert mine.keys() == theirs.keys()
    assert all((mine[k] == theirs[k]).all() and mine[k] is not theirs[k] for k in mine)

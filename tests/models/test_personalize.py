"""Fine-tuning on a wearer's first 40 % improves their last 60 %; the original is untouched."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch

from anklegait.data.dataset import Dataset
from anklegait.data.schema import DataFormatError
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from anklegait.models.personalize import (
    PersonalizeConfig,
    personalization_protocol,
    personalize,
    time_fraction,
)
from tests.models.models_toydata import toy_trial


def test_time_fraction_spans_each_trial(cohort: Dataset) -> None:
    frac = time_fraction(cohort.frame)
    assert frac.min() == 0.0 and frac.max() == 1.0
    first = cohort.frame.groupby(["subject", "trial"]).head(1).index
    assert np.all(frac[first] == 0.0)


def test_personalisation_helps_an_odd_wearer(cohort: Dataset) -> None:
    est = NetworkEstimator(config=default_config("ours", epochs=6), seed=0).fit(cohort)
    odd = pd.concat(
        [toy_trial("odd", v, gain=1.3, offset_deg=8.0, seed=9) for v in (1.0, 3.0)],
        ignore_index=True,
    )
    before = est.predict(cohort)
    res = personalization_protocol(est, Dataset(odd), PersonalizeConfig(epochs=15))
    assert (
        res["personalized"]["rmse"]["ankle_angle_deg"]
        < 0.7 * (res["population"]["rmse"]["ankle_angle_deg"])
    )
    assert res["wall_s_per_subject"]["odd"] < 60.0
    pd.testing.assert_frame_equal(est.predict(cohort), before)  # original unchanged


def test_personalize_records_provenance_and_rejects_bad_data(cohort: Dataset) -> None:
    est = NetworkEstimator(config=default_config("ours", epochs=1, width=16)).fit(cohort)
    calib = Dataset(toy_trial("w", 1.0, duration_s=3.0))
    tuned = personalize(est, calib, PersonalizeConfig(epochs=2))
    assert tuned.provenance_["personalized_on"]["subjects"] == ["w"]
    assert len(tuned.history_) == len(est.history_) + 2
    with pytest.raises(DataFormatError, match="calibration data: no samples"):
        personalize(est, Dataset(calib.frame.iloc[:0]))
    with pytest.raises(ValueError, match="calib_fraction"):
        PersonalizeConfig(calib_fraction=1.0)
    with pytest.raises(ValueError, match="layers"):
        PersonalizeConfig(layers="some")
    frozen = personalize(est, calib, PersonalizeConfig(epochs=2, layers="stage2"))
    assert all(
        torch.equal(a, b)
        for a, b in zip(frozen.net_.stage1.parameters(), est.net_.stage1.parameters(), strict=True)
    )

"""Fine-tuning on a wearer's first 40 % improves their last 60 %; the original is untouched."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import torch

from anklegait.data.dataset import Dataset
from anklegait.data.schema import DataFormatError
from anklegait.evaluation.cv import personalization_protocol
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from anklegait.models.personalize import PersonalizeConfig, personalize, time_fraction
from tests.models.models_toydata import toy_cohort, toy_trial


@pytest.fixture(scope="module")
def population() -> NetworkEstimator:
    """A small population model of the toy cohort (shared by the guard tests)."""
    return NetworkEstimator(config=default_config("ours", epochs=6, width=64), seed=0).fit(
        toy_cohort()
    )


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


def _wearer(first_offset_deg: float, last_offset_deg: float) -> Dataset:
    """A calibration walk whose ankle offset is ``first_offset_deg`` until 75 % of each trial
    and ``last_offset_deg`` after (equal: a steady wearer; different: a strap that slipped)."""
    frame = pd.concat(
        [toy_trial("w", v, offset_deg=first_offset_deg, seed=5) for v in (1.0, 3.0)],
        ignore_index=True,
    )
    late = time_fraction(frame) >= 0.75
    frame.loc[late, "ankle_angle_deg"] += last_offset_deg - first_offset_deg
    return Dataset(frame)


def test_guard_keeps_the_population_model_when_the_fine_tune_hurts(
    population: NetworkEstimator,
) -> None:
    calib = _wearer(10.0, -10.0)  # the first 75 % teaches +10 deg, the last 25 % shows -10
    tuned = personalize(population, calib, PersonalizeConfig(epochs=10, guard_tail=0.25))
    guard = tuned.provenance_["personalized_on"]["guard"]
    assert guard["kept"] == "population"
    assert guard["population_loss"] < guard["fine_tune_loss"]
    pd.testing.assert_frame_equal(tuned.predict(calib), population.predict(calib))


def test_guard_keeps_the_fine_tune_when_it_helps(population: NetworkEstimator) -> None:
    calib = _wearer(10.0, 10.0)
    cfg = PersonalizeConfig(epochs=10, guard_tail=0.25)
    tuned = personalize(population, calib, cfg)
    guard = tuned.provenance_["personalized_on"]["guard"]
    assert guard["kept"] == "fine-tune"
    assert guard["fine_tune_loss"] < 0.5 * guard["population_loss"]
    plain = personalize(population, calib, PersonalizeConfig(epochs=10))  # refit on it all
    pd.testing.assert_frame_equal(tuned.predict(calib), plain.predict(calib))
    candidate = personalize(population, calib, replace(cfg, guard_refit=False))
    assert candidate.provenance_["personalized_on"]["guard"]["kept"] == "fine-tune"
    assert len(candidate.history_) == len(population.history_) + 10
    assert not candidate.predict(calib).equals(plain.predict(calib))  # trained on 75 % only
    with pytest.raises(ValueError, match="guard_tail"):
        PersonalizeConfig(guard_tail=1.0)


def test_pseudo_labels_keep_the_phase_where_the_calibration_has_no_labels(
    population: NetworkEstimator,
) -> None:
    frame = _wearer(8.0, 8.0).frame
    swing = frame["phase_pct"].to_numpy() >= 60.0
    calib = frame.assign(stride_valid=~swing)  # stance strides only, as overground
    calib.loc[swing, "phase_pct"] = np.nan
    calib = Dataset(calib)
    cfg = PersonalizeConfig(epochs=15)
    plain = personalize(population, calib, replace(cfg, pseudo_unlabelled="off"))
    pseudo = personalize(population, calib, cfg)  # the default: recorded labels but phase
    no_angle = personalize(population, calib, replace(cfg, pseudo_unlabelled="no_angle"))
    assert pseudo.provenance_["personalized_on"]["n_pseudo_labelled"] == int(swing.sum())
    assert plain.provenance_["personalized_on"]["n_pseudo_labelled"] == 0

    def swing_phase_rmse(est: NetworkEstimator) -> float:
        err = (est.predict(Dataset(frame))["phase_pct"] - frame["phase_pct"] + 50) % 100 - 50
        return float(np.sqrt(np.mean(err.to_numpy()[swing] ** 2)))

    assert swing_phase_rmse(pseudo) < 0.7 * swing_phase_rmse(plain)
    assert swing_phase_rmse(no_angle) < 0.7 * swing_phase_rmse(plain)
    with pytest.raises(ValueError, match="pseudo_unlabelled"):
        PersonalizeConfig(pseudo_unlabelled="yes")

"""Fold construction, honest splits, backend-independent results (serial, process, Ray)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.schema import DataFormatError
from anklegait.evaluation.cv import cross_validate, make_folds, sweep
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from tests.models.models_toydata import toy_cohort

TINY = NetworkEstimator(config=default_config("ours", epochs=2, width=16))


def test_subject_folds_are_disjoint_and_never_split_a_subject(cohort: Dataset) -> None:
    folds = make_folds(cohort.frame, 2, "subjects", seed=0)
    assert not (folds[0] & folds[1]).any() and (folds[0] | folds[1]).all()
    for m in folds:
        inside = set(cohort.frame.loc[m, "subject"])
        assert inside.isdisjoint(set(cohort.frame.loc[~m, "subject"]))
    trials = make_folds(cohort.frame, 3, "trials", seed=0)
    key = cohort.frame["subject"] + cohort.frame["trial"]
    for m in trials:
        assert set(key[m]).isdisjoint(set(key[~m]))
    frames = make_folds(cohort.frame, 5, "frames", seed=0)
    assert sum(int(m.sum()) for m in frames) == len(cohort.frame)


def test_too_few_subjects_and_unknown_source_are_errors(cohort: Dataset) -> None:
    with pytest.raises(DataFormatError, match=r"4 group.*cannot make 5 folds"):
        make_folds(cohort.frame, 5, "subjects")
    with pytest.raises(DataFormatError, match="no rows of that source"):
        make_folds(cohort.frame, 2, "subjects", test_source=["nosuch"])
    with pytest.raises(ValueError, match="split"):
        make_folds(cohort.frame, 2, "random")


def test_test_source_keeps_other_sources_in_training(cohort: Dataset) -> None:
    real = toy_cohort(2, seed=7).frame.assign(source="real-lab", subject=lambda f: "r" + f.subject)
    pooled = pd.concat([cohort.frame, real], ignore_index=True)
    folds = make_folds(pooled, 2, "subjects", test_source=["LAB"])  # substring, any case
    tested = np.logical_or.reduce(folds)
    assert (pooled.loc[tested, "source"] == "real-lab").all()
    assert tested.sum() == len(real)
    synthetic = cohort.frame.assign(source="synthetic")
    both = pd.concat([synthetic, real], ignore_index=True)
    real_rows = np.logical_or.reduce(make_folds(both, 2, "subjects", test_source=["real"]))
    assert (both.loc[real_rows, "source"] == "real-lab").all()  # "real": not synthetic
    res = cross_validate(TINY, Dataset(both), folds=2, backend="serial", test_source=["real"])
    assert res.merged["pooled"]["n_samples"] == len(real)
    assert set(res.predictions["subject"]) == {"rp0", "rp1"}


def test_serial_and_process_backends_give_identical_results(cohort: Dataset) -> None:
    a = cross_validate(TINY, cohort, folds=2, seed=1, backend="serial")
    b = cross_validate(TINY, cohort, folds=2, seed=1, backend="process", workers=2)
    assert a.folds == b.folds
    pd.testing.assert_frame_equal(a.predictions, b.predictions)
    assert set(a.merged) >= {"pooled", "fold_mean", "fold_sd", "folds"}
    assert a.merged["pooled"]["n_samples"] == len(cohort.frame)


def test_frames_split_tests_every_frame_once(cohort: Dataset) -> None:
    res = sweep([TINY], cohort, 2, "frames", seed=0, backend="serial")[0]
    assert res.merged["pooled"]["n_samples"] == len(cohort.frame)


def test_ray_backend_matches_serial() -> None:
    pytest.importorskip("ray")
    small = toy_cohort(2, speeds=(1.0,), seed=3)
    est = NetworkEstimator(config=default_config("ours", epochs=1, width=8))
    a = cross_validate(est, small, folds=2, backend="serial")
    b = cross_validate(est, small, folds=2, backend="ray", workers=1)
    assert a.folds == b.folds

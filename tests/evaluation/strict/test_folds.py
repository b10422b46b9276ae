"""The strict protocol: the template is re-fitted on the training real subjects per fold."""

import json

import numpy as np
import pytest

from anklegait.data import Dataset
from anklegait.data.schema import DataFormatError
from anklegait.data.synth import synthesize_cohort
from anklegait.evaluation.strict.folds import real_rows, refit_template_cv
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from tests.models.models_toydata import stand_in_real


def test_synthetic_rows_are_dropped_and_real_required():
    real = stand_in_real(3)
    cohort = synthesize_cohort(n_subjects=2, speeds_mps=(1.0,), ramps=False, seed=1)
    pooled = Dataset.concat([cohort, real])
    assert len(real_rows(pooled).frame) == len(real.frame)
    with pytest.raises(DataFormatError, match="real"):
        real_rows(cohort)


def test_each_fold_fits_on_training_subjects_only(monkeypatch):
    import anklegait.data.synth.fit as fit

    real = stand_in_real(4)
    fitted_on: list[set[str]] = []
    original = fit.fit_template_to

    def spy(data, **kw):
        fitted_on.append(set(data.frame["subject"].astype(str)))
        return original(data, **kw)

    monkeypatch.setattr(fit, "fit_template_to", spy)
    net = NetworkEstimator(config=default_config("ours", epochs=1, width=16, epoch_samples=2000))
    out = refit_template_cv(
        net,
        real,
        folds=2,
        backend="serial",
        synth_kwargs={"n_subjects": 3, "speeds_mps": (1.2, 3.0), "ramps": False},
    )
    tested = [set(f["test_subjects"]) for f in out["folds"]]
    assert len(fitted_on) == 2
    for fit_subjects, test_subjects in zip(fitted_on, tested, strict=True):
        assert fit_subjects and test_subjects and not fit_subjects & test_subjects
    assert set().union(*tested) == set(real.subjects)
    assert out["n_folds"] == 2 and out["pooled"]["n_samples"] > 0
    assert np.isfinite(out["pooled"]["rmse"]["ankle_angle_deg"])


def test_strict_options_add_personal_clinic_oracle_rows_with_intervals():
    from anklegait._json import dumps
    from anklegait.evaluation.strict.folds import StrictOptions
    from anklegait.evaluation.strict.rows import (
        ORACLE_LAST60_ROW,
        POPULATION_ROW,
        ROWS_BY_ID,
        VARIANT_ROWS,
        StrictSummary,
    )
    from anklegait.models.personalize import PersonalizeConfig
    from anklegait.streaming.smoothing import SmootherConfig

    real = stand_in_real(4)
    net = NetworkEstimator(config=default_config("ours", epochs=1, width=16, epoch_samples=2000))
    opts = StrictOptions(SmootherConfig(), True, PersonalizeConfig(epochs=1), keep_predictions=True)
    out = refit_template_cv(
        net,
        real,
        folds=2,
        backend="serial",
        synth_kwargs={"n_subjects": 3, "speeds_mps": (1.2, 3.0), "ramps": False},
        options=opts,
    )
    strict = out["strict"]
    assert isinstance(strict, StrictSummary) and set(strict.rows) == set(ROWS_BY_ID)
    pop = strict[POPULATION_ROW]
    assert set(pop.per_subject) == {str(s) for s in real.subjects}
    for out_name, (lo, hi) in pop.ci.items():
        assert lo <= pop.pooled[out_name] <= hi
    # the main pooled figure is the smoothed population row
    assert np.isclose(out["pooled"]["rmse"]["speed_mps"], pop.pooled["speed_mps"])
    assert "speed_mps" not in strict[ORACLE_LAST60_ROW].pooled
    assert strict.personalize_wall_s_per_subject is not None
    assert len(strict.personalize_wall_s_per_subject) == 4
    # the JSON (cv --json): rows keyed by their labels, then the extra fields
    data = json.loads(dumps({k: v for k, v in out.items() if k != "_predictions"}))
    assert list(data["strict"]) == [
        *VARIANT_ROWS,
        "trials_outside_range",
        "personalize_wall_s_per_subject",
    ]
    assert data["strict"][POPULATION_ROW.label]["ci"] == {o: list(c) for o, c in pop.ci.items()}
    assert data["strict_rows"] == {k: list(v) for k, v in VARIANT_ROWS.items()}
    # the held-out rows with the smoothed population outputs (the demo's figures)
    from anklegait.evaluation.metrics import compute_metrics

    pred = out["_predictions"]
    assert set(pred["subject"].astype(str)) == {str(s) for s in real.subjects}
    truth = pred[[c for c in pred.columns if not c.startswith("pred_")]]
    guess = pred[[c for c in pred.columns if c.startswith("pred_")]]
    m = compute_metrics(truth, guess.rename(columns=lambda c: c.removeprefix("pred_")))
    for name in ("phase_pct", "speed_mps", "ankle_angle_deg"):
        assert np.isclose(m["rmse"][name], pop.pooled[name], rtol=1e-6), name

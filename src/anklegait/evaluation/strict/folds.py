"""Leave-real-subjects-out CV with the synthetic template re-fitted in every fold.

The shipped template is fitted on every real subject, so a cohort made from it carries the
held-out subject's mean curves into training. Here each fold fits the template on its
*training* real subjects only (:func:`anklegait.data.synth.fit.fit_template_to`),
synthesises the cohort from it, fits a clone of the estimator on cohort + training real
subjects and scores the held-out real subjects: the strictly unseen-subject protocol.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset, source_labels
from anklegait.data.schema import DataFormatError
from anklegait.evaluation.cv import fold_estimator, make_folds
from anklegait.evaluation.metrics import compute_metrics, merge_fold_metrics
from anklegait.evaluation.strict.rows import VARIANT_ROWS
from anklegait.evaluation.strict.scoring import (
    fold_variants,
    population_predictions,
    summarize_variants,
)
from anklegait.models.base import BaseEstimator
from anklegait.models.personalize import PersonalizeConfig
from anklegait.parallel import parallel_map
from anklegait.streaming.event_phase import PhaseFusionConfig
from anklegait.streaming.smoothing import SmootherConfig

Job = tuple[Dataset, NDArray[np.bool_], BaseEstimator, int, int, dict[str, Any], "StrictOptions"]


@dataclass(frozen=True)
class StrictOptions:
    """What each strict fold scores besides the population model.

    smoother: the causal smoother applied to every network output (``None``: raw outputs,
        as before); the population row is scored after it.
    personalize: also the 40/60 protocol per held-out subject, fine-tune
        (:mod:`anklegait.models.personalize`) and clinic calibration
        (:mod:`anklegait.models.calibration`), plus the oracle fitted on the fold's training
        real subjects; per-subject RMSE and bootstrap intervals over subjects
        (:mod:`anklegait.evaluation.subject_stats`) go to ``strict``.
    personalize_config: fine-tuning settings (``None``: the defaults).
    compare_previous: with ``personalize``, also the fine-tune as it was before issue 11
        (best epoch on the last 20 % of the calibration, starting weights a candidate, no
        smoother), for the before/after row.
    keep_predictions: with the smoother or ``personalize``, also return the held-out rows
        with their population predictions under ``_predictions`` (a DataFrame, not JSON:
        the caller takes it out), e.g. for figures.
    fusion: with the smoother or ``personalize``, also the time-based baseline (fitted on
        the fold's training real subjects) and the population and personalised phase
        fused with its shank-event timing (:mod:`anklegait.models.phase_fusion`); ``None``:
        none of them.
    """

    smoother: SmootherConfig | None = None
    personalize: bool = False
    personalize_config: PersonalizeConfig | None = None
    compare_previous: bool = True
    keep_predictions: bool = False
    fusion: PhaseFusionConfig | None = field(default_factory=PhaseFusionConfig)


def real_rows(dataset: Dataset) -> Dataset:
    """The rows whose source is not ``synthetic`` (the recordings)."""
    keep = source_labels(dataset.frame) != "synthetic"
    if not keep.any():
        raise DataFormatError("refit-template CV needs real (non-synthetic) rows; found none")
    return dataset.select(keep)


def fold_cohort(
    train_real: Dataset, seed: int, synth_kwargs: dict[str, Any] | None = None
) -> Dataset:
    """One strict fold's synthetic cohort: the template re-fitted on the fold's training real
    subjects ``train_real`` (seed ``seed``) and the cohort synthesised from it (seed ``seed``,
    ``synth_kwargs`` for :func:`~anklegait.data.synth.synthesize_cohort`). A fold trains on
    ``Dataset.concat([fold_cohort(train_real, seed), train_real])``."""
    from anklegait.data.synth import synthesize_cohort
    from anklegait.data.synth.fit import fit_template_to

    template, _ = fit_template_to(train_real, seed=seed)
    return synthesize_cohort(seed=seed, template=template, **(synth_kwargs or {}))


def _fold(job: Job) -> dict[str, Any]:
    real, test_mask, estimator, fold, seed, synth_kwargs, opts = job
    train_real, test = real.select(~test_mask), real.select(test_mask)
    t0 = time.perf_counter()
    cohort = fold_cohort(train_real, seed, synth_kwargs)
    est = fold_estimator(estimator, fold).fit(Dataset.concat([cohort, train_real]))
    t_fit = time.perf_counter() - t0
    if opts.smoother is None and not opts.personalize:
        metrics = compute_metrics(test.frame, est.predict(test))
        variants = None
    else:
        variants = fold_variants(est, train_real, test, opts.smoother, opts, seed)
        metrics = compute_metrics(test.frame, variants["population"])
    metrics["test_subjects"] = sorted(test.frame["subject"].astype(str).unique())
    metrics["wall_s"] = time.perf_counter() - t0
    metrics["fit_wall_s"] = t_fit
    if variants is not None:
        metrics["_variants"] = variants
    return metrics


def refit_template_cv(
    estimator: BaseEstimator,
    dataset: Dataset,
    folds: int | None = None,
    seed: int = 0,
    backend: str = "process",
    workers: int | None = None,
    synth_kwargs: dict[str, Any] | None = None,
    options: StrictOptions | None = None,
) -> dict[str, Any]:
    """Merged fold metrics (``pooled``, ``fold_mean``, ...) of the strict protocol.

    Synthetic rows of ``dataset`` are dropped (each fold makes its own cohort); ``folds``
    defaults to one per real subject. ``seed`` seeds the folds and fold ``i``'s template and
    cohort with ``seed + i``; the estimator's own ``seed`` (if any) trains fold ``i`` with
    ``seed + i`` (:func:`~anklegait.evaluation.cv.fold_estimator`), on every backend.
    ``options`` (:class:`StrictOptions`) adds the smoother, personalisation, clinic
    calibration and oracle rows (``strict``: a
    :class:`~anklegait.evaluation.strict.rows.StrictSummary`, per row pooled and per-subject
    RMSE with bootstrap intervals over subjects, written as its ``to_json()`` by
    :mod:`anklegait._json`; ``strict_rows``: each row's label -> (prediction, scope)).
    """
    opts = options or StrictOptions()
    real = real_rows(dataset)
    k = folds or len(real.subjects)
    masks = make_folds(real.frame, k, "subjects", seed)
    jobs: list[Job] = [
        (real, m, estimator, i, seed + i, dict(synth_kwargs or {}), opts)
        for i, m in enumerate(masks)
    ]
    t0 = time.perf_counter()
    per_fold = parallel_map(_fold, jobs, backend=backend, workers=workers)
    variants = [f.pop("_variants") for f in per_fold if "_variants" in f]
    merged = merge_fold_metrics(per_fold)
    if variants:
        merged["strict"] = summarize_variants(variants, seed=seed)
        merged["strict_rows"] = dict(VARIANT_ROWS)
        if opts.keep_predictions:
            merged["_predictions"] = population_predictions(variants)
    if opts.smoother is not None:
        merged["filter"] = opts.smoother.to_dict()
    template = "re-fitted per fold on the training real subjects"
    merged["protocol"] = {"split": "subjects", "folds": k, "seed": seed, "template": template}
    merged["wall_s"] = time.perf_counter() - t0
    return merged

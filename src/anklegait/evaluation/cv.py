"""k-fold cross-validation (and sweeps) of any estimator, fold jobs in parallel.

Splits (``docs/models.md``):

- ``frames``: the paper's protocol, random frames; neighbouring samples of one stride land in
  training and test, so it is optimistic;
- ``trials``: whole trials (both sides of a trial together) per fold;
- ``subjects``: grouped k-fold over subjects, the default and the one we quote.

``test_source`` restricts the test folds to rows of some sources (e.g. the real recordings):
folds are formed over those rows only, every other row (e.g. the synthetic cohort) is
always training data. Every fold fits a :meth:`~anklegait.models.base.BaseEstimator.clone`
of the estimator; an estimator with a ``seed`` parameter trains fold ``i`` with
``seed + i``, so results are identical whatever the backend. This module is the one place
that splits data into folds (:func:`make_folds`) and a fold into training and test data
(:func:`fold_split`).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypedDict, Unpack

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY, Dataset, source_labels
from anklegait.data.schema import LABEL_COLUMNS, DataFormatError
from anklegait.errors import ParameterError
from anklegait.evaluation.metrics import compute_metrics, merge_fold_metrics
from anklegait.models.base import BaseEstimator, OutOfRangeWarning
from anklegait.models.features import check_frame
from anklegait.parallel import parallel_map

if TYPE_CHECKING:
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.personalize import PersonalizeConfig

SPLITS: tuple[str, ...] = ("frames", "trials", "subjects")
DEFAULT_SPLIT = "subjects"


def subject_labels(frame: pd.DataFrame) -> NDArray[np.str_]:
    """Per-row subject identity, qualified by source so two sources never share a subject."""
    subject = frame["subject"].astype(str).to_numpy().astype(str)
    return np.char.add(np.char.add(source_labels(frame), "/"), subject)


def eligible_rows(frame: pd.DataFrame, test_source: list[str] | None) -> NDArray[np.bool_]:
    """Rows that may be tested: all, or those whose source matches one of ``test_source``
    (a case-insensitive substring such as ``Hamner``; ``real`` means every source that is
    not ``synthetic``)."""
    if not test_source:
        return np.ones(len(frame), dtype=bool)
    src = pd.Series(source_labels(frame))
    ok = np.zeros(len(frame), dtype=bool)
    for name in test_source:
        if name.lower() == "real":
            ok |= (src.str.lower() != "synthetic").to_numpy()
        else:
            ok |= src.str.contains(name, case=False, regex=False).to_numpy()
    if not ok.any():
        raise DataFormatError(
            f"--test-source {test_source}: no rows of that source; sources are {sorted(set(src))}"
        )
    return ok


def make_folds(
    frame: pd.DataFrame,
    k: int,
    split: str = DEFAULT_SPLIT,
    seed: int = 0,
    test_source: list[str] | None = None,
) -> list[NDArray[np.bool_]]:
    """``k`` disjoint boolean test masks over the eligible rows (seeded)."""
    if split not in SPLITS:
        raise ParameterError(f"split must be one of {SPLITS}, got {split!r}")
    if k < 2:
        raise ParameterError(f"folds must be >= 2, got {k}")
    eligible = eligible_rows(frame, test_source)
    rng = np.random.default_rng(seed)
    if split == "frames":
        idx = np.flatnonzero(eligible)
        if len(idx) < k:
            raise DataFormatError(f"{len(idx)} eligible samples cannot make {k} folds")
        fold_of = np.full(len(frame), -1)
        fold_of[rng.permutation(idx)] = np.arange(len(idx)) % k
    else:
        if split == "subjects":
            keys = subject_labels(frame)
        else:
            trial = frame["trial"].astype(str).to_numpy().astype(str)
            keys = np.char.add(np.char.add(subject_labels(frame), "/"), trial)
        groups = np.unique(keys[eligible])
        if len(groups) < k:
            raise DataFormatError(
                f"split '{split}': {len(groups)} group(s) "
                f"({', '.join(map(str, groups[:6]))}) cannot make {k} folds"
            )
        fold_of_group = dict(zip(rng.permutation(groups), np.arange(len(groups)) % k, strict=True))
        fold_of = np.array([fold_of_group.get(g, -1) for g in keys])
        fold_of[~eligible] = -1
    return [fold_of == i for i in range(k)]


def fold_split(
    dataset: Dataset, test: NDArray[np.bool_]
) -> tuple[Dataset, Dataset, NDArray[np.bool_]]:
    """Training data, test trials and the test mask within them, for one fold's test mask.

    Trials stay whole (estimators are causal per trial): a trial with any training row is
    training data, with the test rows' labels masked (``stride_valid`` false, inputs kept
    so history windows stay intact: the ``frames`` split); a trial with any test row is
    test data."""
    frame = dataset.frame.reset_index(drop=True)
    test = np.asarray(test, dtype=bool)
    if not test.any():
        raise DataFormatError("fold: empty test split")
    trial_id = frame.groupby(list(TRIAL_KEY), observed=True).ngroup().to_numpy()
    train_frame = frame.copy()
    train_frame["stride_valid"] = frame["stride_valid"].to_numpy(dtype=bool) & ~test
    train_rows = np.isin(trial_id, np.unique(trial_id[~test]))
    test_rows = np.isin(trial_id, np.unique(trial_id[test]))
    train = Dataset(train_frame.loc[train_rows].reset_index(drop=True), dict(dataset.provenance))
    if not train.frame["stride_valid"].any():
        raise DataFormatError("fold: empty training split")
    test_ds = Dataset(frame.loc[test_rows].reset_index(drop=True), dict(dataset.provenance))
    return train, test_ds, test[test_rows]


def fold_estimator(estimator: BaseEstimator, fold: int) -> BaseEstimator:
    """An unfitted clone of ``estimator`` for fold ``fold`` (``seed + fold`` if it has a
    ``seed`` parameter)."""
    if not isinstance(estimator, BaseEstimator):
        raise TypeError(
            f"cross-validation needs an estimator with clone() (a BaseEstimator), "
            f"got {type(estimator).__name__}"
        )
    est = estimator.clone()
    if "seed" in est.param_names():
        est.set_params(seed=int(est.get_params()["seed"]) + fold)
    return est


def estimator_params(estimator: BaseEstimator) -> dict[str, Any]:
    """JSON form of an estimator's parameters: its class and ``get_params(deep=False)``
    (dataclass values as dicts)."""
    out: dict[str, Any] = {"estimator": type(estimator).__name__}
    for name, value in estimator.get_params(deep=False).items():
        out[name] = value.to_dict() if hasattr(value, "to_dict") else value
    return out


@dataclass(frozen=True)
class FoldJob:
    """One training/evaluation job: an (unfitted) estimator on one fold (picklable)."""

    dataset: Dataset
    test: NDArray[np.bool_]
    estimator: BaseEstimator
    fold: int
    config_index: int = 0
    personalize: bool = False


@dataclass
class FoldResult:
    """What a fold job returns."""

    fold: int
    config_index: int
    metrics: dict[str, Any]
    predictions: pd.DataFrame
    wall_s: float
    n_train: int
    personal: dict[str, Any] | None = None


def run_fold(job: FoldJob) -> FoldResult:
    """Fit on the rows outside ``job.test`` and evaluate on ``job.test`` (module level so
    the process and Ray backends can pickle it)."""
    t0 = time.perf_counter()
    try:
        train, test, mask = fold_split(job.dataset, job.test)
    except DataFormatError as exc:
        raise DataFormatError(f"fold {job.fold}: {str(exc).removeprefix('fold: ')}") from exc
    est = fold_estimator(job.estimator, job.fold).fit(train)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", OutOfRangeWarning)
        pred = est.predict(test)
    if len(pred) != len(test.frame):
        name = type(est).__name__
        raise ParameterError(f"{name}: predicted {len(pred)} rows for {len(test.frame)}")
    pred = pred.reset_index(drop=True)
    metrics = compute_metrics(test.frame, pred, mask)
    metrics["warnings"] = [str(w.message) for w in caught if w.category is OutOfRangeWarning]
    keep_cols = [*TRIAL_KEY, "time_s", "task", *LABEL_COLUMNS, "stride_valid"]
    if "source" in test.frame.columns:
        keep_cols.append("source")
    out = test.frame.loc[mask, keep_cols].copy()
    for c in LABEL_COLUMNS:
        if c in pred.columns:
            out[f"pred_{c}"] = pred.loc[mask, c].to_numpy()
    out["fold"] = job.fold
    personal = _personal_fold(est, test.frame.loc[mask]) if job.personalize else None
    n_train = getattr(est, "n_train_", int(train.frame["stride_valid"].sum()))
    return FoldResult(
        job.fold,
        job.config_index,
        metrics,
        out.reset_index(drop=True),
        time.perf_counter() - t0,
        int(n_train),
        personal,
    )


def _personal_fold(est: BaseEstimator, test_frame: pd.DataFrame) -> dict[str, Any]:
    """The 40/60 personalisation protocol on a fold's held-out subjects."""
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.personalize import personalize_subjects

    if not isinstance(est, NetworkEstimator):
        raise TypeError(f"personalize: needs a NetworkEstimator, got {type(est).__name__}")

    frame = test_frame.reset_index(drop=True)
    out = personalize_subjects(est, frame, seed=est.seed)
    return {
        "population": compute_metrics(frame, out["population"], out["test"]),
        "personalized": compute_metrics(frame, out["personalized"], out["test"]),
        "wall_s_per_subject": out["wall_s"],
    }


def personalization_protocol(
    est: NetworkEstimator,
    data: Dataset,
    config: PersonalizeConfig | None = None,
    seed: int = 0,
) -> dict[str, Any]:
    """Pooled metrics of the population and the personalised models on the last 60 % (the
    protocol of :func:`anklegait.models.personalize.personalize_subjects`)."""
    from anklegait.models.personalize import personalize_subjects

    frame = data.frame.reset_index(drop=True)
    out = personalize_subjects(est, frame, config, seed)
    return {
        "population": compute_metrics(frame, out["population"], out["test"]),
        "personalized": compute_metrics(frame, out["personalized"], out["test"]),
        "wall_s_per_subject": out["wall_s"],
    }


@dataclass
class CvResult:
    """Per-fold metrics, the merged summary (pooled over all test samples) and predictions."""

    split: str
    folds: list[dict[str, Any]]
    merged: dict[str, Any]
    predictions: pd.DataFrame
    params: dict[str, Any]
    wall_s: float
    fold_wall_s: list[float] = field(default_factory=list)
    personal: dict[str, Any] | None = None

    def truth(self) -> pd.DataFrame:
        """The scored test rows with their labels (``predictions`` without ``pred_*``)."""
        return self.predictions[[c for c in self.predictions.columns if not c.startswith("pred_")]]

    def estimates(self) -> pd.DataFrame:
        """The estimates of the scored test rows, under the label names (``pred_x`` -> ``x``);
        an output the estimator does not give is absent."""
        cols = [f"pred_{c}" for c in LABEL_COLUMNS if f"pred_{c}" in self.predictions.columns]
        return self.predictions[cols].rename(columns=lambda c: c.removeprefix("pred_"))

    def to_json(self) -> dict[str, Any]:
        """The JSON written by ``anklegait cv``: metrics layout under ``pooled``."""
        return {
            "split": self.split,
            "params": self.params,
            "wall_s": self.wall_s,
            "fold_wall_s": self.fold_wall_s,
            **self.merged,
            **({"personalization": self.personal} if self.personal else {}),
        }


class CvOptions(TypedDict, total=False):
    """The keyword arguments of :func:`sweep` after the dataset (defaults there)."""

    folds: int
    split: str
    seed: int
    backend: str
    workers: int | None
    test_source: list[str] | None
    ray_address: str | None
    personalize: bool


def cross_validate(
    estimator: BaseEstimator, dataset: Dataset, **options: Unpack[CvOptions]
) -> CvResult:
    """k-fold CV of ``estimator`` (any :class:`BaseEstimator`): :func:`sweep` of one."""
    return sweep([estimator], dataset, **options)[0]


def sweep(
    estimators: Sequence[BaseEstimator],
    dataset: Dataset,
    folds: int = 5,
    split: str = DEFAULT_SPLIT,
    seed: int = 0,
    backend: str = "process",
    workers: int | None = None,
    test_source: list[str] | None = None,
    ray_address: str | None = None,
    personalize: bool = False,
) -> list[CvResult]:
    """k-fold CV of several estimators on the same folds, all (estimator, fold) jobs in
    parallel on ``backend`` (``workers``, ``ray_address``: :func:`anklegait.parallel.parallel_map`).

    ``seed`` seeds the folds; fold ``i`` fits a clone with ``seed + i`` when the estimator
    has a ``seed``. ``test_source`` limits the test folds to those sources. With
    ``personalize`` (networks only) each fold also runs the 40/60 personalisation protocol
    on its held-out subjects (``CvResult.personal``).
    """
    frame = dataset.frame.reset_index(drop=True)
    check_frame(frame, where="cross-validation data")
    data = Dataset(frame, dict(dataset.provenance))
    masks = make_folds(frame, folds, split, seed, test_source)
    jobs = [
        FoldJob(data, m, est, i, j, personalize)
        for j, est in enumerate(estimators)
        for i, m in enumerate(masks)
    ]
    t0 = time.perf_counter()
    results = parallel_map(
        run_fold, jobs, backend=backend, workers=workers, ray_address=ray_address
    )
    wall = time.perf_counter() - t0
    out = []
    for j, est in enumerate(estimators):
        mine = sorted((r for r in results if r.config_index == j), key=lambda r: r.fold)
        fold_metrics = [r.metrics for r in mine]
        out.append(
            CvResult(
                split=split,
                folds=fold_metrics,
                merged=merge_fold_metrics(fold_metrics),
                predictions=pd.concat([r.predictions for r in mine], ignore_index=True),
                params=estimator_params(est),
                wall_s=wall,
                fold_wall_s=[r.wall_s for r in mine],
                personal=_merge_personal(mine) if personalize else None,
            )
        )
    return out


def _merge_personal(results: list[FoldResult]) -> dict[str, Any]:
    parts = [r.personal for r in results if r.personal]
    walls = {k: v for p in parts for k, v in p["wall_s_per_subject"].items()}
    return {
        "population": merge_fold_metrics([p["population"] for p in parts])["pooled"],
        "personalized": merge_fold_metrics([p["personalized"] for p in parts])["pooled"],
        "wall_s_per_subject": walls,
    }

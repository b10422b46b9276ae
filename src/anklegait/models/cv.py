"""k-fold cross-validation (and sweeps) of :class:`NetworkEstimator`, fold jobs in parallel.

Splits (``docs/models.md``):

- ``frames``: the paper's protocol, random frames; neighbouring samples of one stride land in
  training and test, so it is optimistic;
- ``trials``: whole trials (both sides of a trial together) per fold;
- ``subjects``: grouped k-fold over subjects, the default and the one we quote.

``test_source`` restricts the test folds to rows of some sources (e.g. the real recordings):
folds are formed over those rows only, every other row (e.g. the synthetic cohort) is
always training data. Fold ``i`` trains with seed ``seed + i``, so results are identical
whatever the backend.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset
from anklegait.data.schema import LABEL_COLUMNS, DataFormatError
from anklegait.models.estimator import NetworkEstimator, OutOfRangeWarning
from anklegait.models.features import check_frame
from anklegait.models.metrics import compute_metrics, merge_fold_metrics
from anklegait.parallel import parallel_map

SPLITS: tuple[str, ...] = ("frames", "trials", "subjects")
DEFAULT_SPLIT = "subjects"


def source_labels(frame: pd.DataFrame) -> NDArray[np.str_]:
    """Per-row source name (the ``source`` column, or ``"unknown"``)."""
    if "source" in frame.columns:
        return frame["source"].astype(str).to_numpy().astype(str)
    return np.full(len(frame), "unknown")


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
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    if k < 2:
        raise ValueError(f"folds must be >= 2, got {k}")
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


@dataclass(frozen=True)
class FoldJob:
    """One training/evaluation job: a parameter set on one fold (picklable)."""

    frame: pd.DataFrame
    test: NDArray[np.bool_]
    params: dict[str, Any]
    seed: int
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
    """Train on the rows outside ``job.test`` and evaluate on ``job.test`` (module level so
    the process and Ray backends can pickle it)."""
    t0 = time.perf_counter()
    frame = job.frame
    test = job.test
    if not test.any():
        raise DataFormatError(f"fold {job.fold}: empty test split")
    trial_id = frame.groupby(["subject", "trial", "side"], observed=True).ngroup().to_numpy()
    test_trials = np.isin(trial_id, np.unique(trial_id[test]))
    train_frame = frame.copy()
    # label-mask the test rows (inputs stay, so history windows are intact for frames split)
    train_frame["stride_valid"] = train_frame["stride_valid"].to_numpy(dtype=bool) & ~test
    # trials with any training row stay whole (frames split), the others are dropped
    train_rows = np.isin(trial_id, np.unique(trial_id[~test]))
    train_ds = Dataset(train_frame.loc[train_rows].reset_index(drop=True))
    if not train_ds.frame["stride_valid"].any():
        raise DataFormatError(f"fold {job.fold}: empty training split")
    est = NetworkEstimator(**job.params, seed=job.seed).fit(train_ds)
    test_frame = frame.loc[test_trials].reset_index(drop=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", OutOfRangeWarning)
        pred = est.predict(Dataset(test_frame))
    mask = test[test_trials]
    metrics = compute_metrics(test_frame, pred, mask)
    metrics["warnings"] = [str(w.message) for w in caught if w.category is OutOfRangeWarning]
    keep_cols = ["subject", "trial", "side", "time_s", "task", *LABEL_COLUMNS, "stride_valid"]
    if "source" in test_frame.columns:
        keep_cols.append("source")
    out = test_frame.loc[mask, keep_cols].copy()
    for c in LABEL_COLUMNS:
        out[f"pred_{c}"] = pred.loc[mask, c].to_numpy()
    out["fold"] = job.fold
    personal = _personal_fold(est, test_frame.loc[mask]) if job.personalize else None
    return FoldResult(
        job.fold,
        job.config_index,
        metrics,
        out.reset_index(drop=True),
        time.perf_counter() - t0,
        est.n_train_,
        personal,
    )


def _personal_fold(est: NetworkEstimator, test_frame: pd.DataFrame) -> dict[str, Any]:
    """The 40/60 personalisation protocol on a fold's held-out subjects."""
    from anklegait.models.personalize import personalize_subjects

    frame = test_frame.reset_index(drop=True)
    out = personalize_subjects(est, frame, seed=est.seed)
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


def cross_validate(
    dataset: Dataset,
    params: dict[str, Any] | None = None,
    folds: int = 5,
    split: str = DEFAULT_SPLIT,
    seed: int = 0,
    backend: str = "process",
    workers: int | None = None,
    test_source: list[str] | None = None,
    ray_address: str | None = None,
    personalize: bool = False,
) -> CvResult:
    """k-fold CV of ``NetworkEstimator(**params)``; folds run on ``backend``.

    With ``personalize`` each fold also runs the 40/60 personalisation protocol on its
    held-out subjects (``CvResult.personal``: merged population and personalised metrics).
    """
    return sweep(
        dataset,
        [params or {}],
        folds,
        split,
        seed,
        backend,
        workers,
        test_source,
        ray_address,
        personalize,
    )[0]


def sweep(
    dataset: Dataset,
    param_sets: list[dict[str, Any]],
    folds: int = 5,
    split: str = DEFAULT_SPLIT,
    seed: int = 0,
    backend: str = "process",
    workers: int | None = None,
    test_source: list[str] | None = None,
    ray_address: str | None = None,
    personalize: bool = False,
) -> list[CvResult]:
    """CV of several parameter sets on the same folds; all (set, fold) jobs run in parallel."""
    frame = dataset.frame.reset_index(drop=True)
    check_frame(frame, where="cross-validation data")
    masks = make_folds(frame, folds, split, seed, test_source)
    jobs = [
        FoldJob(frame, m, dict(p), seed + i, i, j, personalize)
        for j, p in enumerate(param_sets)
        for i, m in enumerate(masks)
    ]
    t0 = time.perf_counter()
    results = parallel_map(
        run_fold, jobs, backend=backend, workers=workers, ray_address=ray_address
    )
    wall = time.perf_counter() - t0
    out = []
    for j, p in enumerate(param_sets):
        mine = sorted((r for r in results if r.config_index == j), key=lambda r: r.fold)
        fold_metrics = [r.metrics for r in mine]
        out.append(
            CvResult(
                split=split,
                folds=fold_metrics,
                merged=merge_fold_metrics(fold_metrics),
                predictions=pd.concat([r.predictions for r in mine], ignore_index=True),
                params=dict(p),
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

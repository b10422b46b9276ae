"""The strict protocol repeated over several fold splits.

Which real subjects are held out together moves the strict figures: on two splits of the
13 shared recordings the population ankle RMSE differed by 1.6 deg and the comparison with
the oracle changed sign (docs/research/strict-protocol.md). One split therefore cannot say
whether a model *reliably* meets a target or beats the oracle.
:func:`repeated_refit_template_cv` runs
:func:`~anklegait.evaluation.strict.folds.refit_template_cv` once per seed (split ``s`` draws its
folds, templates, cohorts and training seeds from ``s``, exactly as ``--seed s`` does) and
:func:`summarize_over_splits` reports every strict row as the mean, minimum and maximum of
its pooled RMSE over the splits, how many splits meet each target, and, per split, the
population ankle against the oracle's.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from anklegait.data.dataset import Dataset
from anklegait.errors import ParameterError
from anklegait.evaluation.protocol import TARGETS
from anklegait.evaluation.strict.folds import StrictOptions, refit_template_cv
from anklegait.evaluation.strict.rows import (
    ORACLE_LAST60_ROW,
    ORACLE_RANGE_ROW,
    POP_RANGE_ROW,
    POPULATION_LAST60_ROW,
    ROWS_BY_ID,
    StrictRow,
    StrictSummary,
)
from anklegait.models.base import BaseEstimator

#: (scope, population row, oracle row) for the per-split oracle comparison.
ORACLE_PAIRS: tuple[tuple[str, StrictRow, StrictRow], ...] = (
    ("last60", POPULATION_LAST60_ROW, ORACLE_LAST60_ROW),
    ("last60_range", POP_RANGE_ROW, ORACLE_RANGE_ROW),
)


@dataclass(frozen=True)
class TargetCount:
    """An issue 11 target (RMSE, the output's unit) and the number of splits at or under it."""

    target: float
    met_in: int


@dataclass(frozen=True)
class RowOverSplits:
    """One strict row over the splits: each split's pooled RMSE (in seed order) and their
    mean, minimum and maximum per output; ``targets`` per output for the rows a target set
    counts against (:attr:`StrictRow.target_kind`), else None."""

    per_split: list[dict[str, float]]
    mean: dict[str, float]
    min: dict[str, float]
    max: dict[str, float]
    targets: dict[str, TargetCount] | None = None

    def to_json(self) -> dict[str, Any]:
        """``{"per_split", "mean", "min", "max"[, "targets": {output: {"target",
        "met_in"}}]}``."""
        out: dict[str, Any] = {
            "per_split": [dict(p) for p in self.per_split],
            "mean": dict(self.mean),
            "min": dict(self.min),
            "max": dict(self.max),
        }
        if self.targets is not None:
            out["targets"] = {o: asdict(t) for o, t in self.targets.items()}
        return out


@dataclass(frozen=True)
class OracleSplit:
    """One split and scope: the pooled population and oracle ankle RMSE (deg) and how many
    of the subjects scored in both beat the oracle with the population estimate."""

    seed: int
    scope: str
    population_ankle_deg: float
    oracle_ankle_deg: float
    subjects_beating_oracle: int
    n_subjects: int


@dataclass(frozen=True)
class OverSplits:
    """:func:`summarize_over_splits`: ``rows`` by :attr:`StrictRow.id` (those present in
    every split, in order); JSON (``to_json()``) keyed by the rows' labels."""

    n_splits: int
    seeds: list[int]
    rows: dict[str, RowOverSplits]
    oracle: list[OracleSplit]

    def items(self) -> list[tuple[StrictRow, RowOverSplits]]:
        """(row, its figures over the splits), in order."""
        return [(ROWS_BY_ID[k], v) for k, v in self.rows.items()]

    def to_json(self) -> dict[str, Any]:
        """``{"n_splits", "seeds", "rows": {label: row}, "oracle": [split, ...]}``."""
        return {
            "n_splits": self.n_splits,
            "seeds": list(self.seeds),
            "rows": {ROWS_BY_ID[k].label: v.to_json() for k, v in self.rows.items()},
            "oracle": [asdict(o) for o in self.oracle],
        }


@dataclass(frozen=True)
class RepeatedResult:
    """:func:`repeated_refit_template_cv`: the seeds, each split's
    :func:`~anklegait.evaluation.strict.folds.refit_template_cv` result (predictions
    dropped), the summary over the splits (None without the strict rows) and the wall time
    (s)."""

    seeds: list[int]
    splits: list[dict[str, Any]]
    over_splits: OverSplits | None
    wall_s: float

    def to_json(self) -> dict[str, Any]:
        """``{"seeds", "splits", ["over_splits",] "wall_s"}`` (the ``--json`` of ``cv
        --repeats``; each split's ``strict`` as its ``to_json()``, through
        :mod:`anklegait._json`)."""
        out: dict[str, Any] = {"seeds": list(self.seeds), "splits": self.splits}
        if self.over_splits is not None:
            out["over_splits"] = self.over_splits.to_json()
        out["wall_s"] = self.wall_s
        return out


def split_seeds(seed: int, repeats: int) -> list[int]:
    """The seeds of ``repeats`` fold splits starting at ``seed``: ``seed, seed+1, ...``."""
    if repeats < 1:
        raise ParameterError(f"repeats must be >= 1, got {repeats}")
    return [seed + i for i in range(repeats)]


def _seeded(estimator: BaseEstimator, seed: int) -> BaseEstimator:
    est = estimator.clone()
    if "seed" in est.param_names():
        est.set_params(seed=seed)
    return est


def repeated_refit_template_cv(
    estimator: BaseEstimator,
    dataset: Dataset,
    folds: int | None,
    seeds: Sequence[int],
    backend: str = "process",
    workers: int | None = None,
    synth_kwargs: dict[str, Any] | None = None,
    options: StrictOptions | None = None,
) -> RepeatedResult:
    """The strict protocol once per seed in ``seeds`` and the summary over the splits.

    Split ``s`` is ``refit_template_cv(estimator with seed=s, ..., seed=s)``: the same as
    one ``anklegait cv --refit-template --seed s`` run. The result's ``over_splits``
    (:func:`summarize_over_splits`) is there when the options add the strict rows.
    """
    t0 = time.perf_counter()
    splits = []
    for s in seeds:
        res = refit_template_cv(
            _seeded(estimator, s), dataset, folds, s, backend, workers, synth_kwargs, options
        )
        res.pop("_predictions", None)
        splits.append(res)
    over = None
    if all("strict" in r for r in splits):
        over = summarize_over_splits([r["strict"] for r in splits], seeds)
    return RepeatedResult(list(seeds), splits, over, time.perf_counter() - t0)


def _stats(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    return {"mean": float(a.mean()), "min": float(a.min()), "max": float(a.max())}


def _row_summary(row: StrictRow, pooled: list[Mapping[str, float]]) -> RowOverSplits:
    outputs = [o for o in pooled[0] if all(p.get(o) is not None for p in pooled)]
    stats = {o: _stats([p[o] for p in pooled]) for o in outputs}
    spread = {key: {o: stats[o][key] for o in outputs} for key in ("mean", "min", "max")}
    kind = row.target_kind
    targets = None
    if kind is not None:
        targets = {
            o: TargetCount(t, sum(p[o] <= t for p in pooled))
            for o, t in TARGETS[kind].items()
            if o in outputs
        }
    return RowOverSplits([dict(p) for p in pooled], **spread, targets=targets)


def _oracle_split(strict: StrictSummary, seed: int) -> list[OracleSplit]:
    out = []
    for scope, pop_row, ora_row in ORACLE_PAIRS:
        pop, ora = strict.get(pop_row), strict.get(ora_row)
        if pop is None or ora is None:
            continue
        common = sorted(set(pop.per_subject) & set(ora.per_subject))
        beats = [
            s
            for s in common
            if pop.per_subject[s].rmse["ankle_angle_deg"]
            < ora.per_subject[s].rmse["ankle_angle_deg"]
        ]
        out.append(
            OracleSplit(
                seed=int(seed),
                scope=scope,
                population_ankle_deg=float(pop.pooled["ankle_angle_deg"]),
                oracle_ankle_deg=float(ora.pooled["ankle_angle_deg"]),
                subjects_beating_oracle=len(beats),
                n_subjects=len(common),
            )
        )
    return out


def summarize_over_splits(stricts: Sequence[StrictSummary], seeds: Sequence[int]) -> OverSplits:
    """Each strict row (present in every split) over the splits.

    ``rows[id]``: ``per_split`` (the pooled RMSE of each split, in ``seeds`` order),
    ``mean``/``min``/``max`` per output (the mean is of the splits' pooled RMSEs; each split
    scores every subject once), and for the population and personalised rows on the last
    60 % ``targets[output]`` (the target and the number of splits at or under it).
    ``oracle``: per split and scope, the pooled population and oracle ankle RMSE (deg) and
    the number of subjects whose population ankle beats their oracle's.
    """
    if len(stricts) != len(seeds) or not stricts:
        raise ParameterError(f"{len(stricts)} strict results for {len(seeds)} seeds")
    names = [n for n in stricts[0].rows if all(n in s.rows for s in stricts)]
    return OverSplits(
        n_splits=len(stricts),
        seeds=[int(s) for s in seeds],
        rows={n: _row_summary(ROWS_BY_ID[n], [s.rows[n].pooled for s in stricts]) for n in names},
        oracle=[row for s, sd in zip(stricts, seeds, strict=True) for row in _oracle_split(s, sd)],
    )

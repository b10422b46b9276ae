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
from typing import Any

import numpy as np

from anklegait.data.dataset import Dataset
from anklegait.evaluation.protocol import TARGETS
from anklegait.evaluation.strict.folds import StrictOptions, refit_template_cv
from anklegait.evaluation.strict.rows import VARIANT_ROWS
from anklegait.models.base import BaseEstimator

#: Strict variant (``VARIANT_ROWS``' first field) -> the issue 11 target set it answers to.
TARGET_KIND: dict[str, str] = {
    "population": "population",
    "population_fused": "population",
    "personal": "personalized",
    "personal_fused": "personalized",
}

#: Scopes (``VARIANT_ROWS``' second field) the targets are defined on: the last 60 % of each
#: trial (``last60_range``: of the trials at 0.5-5 m/s).
TARGET_SCOPES: tuple[str, ...] = ("last60", "last60_range")

#: (scope label, population row, oracle row) for the per-split oracle comparison.
ORACLE_PAIRS: tuple[tuple[str, str, str], ...] = tuple(
    (scope, pop, ora)
    for scope in TARGET_SCOPES
    for pop, (pv, ps) in VARIANT_ROWS.items()
    if (pv, ps) == ("population", scope)
    for ora, (ov, os_) in VARIANT_ROWS.items()
    if (ov, os_) == ("oracle", scope)
)


def split_seeds(seed: int, repeats: int) -> list[int]:
    """The seeds of ``repeats`` fold splits starting at ``seed``: ``seed, seed+1, ...``."""
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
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
) -> dict[str, Any]:
    """The strict protocol once per seed in ``seeds`` and the summary over the splits.

    Split ``s`` is ``refit_template_cv(estimator with seed=s, ..., seed=s)``: the same as
    one ``anklegait cv --refit-template --seed s`` run. Returns ``seeds``, ``splits`` (each
    split's full result, predictions dropped), ``over_splits``
    (:func:`summarize_over_splits`, when the options add the strict rows) and ``wall_s``.
    """
    t0 = time.perf_counter()
    splits = []
    for s in seeds:
        res = refit_template_cv(
            _seeded(estimator, s), dataset, folds, s, backend, workers, synth_kwargs, options
        )
        res.pop("_predictions", None)
        splits.append(res)
    out: dict[str, Any] = {"seeds": list(seeds), "splits": splits}
    if all("strict" in r for r in splits):
        out["over_splits"] = summarize_over_splits([r["strict"] for r in splits], seeds)
    out["wall_s"] = time.perf_counter() - t0
    return out


def _rows(strict: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    return {k: v for k, v in strict.items() if isinstance(v, Mapping) and "pooled" in v}


def _stats(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    return {"mean": float(a.mean()), "min": float(a.min()), "max": float(a.max())}


def _row_summary(name: str, pooled: list[Mapping[str, float]]) -> dict[str, Any]:
    outputs = [o for o in pooled[0] if all(p.get(o) is not None for p in pooled)]
    stats = {o: _stats([p[o] for p in pooled]) for o in outputs}
    row: dict[str, Any] = {"per_split": [dict(p) for p in pooled]}
    for key in ("mean", "min", "max"):
        row[key] = {o: stats[o][key] for o in outputs}
    variant, scope = VARIANT_ROWS.get(name, ("", ""))
    kind = TARGET_KIND.get(variant)
    if kind is not None and scope in TARGET_SCOPES:
        row["targets"] = {
            o: {"target": t, "met_in": sum(p[o] <= t for p in pooled)}
            for o, t in TARGETS[kind].items()
            if o in outputs
        }
    return row


def _oracle_split(strict: Mapping[str, Any], seed: int) -> list[dict[str, Any]]:
    out = []
    for scope, pop_name, ora_name in ORACLE_PAIRS:
        if pop_name not in strict or ora_name not in strict:
            continue
        pop, ora = strict[pop_name], strict[ora_name]
        common = sorted(set(pop["per_subject"]) & set(ora["per_subject"]))
        beats = [
            s
            for s in common
            if pop["per_subject"][s]["ankle_angle_deg"] < ora["per_subject"][s]["ankle_angle_deg"]
        ]
        out.append(
            {
                "seed": int(seed),
                "scope": scope,
                "population_ankle_deg": float(pop["pooled"]["ankle_angle_deg"]),
                "oracle_ankle_deg": float(ora["pooled"]["ankle_angle_deg"]),
                "subjects_beating_oracle": len(beats),
                "n_subjects": len(common),
            }
        )
    return out


def summarize_over_splits(
    stricts: Sequence[Mapping[str, Any]], seeds: Sequence[int]
) -> dict[str, Any]:
    """Each strict row (present in every split) over the splits.

    ``rows[name]``: ``per_split`` (the pooled RMSE of each split, in ``seeds`` order),
    ``mean``/``min``/``max`` per output (the mean is of the splits' pooled RMSEs; each split
    scores every subject once), and for the population and personalised rows on the last
    60 % ``targets[output] = {"target", "met_in"}`` (the number of splits at or under the
    target). ``oracle``: per split and scope, the pooled population and oracle ankle RMSE
    (deg) and the number of subjects whose population ankle beats their oracle's.
    """
    if len(stricts) != len(seeds) or not stricts:
        raise ValueError(f"{len(stricts)} strict results for {len(seeds)} seeds")
    per = [_rows(s) for s in stricts]
    names = [n for n in per[0] if all(n in p for p in per)]
    return {
        "n_splits": len(stricts),
        "seeds": [int(s) for s in seeds],
        "rows": {n: _row_summary(n, [p[n]["pooled"] for p in per]) for n in names},
        "oracle": [
            row for s, sd in zip(stricts, seeds, strict=True) for row in _oracle_split(s, sd)
        ],
    }

"""The gait-recognition evaluation of ``anklegait demo``: every estimator on the same folds.

Protocol: folds over the *real* subjects only (``test_source=["real"]``, grouped by
subject; 4 folds in quick mode, 6 in full mode); every fold trains on the synthetic cohort
plus the other real subjects and is scored on its held-out real subjects; metrics are
pooled over all their samples. Without real data the held-out subjects are synthetic ones
(5 folds). The same folds score the paper's network, the baselines and the oracle.

With real data our network is scored under the strict protocol (template re-fitted per
fold, :mod:`.strict.folds`, with the causal smoother, the 40/60 personalisation, the clinic
calibration and the oracle rows), since the shipped template has seen every real subject;
the shipped-template ("leaky") CV of our network runs in full mode only. Without real data
the shipped-template CV (personalised) is the only one. The report section that shows the
result is :mod:`anklegait.report.sections.models`; ``stage_wall_s`` in the summary says
where the time went.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

import pandas as pd

from anklegait._json import write_json
from anklegait.data.dataset import Dataset
from anklegait.evaluation.cv import CvResult, cross_validate, eligible_rows

if TYPE_CHECKING:
    from anklegait.evaluation.strict.rows import StrictSummary
    from anklegait.models.estimator import NetworkEstimator

#: Issue 11 targets on unseen real subjects (RMSE; ``docs/models.md``; issue 3 had 2.5 % for
#: the phase).
TARGETS: dict[str, dict[str, float]] = {
    "population": {
        "phase_pct": 1.5,
        "speed_mps": 0.30,
        "ankle_angle_deg": 5.0,
        "ankle_velocity_dps": 60.0,
    },
    "personalized": {
        "phase_pct": 2.0,
        "speed_mps": 0.08,
        "ankle_angle_deg": 1.8,
        "ankle_velocity_dps": 30.0,
    },
}

#: Folds over the real subjects in quick mode (the demo's budget); full mode uses 6.
QUICK_REAL_FOLDS = 4

#: Row name of the strict protocol (template re-fitted per fold, no leakage).
STRICT = "ours, template re-fitted per fold (strict)"

#: Quick mode (the demo's default) changes the paper's network: 20 epochs of 60 000 drawn
#: samples instead of 200 passes over every sample (it has collapsed to a near-constant
#: output long before, see docs/models.md); ours keeps its documented defaults, so the
#: report shows the numbers we quote (with real data under the strict protocol only).
QUICK_PAPER: dict[str, Any] = {"arch": "paper", "epochs": 20, "epoch_samples": 60_000}


class EvaluationOptions(TypedDict, total=False):
    """The keyword arguments of :func:`evaluate_gait_recognition` after ``workdir`` (defaults
    there), for callers that pass them on."""

    seed: int
    quick: bool
    backend: str
    ours_params: dict[str, Any] | None
    paper_params: dict[str, Any] | None


@dataclass
class GaitEvaluation:
    """Result of :func:`evaluate_gait_recognition`: the network's shipped-template CV (``None``
    in quick mode with real data), every estimator's merged metrics (same folds), the JSON
    summary (also written to ``workdir``), our network's held-out predictions (strict folds
    when real data is given) and the fitting warnings."""

    ours: CvResult | None
    results: dict[str, dict[str, Any]]
    summary: dict[str, Any]
    predictions: pd.DataFrame
    warnings: list[str]


def evaluate_gait_recognition(
    train_datasets: list[Dataset],
    real: Dataset | None,
    workdir: Path,
    seed: int = 0,
    quick: bool = True,
    backend: str = "process",
    ours_params: dict[str, Any] | None = None,
    paper_params: dict[str, Any] | None = None,
) -> GaitEvaluation:
    """Evaluate, compare, personalise and train the default model (saved in ``workdir``).

    ``ours_params``/``paper_params`` replace the networks' settings of the chosen mode (e.g.
    a few epochs for a smoke run of the whole path): fields of
    :class:`~anklegait.models.networks.NetConfig` changed from the defaults of their
    ``arch`` (:func:`network`)."""
    t0 = time.perf_counter()
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    pooled = Dataset.concat(train_datasets) if len(train_datasets) > 1 else train_datasets[0]
    frame = pooled.frame.reset_index(drop=True)
    test_source = ["real"] if real is not None else None
    n_groups = _n_test_subjects(frame, test_source)
    folds = (
        min(n_groups, QUICK_REAL_FOLDS if quick else 6) if real is not None else min(n_groups, 5)
    )
    ours_p: dict[str, Any] = {} if ours_params is None else dict(ours_params)
    paper_p: dict[str, Any] = dict(QUICK_PAPER if quick else {"arch": "paper"})
    paper_p = paper_p if paper_params is None else dict(paper_params)
    from anklegait.models.estimator import network_estimator

    def build(params: dict[str, Any]) -> NetworkEstimator:
        rest = {k: v for k, v in params.items() if k != "arch"}
        return network_estimator(params.get("arch", "ours"), seed=seed, **rest)

    ours_net, paper_net = build(ours_p), build(paper_p)
    ds = Dataset(frame, pooled.provenance)
    kw: dict[str, Any] = {"folds": folds, "seed": seed, "backend": backend}
    stage_s: dict[str, float] = {}
    ours = None
    if real is None or not quick:  # with real data the shipped-template row is leaky
        ours = _timed_cv(stage_s, "ours (shipped template)", ours_net, ds, test_source, kw)
    results: dict[str, dict[str, Any]] = {} if ours is None else {"ours (default)": ours.merged}
    predictions = None if ours is None else ours.predictions
    if real is not None:
        strict = _strict(ours_net, ds, folds, seed, backend, stage_s)
        predictions = strict.pop("_predictions")
        results[STRICT] = strict
    paper = _timed_cv(stage_s, "paper network", paper_net, ds, test_source, kw)
    start = time.perf_counter()
    others, errors = _baselines_and_oracle(ds, test_source, kw)
    stage_s["baselines and oracle"] = time.perf_counter() - start
    results.update({"paper network": paper.merged, **others})
    start = time.perf_counter()
    model_dir = _train_default(ds, ours_net, workdir)
    stage_s["default model (all data)"] = time.perf_counter() - start
    summary = _summary(ours, results, folds, test_source, quick, model_dir, ours_p, paper_p)
    if STRICT in results and "strict" in results[STRICT]:
        _strict_summary(summary, results[STRICT]["strict"])
    summary["errors"] = errors
    summary["stage_wall_s"] = stage_s
    summary["wall_s"] = time.perf_counter() - t0
    write_json(workdir / "models_demo.json", summary)
    warns = sorted({w for f in (ours.folds if ours else []) for w in f.get("warnings", [])})
    assert predictions is not None
    return GaitEvaluation(ours, results, summary, predictions, warns)


def _timed_cv(
    stage_s: dict[str, float],
    name: str,
    est: Any,
    ds: Dataset,
    test_source: list[str] | None,
    kw: dict[str, Any],
) -> CvResult:
    """:func:`cross_validate` (personalised without real data: the strict folds do it with
    real data), its wall time (s) recorded under ``name``."""
    start = time.perf_counter()
    personalize = test_source is None and est.config.arch == "ours"
    res = cross_validate(est, ds, test_source=test_source, personalize=personalize, **kw)
    stage_s[name] = time.perf_counter() - start
    return res


def _strict(
    est: NetworkEstimator,
    ds: Dataset,
    folds: int,
    seed: int,
    backend: str,
    stage_s: dict[str, float],
) -> dict[str, Any]:
    """The strict protocol with the smoother, personalisation, clinic and oracle rows and
    the held-out predictions (``_predictions``)."""
    from anklegait.evaluation.strict.folds import StrictOptions, refit_template_cv
    from anklegait.streaming.smoothing import SmootherConfig

    start = time.perf_counter()
    opts = StrictOptions(
        SmootherConfig(), personalize=True, compare_previous=False, keep_predictions=True
    )
    strict = refit_template_cv(est, ds, folds, seed, backend, options=opts)
    stage_s["ours, strict (template re-fitted per fold)"] = time.perf_counter() - start
    return strict


def _n_test_subjects(frame: pd.DataFrame, test_source: list[str] | None) -> int:
    ok = eligible_rows(frame, test_source)
    return int(frame.loc[ok, "subject"].astype(str).nunique())


def _baselines_and_oracle(
    ds: Dataset, test_source: list[str] | None, kw: dict[str, Any]
) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    """Every baseline and the oracle, cross-validated on the networks' folds (each scored
    on its own rows); a baseline that fails is reported in the errors, not the table."""
    from anklegait.models.baselines import default_baselines
    from anklegait.models.oracle import OracleEstimator

    estimators = {**default_baselines(), "oracle (true phase+speed)": OracleEstimator()}
    out: dict[str, dict[str, Any]] = {}
    errors: dict[str, str] = {}
    for name, est in estimators.items():
        try:
            out[name] = cross_validate(est, ds, test_source=test_source, **kw).merged
        except Exception as exc:  # a baseline failing must not sink the demo
            errors[name] = f"{type(exc).__name__}: {exc}"
    return out, errors


def _train_default(ds: Dataset, est: NetworkEstimator, workdir: Path) -> Path:
    """The deliverable: the default architecture trained on everything, saved."""
    from anklegait.models.io import save_model

    return save_model(est.clone().fit(ds), workdir / "model")


def _rmse(m: dict[str, Any]) -> dict[str, float | None]:
    return dict(m.get("pooled", m)["rmse"])


def _strict_summary(summary: dict[str, Any], strict: StrictSummary) -> None:
    """The targets table's rows from the strict folds (no leakage), with the intervals: on
    all trials, and on the trials inside the specified speed range."""
    from anklegait.evaluation.strict.rows import (
        PERSONAL_LAST60_ROW,
        PERSONAL_RANGE_ROW,
        POP_RANGE_ROW,
        POPULATION_LAST60_ROW,
    )

    summary["population_last60"] = strict[POPULATION_LAST60_ROW].pooled
    summary["personalized_last60"] = strict[PERSONAL_LAST60_ROW].pooled
    for kind, row in (("population", POP_RANGE_ROW), ("personalized", PERSONAL_RANGE_ROW)):
        scored = strict.get(row)
        if scored is not None:
            summary[f"{kind}_last60_range"] = scored.pooled
    summary["targets_protocol"] = "strict (template re-fitted per fold), smoothed outputs"
    summary["strict"] = strict
    summary["personalize_wall_s_per_subject"] = strict.personalize_wall_s_per_subject


def _summary(
    ours: CvResult | None,
    results: dict[str, dict[str, Any]],
    folds: int,
    test_source: list[str] | None,
    quick: bool,
    model_dir: Path,
    ours_params: dict[str, Any],
    paper_params: dict[str, Any],
) -> dict[str, Any]:
    personal = (ours.personal if ours is not None else None) or {}
    return {
        "protocol": {
            "folds": folds,
            "split": "subjects",
            "test_source": test_source or "all (synthetic)",
            "quick": quick,
            "ours_params": ours_params,
            "paper_params": paper_params,
        },
        "rmse": {name: _rmse(m) for name, m in results.items()},
        "population_last60": _rmse(personal["population"]) if personal else None,
        "personalized_last60": _rmse(personal["personalized"]) if personal else None,
        "personalize_wall_s_per_subject": personal.get("wall_s_per_subject"),
        "model_dir": str(model_dir),
    }

"""The gait-recognition evaluation of ``anklegait demo``: every estimator on the same folds.

Protocol: folds over the *real* subjects only (``test_source=["real"]``, grouped by
subject); every fold trains on the synthetic cohort plus the other real subjects and is
scored on its held-out real subjects; metrics are pooled over all their samples. Without
real data the held-out subjects are synthetic ones. The same folds score the paper's
network, the baselines and the oracle; each fold also runs the 40/60 personalisation.
With real data the strict protocol (template re-fitted per fold, :mod:`.template_cv`) runs
too, since the shipped template has seen every real subject. The report section that shows
the result is :mod:`anklegait.report.sections.models`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

import pandas as pd

from anklegait._json import write_json
from anklegait.data.dataset import Dataset
from anklegait.models.cv import CvResult, cross_validate, eligible_rows

if TYPE_CHECKING:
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

#: Row name of the strict protocol (template re-fitted per fold, no leakage).
STRICT = "ours, template re-fitted per fold (strict)"

#: Quick mode (the demo's default) changes only the paper's network: 20 epochs instead of
#: 200 (it has collapsed to a near-constant output long before, see docs/models.md); ours
#: keeps its documented defaults, so the report shows the numbers we quote.
QUICK_PAPER: dict[str, Any] = {"arch": "paper", "epochs": 20}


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
    """Result of :func:`evaluate_gait_recognition`: the network's CV, every estimator's merged
    metrics (same folds) and the JSON summary (also written to ``workdir``)."""

    ours: CvResult
    results: dict[str, dict[str, Any]]
    summary: dict[str, Any]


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
    folds = min(n_groups, 6 if real is not None else 5)
    ours_p = {} if ours_params is None else dict(ours_params)
    paper_p = dict(QUICK_PAPER if quick else {"arch": "paper"})
    paper_p = paper_p if paper_params is None else dict(paper_params)
    ours_net, paper_net = network(ours_p, seed), network(paper_p, seed)
    ds = Dataset(frame, pooled.provenance)
    kw: dict[str, Any] = {"folds": folds, "seed": seed, "backend": backend}
    # the leaky row is not personalised any more: the targets table uses the strict folds
    ours = cross_validate(ours_net, ds, test_source=test_source, personalize=real is None, **kw)
    paper = cross_validate(paper_net, ds, test_source=test_source, **kw)
    others, errors = _baselines_and_oracle(ds, test_source, kw)
    results = {"ours (default)": ours.merged, "paper network": paper.merged, **others}
    if real is not None:
        from anklegait.models.smoothing import SmootherConfig
        from anklegait.models.template_cv import StrictOptions, refit_template_cv

        opts = StrictOptions(SmootherConfig(), personalize=True, compare_previous=False)
        strict = refit_template_cv(ours_net, ds, folds, seed, backend, options=opts)
        results = {"ours (default)": ours.merged, STRICT: strict, **results}
    model_dir = _train_default(ds, ours_net, workdir)
    summary = _summary(ours, results, folds, test_source, quick, model_dir, ours_p, paper_p)
    if STRICT in results and "strict" in results[STRICT]:
        _strict_summary(summary, results[STRICT]["strict"])
    summary["errors"] = errors
    summary["wall_s"] = time.perf_counter() - t0
    write_json(workdir / "models_demo.json", summary)
    return GaitEvaluation(ours, results, summary)


def _n_test_subjects(frame: pd.DataFrame, test_source: list[str] | None) -> int:
    ok = eligible_rows(frame, test_source)
    return int(frame.loc[ok, "subject"].astype(str).nunique())


def network(params: dict[str, Any], seed: int) -> NetworkEstimator:
    """A network of ``params["arch"]`` (default ours) with its other ``NetConfig`` fields
    changed from that architecture's documented defaults."""
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.networks import DEFAULT_ARCH, default_config

    rest = {k: v for k, v in params.items() if k != "arch"}
    config = default_config(params.get("arch", DEFAULT_ARCH), **rest)
    return NetworkEstimator(config=config, seed=seed)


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


def _strict_summary(summary: dict[str, Any], strict: dict[str, Any]) -> None:
    """The targets table's rows from the strict folds (no leakage), with the intervals."""
    pop = strict["population (smoothed), last 60 %"]
    per = strict["personalised fine-tune (smoothed), last 60 %"]
    summary["population_last60"] = pop["pooled"]
    summary["personalized_last60"] = per["pooled"]
    summary["targets_protocol"] = "strict (template re-fitted per fold), smoothed outputs"
    summary["strict"] = strict
    summary["personalize_wall_s_per_subject"] = strict.get("personalize_wall_s_per_subject")


def _summary(
    ours: CvResult,
    results: dict[str, dict[str, Any]],
    folds: int,
    test_source: list[str] | None,
    quick: bool,
    model_dir: Path,
    ours_params: dict[str, Any],
    paper_params: dict[str, Any],
) -> dict[str, Any]:
    personal = ours.personal or {}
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

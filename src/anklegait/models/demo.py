"""The gait-recognition part of ``anklegait demo``: honest evaluation, comparison, report.

Protocol: folds over the *real* subjects only (``test_source=["real"]``, grouped by
subject); every fold trains on the synthetic cohort plus the other real subjects and is
scored on its held-out real subjects; metrics are pooled over all their samples. Without
real data the held-out subjects are synthetic ones. The same folds score the paper's
network, the baselines and the oracle; each fold also runs the 40/60 personalisation.
With real data the strict protocol (template re-fitted per fold, :mod:`.template_cv`) runs
too, since the shipped template has seen every real subject.
"""

from __future__ import annotations

import copy
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.models.cv import CvResult, cross_validate, eligible_rows, make_folds
from anklegait.models.metrics import OUTPUTS, UNITS, compute_metrics, merge_fold_metrics

#: Issue 3 targets on unseen real subjects (RMSE).
TARGETS: dict[str, dict[str, float]] = {
    "population": {
        "phase_pct": 2.5,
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

#: Quick mode (the demo's default): our network with its documented defaults, so the report
#: shows the numbers we quote; the paper's network for 20 epochs instead of 200 (it has
#: collapsed to a near-constant output long before, see docs/models.md).
QUICK_OURS: dict[str, Any] = {}
QUICK_PAPER: dict[str, Any] = {"arch": "paper", "epochs": 20}


def run_demo(
    report: Any,
    train_datasets: list[Dataset],
    real: Dataset | None,
    workdir: Path,
    seed: int = 0,
    quick: bool = True,
    backend: str = "process",
) -> dict[str, Any]:
    """Evaluate, compare, personalise and train the default model; add report sections."""
    t0 = time.perf_counter()
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    pooled = Dataset.concat(train_datasets) if len(train_datasets) > 1 else train_datasets[0]
    frame = pooled.frame.reset_index(drop=True)
    test_source = ["real"] if real is not None else None
    n_groups = _n_test_subjects(frame, test_source)
    folds = min(n_groups, 6 if real is not None else 5)
    ours_p = dict(QUICK_OURS) if quick else {}
    paper_p = dict(QUICK_PAPER) if quick else {"arch": "paper"}
    ds = Dataset(frame, pooled.provenance)
    kw: dict[str, Any] = {"folds": folds, "seed": seed, "backend": backend}
    ours = cross_validate(ds, ours_p, test_source=test_source, personalize=True, **kw)
    paper = cross_validate(ds, paper_p, test_source=test_source, **kw)
    others = _baselines_and_oracle(ds, folds, seed, test_source)
    results = {"ours (default)": ours.merged, "paper network": paper.merged, **others}
    if real is not None:
        from anklegait.models.template_cv import refit_template_cv

        strict = refit_template_cv(ds, ours_p, folds, seed, backend)
        results = {"ours (default)": ours.merged, STRICT: strict, **results}
    model_dir = _train_default(ds, ours_p, seed, workdir)
    summary = _summary(ours, paper, results, folds, test_source, quick, model_dir)
    _report(report, ours, results, summary)
    summary["wall_s"] = time.perf_counter() - t0
    (workdir / "models_demo.json").write_text(json.dumps(summary, indent=2, default=str))
    return summary


def _n_test_subjects(frame: pd.DataFrame, test_source: list[str] | None) -> int:
    ok = eligible_rows(frame, test_source)
    return int(frame.loc[ok, "subject"].astype(str).nunique())


def _baselines_and_oracle(
    ds: Dataset, folds: int, seed: int, test_source: list[str] | None
) -> dict[str, dict[str, Any]]:
    """Every baseline and the oracle on the networks' folds (their own rows scored)."""
    from anklegait.models.baselines import default_baselines
    from anklegait.models.compare import fold_split, predictions_of
    from anklegait.models.oracle import OracleEstimator

    estimators: dict[str, Any] = {**default_baselines(), "oracle (true phase+speed)": None}
    per: dict[str, list[dict[str, Any]]] = {name: [] for name in estimators}
    for mask in make_folds(ds.frame, folds, "subjects", seed, test_source):
        train, test, test_mask = fold_split(ds, mask)
        for name, est in estimators.items():
            fresh = OracleEstimator() if est is None else copy.deepcopy(est)
            try:
                pred = predictions_of({name: fresh}, train, test)[name]
            except Exception as exc:  # a baseline failing must not sink the demo
                per[name].append({"error": f"{type(exc).__name__}: {exc}"})
                continue
            per[name].append(compute_metrics(test.frame, pred, test_mask))
    out = {}
    for name, fold_metrics in per.items():
        ok = [m for m in fold_metrics if "error" not in m]
        if ok:
            out[name] = merge_fold_metrics(ok)
    return out


def _train_default(ds: Dataset, params: dict[str, Any], seed: int, workdir: Path) -> Path:
    """The deliverable: the default architecture trained on everything, saved."""
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.io import save_model

    est = NetworkEstimator(**params, seed=seed).fit(ds)
    return save_model(est, workdir / "model")


def _rmse(m: dict[str, Any]) -> dict[str, float | None]:
    return dict(m.get("pooled", m)["rmse"])


def _summary(
    ours: CvResult,
    paper: CvResult,
    results: dict[str, dict[str, Any]],
    folds: int,
    test_source: list[str] | None,
    quick: bool,
    model_dir: Path,
) -> dict[str, Any]:
    personal = ours.personal or {}
    return {
        "protocol": {
            "folds": folds,
            "split": "subjects",
            "test_source": test_source or "all (synthetic)",
            "quick": quick,
            "ours_params": ours.params,
            "paper_params": paper.params,
        },
        "rmse": {name: _rmse(m) for name, m in results.items()},
        "population_last60": _rmse(personal["population"]) if personal else None,
        "personalized_last60": _rmse(personal["personalized"]) if personal else None,
        "personalize_wall_s_per_subject": personal.get("wall_s_per_subject"),
        "model_dir": str(model_dir),
    }


def _cell(v: float | None) -> Any:
    return "n/a" if v is None else round(float(v), 3)


def _report(
    report: Any, ours: CvResult, results: dict[str, dict[str, Any]], summary: dict[str, Any]
) -> None:
    from anklegait.models.compare import comparison_table
    from anklegait.models.figures import add_gait_section

    proto = summary["protocol"]
    sec = report.section("Gait recognition: held-out subjects")
    sec.text(
        f"{proto['folds']}-fold cross-validation grouped by subject; test subjects from "
        f"{proto['test_source']}; each fold trains on every other subject (synthetic cohort "
        "included) and metrics are pooled over all held-out samples. Our network: "
        f"{json.dumps(proto['ours_params'] or 'documented defaults')}; "
        + (
            "quick mode: the paper network trains 20 epochs instead of 200 (--full)."
            if proto["quick"]
            else "full protocols."
        )
    )
    header, rows = comparison_table(results)
    sec.table(header, rows, "same folds, same metrics; n/a: the estimator has no such output")
    if STRICT in results:
        sec.warning(
            "The shipped synthetic template is fitted on every real subject, so the 'ours "
            "(default)' row (and every other row trained with the synthetic cohort) has seen "
            "the held-out subject's mean curves through it. The strict row re-fits the "
            "template on the training real subjects of each fold (`anklegait cv "
            "--refit-template`): that is the unseen-subject figure to quote."
        )
    warns = sorted({w for f in ours.folds for w in f.get("warnings", [])})
    for w in warns[:5]:
        sec.warning(w)
    _targets_table(sec, summary)
    pred = ours.predictions
    truth = pred[[c for c in pred.columns if not c.startswith("pred_")]]
    guess = pred[[f"pred_{c}" for c in OUTPUTS]].rename(columns=lambda c: c[5:])
    add_gait_section(report, "Gait recognition: ours on held-out subjects", truth, guess,
                     ours.merged["pooled"], prefix="gait_ours")  # fmt: skip


def _targets_table(sec: Any, summary: dict[str, Any]) -> None:
    rows = []
    for kind, key in (("population", "population_last60"), ("personalized", "personalized_last60")):
        got = summary.get(key) or {}
        for out in OUTPUTS:
            value, target = got.get(out), TARGETS[kind][out]
            ok = value is not None and value <= target
            rows.append([kind, out, UNITS[out], _cell(value), target, "yes" if ok else "no"])
    sec.table(
        ["model", "output", "unit", "RMSE (last 60 % of each trial)", "target", "met"],
        rows,
        "personalisation: first 40 % of each held-out trial calibrates, last 60 % tests",
    )
    walls = summary.get("personalize_wall_s_per_subject") or {}
    if walls:
        sec.text(f"fine-tuning time per wearer: max {max(walls.values()):.1f} s "
                 f"(mean {np.mean(list(walls.values())):.1f} s)")  # fmt: skip

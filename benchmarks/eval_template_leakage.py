"""Accuracy check: does fitting the synthetic template on the held-out subject leak?

The shipped template (``template_default.json``) is fitted on all six real subjects. The
quoted leave-one-real-subject-out numbers train on a cohort made from it, so the held-out
subject contributed to the template's mean curves. This script runs both protocols with the
same seeds, folds and estimator:

- ``shipped``: cohort from the shipped template (as ``anklegait cv --test-source real``);
- ``refit``: per fold, the template is re-fitted on the *training* real subjects only and the
  cohort re-synthesised from it (the strictly honest protocol).

Run: ``python benchmarks/eval_template_leakage.py --real DIR [--epochs N] [--workers 2]``
(``DIR`` from ``anklegait data import-opensim``); writes
benchmarks/results/eval_template_leakage.json and prints a table.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import pandas as pd
from rich.console import Console
from rich.table import Table

from anklegait.data import Dataset, read_dataset
from anklegait.data.synth import synthesize_cohort
from anklegait.data.synth.fit import fit_template_to
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.metrics import OUTPUTS, compute_metrics, pool_metrics
from anklegait.parallel import parallel_map

RESULTS = Path(__file__).resolve().parent / "results" / "eval_template_leakage.json"


def _fold(job: tuple[str, int, str, int, int | None]) -> dict[str, Any]:
    real_dir, fold, subject, seed, epochs = job
    real = read_dataset(real_dir)
    is_test = real.frame["subject"].astype(str) == subject
    train_real, test = real.select(~is_test), real.select(is_test)
    t0 = time.perf_counter()
    template, _ = fit_template_to(train_real, seed=seed)
    fit_s = time.perf_counter() - t0
    out: dict[str, Any] = {"subject": subject, "fit_s": fit_s}
    for name, tpl in (("shipped", None), ("refit", template)):
        cohort = synthesize_cohort(seed=seed, template=tpl)
        train = Dataset.concat([cohort, train_real])
        est = NetworkEstimator(seed=seed + fold, epochs=epochs).fit(train)
        pred = est.predict(test)
        out[name] = {"truth": test.frame, "pred": pred}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--real", type=Path, required=True, help="imported real dataset folder")
    parser.add_argument("--epochs", type=int, default=None, help="default: the arch's")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    subjects = read_dataset(args.real).subjects
    jobs = [(str(args.real), i, s, args.seed, args.epochs) for i, s in enumerate(subjects)]
    t0 = time.perf_counter()
    folds = parallel_map(_fold, jobs, backend="process", workers=args.workers)
    wall = time.perf_counter() - t0
    result: dict[str, Any] = {"subjects": subjects, "wall_s": wall, "epochs": args.epochs}
    table = Table(title="leave-one-real-subject-out RMSE, pooled over held-out samples")
    table.add_column("template")
    for out in OUTPUTS:
        table.add_column(out)
    for name in ("shipped", "refit"):
        parts = [(f[name]["truth"], f[name]["pred"]) for f in folds]
        pooled = pool_metrics(parts)
        per_subject = {f["subject"]: compute_metrics(f[name]["truth"], f[name]["pred"])["rmse"]
                       for f in folds}  # fmt: skip
        result[name] = {"pooled_rmse": pooled["rmse"], "n_samples": pooled["n_samples"],
                        "per_subject_rmse": per_subject}  # fmt: skip
        table.add_row(name, *[f"{pooled['rmse'][o]:.3f}" for o in OUTPUTS])
    result["fit_s"] = [f["fit_s"] for f in folds]
    Console().print(table)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2, default=float))
    print(f"wall {wall:.0f} s; wrote {RESULTS}")


if __name__ == "__main__":
    pd.options.mode.copy_on_write = True
    main()

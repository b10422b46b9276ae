"""How does the population ankle on an unseen runner improve with the number of runners in
training? (issue 11: is the population ankle limited by the data or by the model?)

For each runner (a subject with a trial above 2.2 m/s) held out alone, and for k = 1 .. 4
of the other runners (a nested random order per held-out runner, numpy seed 0) beside all
walkers, train as the strict protocol trains a fold (template re-fitted on the training
real subjects, cohort, network; seeds from the held-out runner's index), then score the
smoothed population estimate and the oracle (true phase and speed -> the training
subjects' mean curve) on the held-out runner's last 60 % inside 0.5-5 m/s, on the rows
with a labelled phase (where the oracle reads). Results are cached per (runner, k) in OUT
(``RUNNER_kK.json``) so that a stopped run resumes. One heavy job (20 networks):

    PYTHONPATH=src OMP_NUM_THREADS=1 python experiments/runner_learning_curve.py REAL OUT [WORKERS]

The training set is a strict fold's (:func:`anklegait.evaluation.strict.folds.fold_cohort`
plus the training real subjects). Results: docs/research/learning-curve.md.
"""

from __future__ import annotations

import argparse
import json
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.cv import fold_estimator
from anklegait.evaluation.strict.folds import fold_cohort, real_rows
from anklegait.evaluation.strict.scoring import in_operating_range
from anklegait.models.estimator import network_estimator
from anklegait.models.oracle import OracleEstimator
from anklegait.models.personalize import time_fraction
from anklegait.streaming.smoothing import smooth_predictions

RUN_SPEED_MPS = 2.2
COLS = ("phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps")


def runners_of(real: Dataset) -> list[str]:
    """Subjects with a trial faster than RUN_SPEED_MPS, sorted."""
    top = real.frame.groupby("subject", observed=True)["speed_mps"].max()
    return sorted(str(s) for s in top[top > RUN_SPEED_MPS].index)


def job(args: tuple[str, int, int, list[str], str]) -> None:
    """Train one (held-out runner, k) model and cache its scored RMSE as JSON."""
    data, i, k, train_runners, out = args
    warnings.simplefilter("ignore")
    real = real_rows(read_datasets([Path(data)]))
    subject = real.frame["subject"].astype(str)
    ordered = runners_of(real)
    runners, held = set(ordered), ordered[i]
    keep = ~subject.isin(runners) | subject.isin(train_runners)
    train_real, test = real.select(keep.to_numpy()), real.select((subject == held).to_numpy())
    cohort = fold_cohort(train_real, seed=i)
    est = fold_estimator(network_estimator("ours", seed=0), i)
    est.fit(Dataset.concat([cohort, train_real]))
    frame = test.frame.reset_index(drop=True)
    pred = smooth_predictions(frame, est.predict(Dataset(frame)).reset_index(drop=True))
    oracle = OracleEstimator().fit(train_real).predict(Dataset(frame)).reset_index(drop=True)
    labelled = np.isfinite(frame["phase_pct"].to_numpy(float))  # where the oracle reads
    scored = (time_fraction(frame) >= 0.4) & in_operating_range(frame) & labelled
    result: dict[str, Any] = {"held": held, "k": k, "train_runners": train_runners}
    for name, p in (("population", pred), ("oracle", oracle)):
        cols = [c for c in COLS if c in p.columns]  # the oracle has no phase or speed
        err = p.loc[scored, cols].to_numpy(float) - frame.loc[scored, cols].to_numpy(float)
        if "phase_pct" in cols:
            err[:, 0] = (err[:, 0] + 50.0) % 100.0 - 50.0
        result[name] = {c: float(np.sqrt(np.nanmean(err[:, j] ** 2))) for j, c in enumerate(cols)}
    (Path(out) / f"{held}_k{k}.json").write_text(json.dumps(result, indent=1))
    print(held, k, result["population"]["ankle_angle_deg"], flush=True)


def parser() -> argparse.ArgumentParser:
    """The command line: REAL OUT [WORKERS]."""
    p = argparse.ArgumentParser(
        description="Learning curve of the population ankle on an unseen runner over the "
        "number of runners in training (strict-fold training, cached per runner and k)."
    )
    p.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
    p.add_argument("out", type=Path, help="the result cache (RUNNER_kK.json)")
    p.add_argument("workers", type=int, nargs="?", default=1, help="training processes")
    return p


def rms(s: pd.Series) -> float:
    """Root mean square of ``s``."""
    return float(np.sqrt(np.mean(s.to_numpy(float) ** 2)))


def main(argv: list[str] | None = None) -> None:
    """Train the missing (runner, k) models, then print the table and the curve."""
    args = parser().parse_args(argv)
    data, out, workers = str(args.real), Path(args.out), int(args.workers)
    out.mkdir(parents=True, exist_ok=True)
    real = real_rows(read_datasets([Path(data)]))
    runners = runners_of(real)
    rng = np.random.default_rng(0)
    jobs = []
    for i, held in enumerate(runners):
        others = [r for r in runners if r != held]
        order = [others[j] for j in rng.permutation(len(others))]
        for k in range(1, len(others) + 1):
            if not (out / f"{held}_k{k}.json").exists():
                jobs.append((data, i, k, order[:k], str(out)))
    with ProcessPoolExecutor(workers) as ex:
        list(ex.map(job, jobs))
    rows = [json.loads(p.read_text()) for p in sorted(out.glob("*_k*.json"))]
    table = pd.DataFrame(
        [
            {"held": r["held"], "k": r["k"], "model": m, **r[m]}
            for r in rows
            for m in ("population", "oracle")
        ]
    )
    print(table.round(3).to_string(index=False))
    curve = table.groupby(["model", "k"])[list(COLS[2:])].agg(rms)
    print("\nRMS over held-out runners of their RMSE:\n" + curve.round(2).to_string())


if __name__ == "__main__":
    main()

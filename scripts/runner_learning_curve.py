"""How does the population ankle on an unseen runner improve with the number of runners in
training? (issue 11: is the population ankle limited by the data or by the model?)

For each runner (a subject with a trial above 2.2 m/s) held out alone, and for k = 1 .. 4
of the other runners (a nested random order per held-out runner, numpy seed 0) beside all
walkers, train as the strict protocol trains a fold (template re-fitted on the training
real subjects, cohort, network; seeds from the held-out runner's index), then score the
smoothed population estimate and the oracle (true phase and speed -> the training
subjects' mean curve) on the held-out runner's last 60 % inside 0.5-5 m/s, on the rows
with a labelled phase (where the oracle reads). Results are cached per (runner, k) in OUT
so that a stopped run resumes. One heavy job (20 networks):

    PYTHONPATH=src OMP_NUM_THREADS=1 python scripts/runner_learning_curve.py REAL OUT [WORKERS]
"""

import pickle
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.strict.folds import real_rows

RUN_SPEED_MPS = 2.2
COLS = ("phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps")


def runners_of(real: Dataset) -> list[str]:
    """Subjects with a trial faster than RUN_SPEED_MPS, sorted."""
    top = real.frame.groupby("subject", observed=True)["speed_mps"].max()
    return sorted(str(s) for s in top[top > RUN_SPEED_MPS].index)


def job(args: tuple[str, int, int, list[str], str]) -> None:
    """Train one (held-out runner, k) model and cache its scored predictions."""
    from anklegait.data.synth import synthesize_cohort
    from anklegait.data.synth.fit import fit_template_to
    from anklegait.evaluation.cv import fold_estimator
    from anklegait.evaluation.strict.scoring import in_operating_range
    from anklegait.models.estimator import network_estimator
    from anklegait.models.oracle import OracleEstimator
    from anklegait.models.personalize import time_fraction
    from anklegait.streaming.smoothing import smooth_predictions

    data, i, k, train_runners, out = args
    warnings.simplefilter("ignore")
    real = real_rows(read_datasets([Path(data)]))
    subject = real.frame["subject"].astype(str)
    ordered = runners_of(real)
    runners, held = set(ordered), ordered[i]
    keep = ~subject.isin(runners) | subject.isin(train_runners)
    train_real, test = real.select(keep.to_numpy()), real.select((subject == held).to_numpy())
    template, _ = fit_template_to(train_real, seed=i)
    cohort = synthesize_cohort(seed=i, template=template)
    est = fold_estimator(network_estimator("ours", seed=0), i)
    est.fit(Dataset.concat([cohort, train_real]))
    frame = test.frame.reset_index(drop=True)
    pred = smooth_predictions(frame, est.predict(Dataset(frame)).reset_index(drop=True))
    oracle = OracleEstimator().fit(train_real).predict(Dataset(frame)).reset_index(drop=True)
    labelled = np.isfinite(frame["phase_pct"].to_numpy(float))  # where the oracle reads
    scored = (time_fraction(frame) >= 0.4) & in_operating_range(frame) & labelled
    result = {"held": held, "k": k, "train_runners": train_runners}
    for name, p in (("population", pred), ("oracle", oracle)):
        cols = [c for c in COLS if c in p.columns]  # the oracle has no phase or speed
        err = p.loc[scored, cols].to_numpy(float) - frame.loc[scored, cols].to_numpy(float)
        if "phase_pct" in cols:
            err[:, 0] = (err[:, 0] + 50.0) % 100.0 - 50.0
        result[name] = {c: float(np.sqrt(np.nanmean(err[:, j] ** 2))) for j, c in enumerate(cols)}
    (Path(out) / f"{held}_k{k}.pkl").write_bytes(pickle.dumps(result))
    print(held, k, result["population"]["ankle_angle_deg"], flush=True)


def main(argv: list[str]) -> None:
    data, out = argv[0], Path(argv[1])
    workers = int(argv[2]) if len(argv) > 2 else 1
    out.mkdir(parents=True, exist_ok=True)
    real = real_rows(read_datasets([Path(data)]))
    runners = runners_of(real)
    rng = np.random.default_rng(0)
    jobs = []
    for i, held in enumerate(runners):
        others = [r for r in runners if r != held]
        order = [others[j] for j in rng.permutation(len(others))]
        for k in range(1, len(others) + 1):
            if not (out / f"{held}_k{k}.pkl").exists():
                jobs.append((data, i, k, order[:k], str(out)))
    with ProcessPoolExecutor(workers) as ex:
        list(ex.map(job, jobs))
    rows = [pickle.loads(p.read_bytes()) for p in sorted(out.glob("*_k*.pkl"))]
    table = pd.DataFrame(
        [
            {"held": r["held"], "k": r["k"], "model": m, **r[m]}
            for r in rows
            for m in ("population", "oracle")
        ]
    )
    print(table.round(3).to_string(index=False))
    rms = table.groupby(["model", "k"])[list(COLS[2:])].agg(lambda s: float(np.sqrt(np.mean(s**2))))
    print("\nRMS over held-out runners of their RMSE:\n" + rms.round(2).to_string())


if __name__ == "__main__":
    main(sys.argv[1:])

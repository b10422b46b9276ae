"""How much of the population error is training noise? Average 1-3 networks (issue 11).

For each cached strict seed-0 fold model of ``personalize_screen.py folds`` (member 0), two
more networks are trained on the same fold with the same template and cohort and network
seeds 100 + i and 200 + i (members 1 and 2, cached beside them in FOLDS). Their raw outputs
are averaged (phase as a circular mean), smoothed as ``evaluate`` smooths, and scored on the
last 60 % of each trial inside 0.5-5 m/s (``subject_scores`` pooling, as the strict rows),
also with the event-timed phase blended in (``phase_fusion``). Ten networks, one heavy job:

    PYTHONPATH=src python experiments/personalize_screen.py folds REAL FOLDS
    PYTHONPATH=src OMP_NUM_THREADS=1 python experiments/ensemble_screen.py REAL FOLDS [WORKERS]

Results: docs/research/ensembles.md.
"""

from __future__ import annotations

import argparse
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.cv import fold_estimator
from anklegait.evaluation.strict.folds import fold_cohort, real_rows
from anklegait.evaluation.strict.scoring import in_operating_range
from anklegait.evaluation.subject_stats import subject_scores
from anklegait.models.estimator import NetworkEstimator, network_estimator
from anklegait.models.io import load_model, save_model
from anklegait.models.personalize import time_fraction
from anklegait.models.phase_fusion import apply_event_phase, fit_event_phase
from anklegait.streaming.smoothing import smooth_predictions
from personalize_screen import fold_masks

MEMBERS = (1, 2)


def member_dir(folds: Path, i: int, j: int) -> Path:
    """Fold ``i``'s member ``j`` (0: the ``personalize_screen.py folds`` model)."""
    return folds / (f"fold{i}" if j == 0 else f"fold{i}_m{j}")


def train(args: tuple[str, str, int, int]) -> None:
    """Train and save fold ``i``'s member ``j`` (network seed 100 j + i)."""
    data, folds, i, j = args
    warnings.simplefilter("ignore")
    out = member_dir(Path(folds), i, j)
    if (out / "done").exists():
        return
    real = real_rows(read_datasets([Path(data)]))
    mask = fold_masks(real, Path(folds))[i]
    train_real = real.select(~mask)
    cohort = fold_cohort(train_real, seed=i)
    est = fold_estimator(network_estimator("ours", seed=100 * j), i)
    fitted = est.fit(Dataset.concat([cohort, train_real]))
    assert isinstance(fitted, NetworkEstimator)
    save_model(fitted, out)
    (out / "done").write_text("ok\n")
    print(f"fold {i} member {j} trained", flush=True)


def mean_prediction(preds: list[pd.DataFrame]) -> pd.DataFrame:
    """The members' mean; the phase (%) as a circular mean."""
    ang = np.radians(np.column_stack([p["phase_pct"].to_numpy() for p in preds]) * 3.6)
    out = preds[0].copy()
    mean_ang = np.arctan2(np.sin(ang).mean(axis=1), np.cos(ang).mean(axis=1))
    out["phase_pct"] = np.mod(np.degrees(mean_ang) / 3.6, 100.0)
    for col in ("speed_mps", "ankle_angle_deg", "ankle_velocity_dps"):
        out[col] = np.mean([p[col].to_numpy() for p in preds], axis=0)
    return out


def parser() -> argparse.ArgumentParser:
    """The command line: REAL FOLDS [WORKERS]."""
    p = argparse.ArgumentParser(
        description="Average 1-3 networks per cached strict seed-0 fold and score them."
    )
    p.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
    p.add_argument("folds", type=Path, help="the cache of `personalize_screen.py folds`")
    p.add_argument("workers", type=int, nargs="?", default=1, help="training processes")
    return p


def main(argv: list[str] | None = None) -> None:
    """Train the missing members, then print one row per variant."""
    args = parser().parse_args(argv)
    warnings.simplefilter("ignore")
    data, folds, workers = str(args.real), Path(args.folds), int(args.workers)
    real = real_rows(read_datasets([Path(data)]))
    masks = fold_masks(real, folds)
    jobs = [(data, str(folds), i, j) for j in MEMBERS for i in range(len(masks))]
    with ProcessPoolExecutor(workers) as ex:
        list(ex.map(train, jobs))
    variants = {"member 0": [0], "member 1": [1], "member 2": [2], "mean of 0-1": [0, 1]}
    variants["mean of 0-2"] = [0, 1, 2]
    frames: list[pd.DataFrame] = []
    preds: dict[str, list[pd.DataFrame]] = {k: [] for k in variants}
    blended: dict[str, list[pd.DataFrame]] = {k: [] for k in variants}
    for i, mask in enumerate(masks):
        frame = real.select(mask).frame.reset_index(drop=True)
        raw = [load_model(member_dir(folds, i, j)).predict(Dataset(frame)) for j in (0, *MEMBERS)]
        raw = [p.reset_index(drop=True) for p in raw]
        event = fit_event_phase(real.select(~mask))
        for name, members in variants.items():
            p = smooth_predictions(frame, mean_prediction([raw[j] for j in members]))
            preds[name].append(p)
            blended[name].append(apply_event_phase(Dataset(frame), p, event))
        frames.append(frame)
    frame = pd.concat(frames, ignore_index=True)
    scored = (time_fraction(frame) >= 0.4) & in_operating_range(frame)
    print("networks | phase % | speed m/s | ankle deg | velocity deg/s | phase % with the blend")
    for name in variants:
        p = subject_scores(frame, pd.concat(preds[name], ignore_index=True), scored).to_json()[
            "pooled"
        ]
        b = subject_scores(frame, pd.concat(blended[name], ignore_index=True), scored).to_json()[
            "pooled"
        ]
        print(
            f"{name:12s} | {p['phase_pct']:.2f} | {p['speed_mps']:.3f} | "
            f"{p['ankle_angle_deg']:.2f} | {p['ankle_velocity_dps']:.1f} | {b['phase_pct']:.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main()

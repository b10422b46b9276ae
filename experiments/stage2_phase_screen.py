"""Does a better phase give the population network a better ankle? (issue 11)

``OursNet``'s second stage reads the first stage's (cos, sin, speed, phase rate) beside the
IMU window. This screen replaces the first stage's phase by (a) the smoothed phase, (b) the
phase blended with the shank-event timer (``phase_fusion``, fitted on the fold's training
real subjects) and (c) the **true** phase, re-runs the second stage, and scores the ankle
angle and velocity on the last 60 % of each trial inside 0.5-5 m/s (``subject_scores``
pooling, as the strict rows). If even the true phase does not lower the ankle error, the
population ankle error is not a phase error. A last row takes each subject's mean error on
the scored rows out of the deployed estimate: what a perfect reading of the wearer's offset
(from the shank or a clinic) could reach at best.

Uses the cached strict fold models of ``personalize_screen.py folds`` (seed 0):

    PYTHONPATH=src python experiments/personalize_screen.py folds REAL OUT
    PYTHONPATH=src python experiments/stage2_phase_screen.py REAL OUT

Results: docs/research/ankle-limits.md.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.strict.folds import real_rows
from anklegait.evaluation.strict.offset_bound import offset_removed
from anklegait.evaluation.strict.scoring import in_operating_range
from anklegait.evaluation.subject_stats import subject_scores
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.io import load_model
from anklegait.models.networks import decode
from anklegait.models.personalize import time_fraction
from anklegait.models.phase_fusion import apply_event_phase, fit_event_phase
from anklegait.streaming.smoothing import smooth_predictions
from anklegait.streaming.windows import window_inputs
from personalize_screen import fold_masks

RUN_SPEED_MPS = 2.2  # the runners' slowest trial is 2 m/s, the walkers' fastest 2.15 m/s


def with_phase(
    est: NetworkEstimator, x: torch.Tensor, mid: torch.Tensor, phase_pct: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """Ankle angle and velocity (deg, deg/s) with stage 2 fed ``phase_pct`` (None: stage 1's)."""
    tn = est.target_norm_
    mm = mid.clone()
    if phase_pct is not None:
        a = np.radians(np.asarray(phase_pct, dtype=float) * 3.6)
        mm[:, 0] = torch.from_numpy((np.cos(a) - tn.mean[0]) / tn.scale[0]).float()
        mm[:, 1] = torch.from_numpy((np.sin(a) - tn.mean[1]) / tn.scale[1]).float()
    with torch.no_grad():
        out = decode(est.config_, est.net_, mm, est.net_.stage2(torch.cat([x, mm], 1)), tn)
    return out["ankle_angle_deg"], out["ankle_velocity_dps"]


def fold_rows(
    real: Dataset, folds: Path, i: int, mask: np.ndarray
) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """Test frame and, per variant, the smoothed predictions with stage 2 re-run."""
    est = load_model(folds / f"fold{i}")
    frame = real.select(mask).frame.reset_index(drop=True)
    test = Dataset(frame)
    smoothed = smooth_predictions(frame, est.predict(test))
    blended = apply_event_phase(test, smoothed, fit_event_phase(real.select(~mask)))
    x = torch.from_numpy(est.input_norm_.apply(window_inputs(frame, est.config_.window)))
    with torch.no_grad():
        mid = est.net_.stage1(x)
    phases = {
        "stage 1 (as deployed)": None,
        "smoothed": smoothed["phase_pct"].to_numpy(),
        "event blend": blended["phase_pct"].to_numpy(),
        "true phase": frame["phase_pct"].to_numpy(),
    }
    preds = {}
    for name, phase in phases.items():
        angle, velocity = with_phase(est, x, mid, phase)
        preds[name] = smoothed.assign(ankle_angle_deg=angle, ankle_velocity_dps=velocity)
    return frame, preds


def parser() -> argparse.ArgumentParser:
    """The command line: REAL FOLDS."""
    p = argparse.ArgumentParser(
        description="Re-run stage 2 of the cached strict fold models with other phases."
    )
    p.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
    p.add_argument("folds", type=Path, help="the cache of `personalize_screen.py folds`")
    return p


def main(argv: list[str] | None = None) -> None:
    """Print the ankle and velocity RMSE per phase fed to stage 2, and the offset bound."""
    args = parser().parse_args(argv)
    warnings.simplefilter("ignore")
    real = real_rows(read_datasets([args.real]))
    folds = Path(args.folds)
    masks = fold_masks(real, folds)
    parts = [fold_rows(real, folds, i, m) for i, m in enumerate(masks)]
    frame = pd.concat([p[0] for p in parts], ignore_index=True)
    scored = (time_fraction(frame) >= 0.4) & in_operating_range(frame)
    runner = frame.groupby("subject")["speed_mps"].transform("max").to_numpy() > RUN_SPEED_MPS
    print("stage 2 fed | ankle deg pooled / walkers / runners | velocity deg/s pooled / w / r")
    for name in parts[0][1]:
        pred = pd.concat([p[1][name] for p in parts], ignore_index=True)
        cells = []
        for col in ("ankle_angle_deg", "ankle_velocity_dps"):
            vals = [
                subject_scores(frame, pred, scored & sel).pooled[col]
                for sel in (np.ones(len(frame), bool), ~runner, runner)
            ]
            cells.append(" / ".join(f"{v:.2f}" for v in vals))
        print(f"{name:22s} | {cells[0]} | {cells[1]}", flush=True)
    offset_oracle(frame, pd.concat([p[1]["stage 1 (as deployed)"] for p in parts]), scored)


def offset_oracle(frame: pd.DataFrame, pred: pd.DataFrame, scored: np.ndarray) -> None:
    """The deployed estimate less each subject's mean error on the scored rows (the strict
    summary's offset bound row, :mod:`anklegait.evaluation.strict.offset_bound`)."""
    bound = offset_removed(frame, pred.reset_index(drop=True), scored)
    p = subject_scores(frame, bound, scored).pooled
    print(
        f"{'deployed - own offset':22s} | {p['ankle_angle_deg']:.2f} (pooled) | "
        f"{p['ankle_velocity_dps']:.2f} (pooled)",
        flush=True,
    )


if __name__ == "__main__":
    main()

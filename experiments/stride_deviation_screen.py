"""How much of a stride's ankle deviation from the wearer's mean curve the shank explains.

Per trial and side of the runners (subjects named ``subject*``): the mean curves of the ankle
(angle, velocity) and of the six IMU signals in 50 bins of the TRUE phase, from the first
40 % of the trial (the personalisation's calibration); on the last 60 % the ankle's
deviation from its mean curve is predicted from the IMU signals' deviations from theirs, now
and ``LAG`` samples earlier, by a ridge regression per tenth of the stride fitted on the
*other* runners (leave one subject out). Prints the RMS deviation before and after
(issue 11: the stride-to-stride floor; results: docs/research/ankle-limits.md).

    PYTHONPATH=src python experiments/stride_deviation_screen.py REAL [LAG]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import read_datasets
from anklegait.data.schema import IMU_COLUMNS

N_BINS, CALIB, RIDGE = 50, 0.4, 1.0
TARGETS = ("ankle_angle_deg", "ankle_velocity_dps")


def bin_means(phase_pct: np.ndarray, values: np.ndarray, bins: np.ndarray) -> np.ndarray:
    """Per phase bin, the mean of ``values`` (NaN for an empty bin)."""
    out = np.full((N_BINS, values.shape[1]), np.nan)
    for b in range(N_BINS):
        if (bins == b).any():
            out[b] = values[bins == b].mean(0)
    return out


def deviations(frame: pd.DataFrame, lag: int) -> pd.DataFrame:
    """Per sample: subject, phase bin, test flag, ankle deviations and IMU deviations."""
    parts = []
    for (subject, _, _), g in frame.groupby(["subject", "trial", "side"], observed=True):
        g = g.sort_values("time_s")
        n, cut = len(g), int(CALIB * len(g))
        phase = g["phase_pct"].to_numpy(float)
        bins = np.minimum((phase / 100 * N_BINS).astype(int), N_BINS - 1)
        ankle = g[list(TARGETS)].to_numpy(float)
        imu = g[list(IMU_COLUMNS)].to_numpy(float)
        da = ankle - bin_means(phase[:cut], ankle[:cut], bins[:cut])[bins]
        dx = imu - bin_means(phase[:cut], imu[:cut], bins[:cut])[bins]
        dxl = np.vstack([np.repeat(dx[:1], lag, 0), dx[:-lag]])
        cols = {f"x{i}": dx[:, i] for i in range(6)} | {f"l{i}": dxl[:, i] for i in range(6)}
        part = pd.DataFrame({"subject": subject, "bin": bins, "test": np.arange(n) >= cut})
        part = part.assign(da=da[:, 0], dv=da[:, 1], **cols)
        parts.append(part[np.isfinite(da).all(1) & np.isfinite(dx).all(1)])
    return pd.concat(parts, ignore_index=True)


def parser() -> argparse.ArgumentParser:
    """The command line: REAL [LAG]."""
    p = argparse.ArgumentParser(
        description="How much of a runner's stride deviation from its mean ankle curve a "
        "ridge on the shank signals' deviations explains (leave one subject out)."
    )
    p.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
    p.add_argument("lag", type=int, nargs="?", default=5, help="the lagged input, samples")
    return p


def main(argv: list[str] | None = None) -> None:
    """Print per runner and pooled the RMS deviation before and after the ridge."""
    args = parser().parse_args(argv)
    lag = int(args.lag)
    frame = read_datasets([args.real]).frame
    frame = frame[frame["subject"].astype(str).str.startswith("subject")]
    d = deviations(frame[frame["stride_valid"].astype(bool)], lag)
    feats = [c for c in d.columns if c[0] in "xl"]
    d["group"] = d["bin"] // 5
    truth, fitted = [], []
    for subject in d["subject"].unique():
        train, test = d[d["subject"] != subject], d[(d["subject"] == subject) & d["test"]]
        pred = np.zeros((len(test), 2))
        for g in d["group"].unique():
            tr, at = train[train["group"] == g], (test["group"] == g).to_numpy()
            a = tr[feats].to_numpy()
            sd = a.std(0) + 1e-9
            lhs = (a / sd).T @ (a / sd) + RIDGE * len(a) * np.eye(len(feats))
            w = np.linalg.solve(lhs, (a / sd).T @ tr[["da", "dv"]].to_numpy())
            pred[at] = (test.loc[at, feats].to_numpy() / sd) @ w
        y = test[["da", "dv"]].to_numpy()
        before, after = np.sqrt((y**2).mean(0)), np.sqrt(((y - pred) ** 2).mean(0))
        print(
            f"{subject}: angle {before[0]:.2f} -> {after[0]:.2f} deg, "
            f"velocity {before[1]:.1f} -> {after[1]:.1f} deg/s"
        )
        truth.append(y)
        fitted.append(pred)
    y, p = np.vstack(truth), np.vstack(fitted)
    b, a = np.sqrt((y**2).mean(0)), np.sqrt(((y - p) ** 2).mean(0))
    print(
        f"pooled (lag {lag}): angle {b[0]:.2f} -> {a[0]:.2f} deg, "
        f"velocity {b[1]:.1f} -> {a[1]:.1f} deg/s"
    )


if __name__ == "__main__":
    main()

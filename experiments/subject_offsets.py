"""Per-subject mean ankle and shank-angle residuals against the other subjects' mean curves.

For each subject, :class:`~anklegait.models.oracle.OracleEstimator` is fitted on the other
subjects (ankle angle, and the sagittal shank angle in its place) and read at the subject's
true phase and speed; the mean residuals over the whole cycle and over 10-30 % of the stride
(mid-stance), and their correlation over walkers and runners (issue 11; results:
docs/research/ankle-limits.md).

    PYTHONPATH=src python experiments/subject_offsets.py REAL
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.models.oracle import OracleEstimator

SHANK = "shank_angle_sagittal_deg"


def residual(train: pd.DataFrame, test: pd.DataFrame, column: str) -> pd.Series:
    """``column`` minus the other subjects' mean curve at the true phase and speed."""
    tr, te = train.copy(), test.copy()
    tr["ankle_angle_deg"], te["ankle_angle_deg"] = tr[column], te[column]
    pred = OracleEstimator().fit(Dataset(tr)).predict(Dataset(te))
    return te[column] - pred["ankle_angle_deg"]


def offsets(frame: pd.DataFrame) -> pd.DataFrame:
    """Per subject: mean speed and the mean ankle and shank residuals (whole cycle and
    10-30 % of the stride) against the other subjects' mean curves."""
    frame = frame[frame["stride_valid"].astype(bool)].reset_index(drop=True)
    rows = []
    for subject in sorted(frame["subject"].astype(str).unique()):
        own = (frame["subject"].astype(str) == subject).to_numpy()
        train, test = frame[~own], frame[own].reset_index(drop=True)
        ankle, shank = residual(train, test, "ankle_angle_deg"), residual(train, test, SHANK)
        mid = ((test["phase_pct"] > 10) & (test["phase_pct"] < 30)).to_numpy()
        rows.append(
            {
                "subject": subject,
                "speed": test["speed_mps"].mean(),
                "ankle": ankle.mean(),
                "shank": shank.mean(),
                "ankle_mid": ankle[mid].mean(),
                "shank_mid": shank[mid].mean(),
            }
        )
    return pd.DataFrame(rows)


def parser() -> argparse.ArgumentParser:
    """The command line: REAL."""
    p = argparse.ArgumentParser(
        description="Per-subject mean ankle and shank residuals against the other subjects' "
        "mean curves, and their correlation over walkers and runners."
    )
    p.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
    return p


def main(argv: list[str] | None = None) -> None:
    """Print the per-subject table and the correlations."""
    args = parser().parse_args(argv)
    table = offsets(read_datasets([args.real]).frame)
    print(table.round(2).to_string(index=False))
    runner = table["subject"].str.startswith("subject")
    for name, sel in (("runners", runner), ("walkers", ~runner), ("all", runner | ~runner)):
        t = table[sel]
        r = np.corrcoef(t["ankle"], t["shank"])[0, 1]
        r_mid = np.corrcoef(t["ankle_mid"], t["shank_mid"])[0, 1]
        slope = np.polyfit(t["shank"], t["ankle"], 1)[0]
        print(f"{name}: r {r:.2f} (slope {slope:.2f}), mid-stance r {r_mid:.2f}")


if __name__ == "__main__":
    main()

"""Dataset summaries (``anklegait data info``); their table and the phase plot are in
:mod:`anklegait.report.sections.data`."""

from __future__ import annotations

from typing import Any

import numpy as np

from anklegait.data.dataset import TRIAL_KEY, Dataset
from anklegait.data.strides import stride_ids


def summarize(ds: Dataset) -> dict[str, Any]:
    """Counts a user checks first: subjects, trials, speeds, samples, strides, walk/run share."""
    frame = ds.frame
    trials = frame[list(TRIAL_KEY)].drop_duplicates()
    strides = stride_ids(frame)
    task = frame["task"].astype(str)
    speeds = frame.groupby(list(TRIAL_KEY), observed=True)["speed_mps"].mean()
    sources = sorted(frame["source"].astype(str).unique()) if "source" in frame else []
    return {
        "subjects": len(frame["subject"].unique()),
        "trials": len(trials),
        "recordings": len(frame[["subject", "trial"]].drop_duplicates()),
        "samples": len(frame),
        "valid_samples": int(frame["stride_valid"].sum()),
        "strides": int(strides.max() + 1) if strides.size and strides.max() >= 0 else 0,
        "speed_min_mps": float(frame["speed_mps"].min()),
        "speed_max_mps": float(frame["speed_mps"].max()),
        "trial_speeds_mps": sorted({round(float(v), 2) for v in speeds}),
        "walk_share": float((task == "walk").mean()),
        "run_share": float((task == "run").mean()),
        "duration_s": float(
            frame.groupby(list(TRIAL_KEY), observed=True)["time_s"].agg(np.ptp).sum()
        ),
        "sources": sources,
    }

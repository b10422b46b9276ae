"""Per-subject errors and bootstrap confidence intervals over subjects.

With a dozen people, the pooled RMSE of held-out subjects rests on few independent units:
samples of one person are correlated. The interval resamples *subjects* with replacement
(each draw pools the drawn subjects' squared errors, a subject drawn twice counting twice)
and reports the percentile interval of the pooled RMSE.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from anklegait.evaluation.metrics import OUTPUTS, compute_metrics


def _sse(frame: pd.DataFrame, pred: pd.DataFrame, mask: np.ndarray) -> pd.DataFrame:
    """Per subject: squared-error sums and sample counts per output (rows scored as
    :func:`compute_metrics` scores them)."""
    rows = []
    for subject in sorted(frame.loc[mask, "subject"].astype(str).unique()):
        sel = mask & (frame["subject"].astype(str) == subject).to_numpy()
        m = compute_metrics(frame, pred, sel)
        n = m["n_samples"]
        row: dict[str, Any] = {"subject": subject, "n": n}
        for out in OUTPUTS:
            mse = m["mse"].get(out)
            row[out] = np.nan if mse is None else mse * n
        rows.append(row)
    return pd.DataFrame(rows).set_index("subject")


def subject_summary(
    frame: pd.DataFrame,
    pred: pd.DataFrame,
    mask: np.ndarray | None = None,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> dict[str, Any]:
    """``{"per_subject": {subject: {"n", output: rmse}}, "pooled": {output: rmse},
    "ci": {output: [lo, hi]}, "level", "n_boot", "n_subjects"}`` over the ``mask`` rows."""
    frame = frame.reset_index(drop=True)
    pred = pred.reset_index(drop=True)
    mask = np.ones(len(frame), bool) if mask is None else np.asarray(mask, bool)
    sse = _sse(frame, pred, mask)
    outs = [o for o in OUTPUTS if o in pred.columns and sse[o].notna().all()]
    per = {
        s: {"n": int(r["n"]), **{o: float(np.sqrt(r[o] / r["n"])) for o in outs if r["n"]}}
        for s, r in sse.iterrows()
    }
    n = sse["n"].to_numpy(float)
    pooled = {o: float(np.sqrt(sse[o].sum() / n.sum())) for o in outs}
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, len(sse), size=(n_boot, len(sse)))
    ci: dict[str, list[float]] = {}
    q = [(1 - level) / 2 * 100, (1 + level) / 2 * 100]
    for o in outs:
        e = sse[o].to_numpy(float)
        boot = np.sqrt(e[draws].sum(1) / np.maximum(n[draws].sum(1), 1))
        lo, hi = np.percentile(boot, q)
        ci[o] = [float(lo), float(hi)]
    return {
        "per_subject": per,
        "pooled": pooled,
        "ci": ci,
        "level": level,
        "n_boot": n_boot,
        "n_subjects": len(sse),
    }

"""Per-subject errors and bootstrap confidence intervals over subjects.

With a dozen people, the pooled RMSE of held-out subjects rests on few independent units:
samples of one person are correlated. The interval resamples *subjects* with replacement
(each draw pools the drawn subjects' squared errors, a subject drawn twice counting twice)
and reports the percentile interval of the pooled RMSE.

:func:`subject_scores` returns a :class:`SubjectSummary`; ``to_json()`` gives its JSON form.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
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


@dataclass(frozen=True)
class SubjectScore:
    """One subject's scored samples and RMSE per output (units of :data:`OUTPUTS`)."""

    n: int
    rmse: dict[str, float]

    def to_json(self) -> dict[str, Any]:
        """``{"n", output: rmse}``."""
        return {"n": self.n, **self.rmse}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SubjectScore:
        """Read :meth:`to_json` back."""
        return cls(int(data["n"]), {k: float(v) for k, v in data.items() if k != "n"})


@dataclass(frozen=True)
class SubjectSummary:
    """Errors over the scored rows of several subjects: per subject, pooled over all their
    samples (RMSE per output), and the ``level`` bootstrap interval over subjects of the
    pooled RMSE (``n_boot`` draws); outputs without a finite error on every subject are
    left out of ``pooled`` and ``ci``."""

    per_subject: dict[str, SubjectScore]
    pooled: dict[str, float]
    ci: dict[str, tuple[float, float]]
    level: float
    n_boot: int
    n_subjects: int

    def to_json(self) -> dict[str, Any]:
        """``{"per_subject": {subject: {"n", output: rmse}}, "pooled": {output: rmse},
        "ci": {output: [lo, hi]}, "level", "n_boot", "n_subjects"}``."""
        return {
            "per_subject": {s: r.to_json() for s, r in self.per_subject.items()},
            "pooled": dict(self.pooled),
            "ci": {o: [lo, hi] for o, (lo, hi) in self.ci.items()},
            "level": self.level,
            "n_boot": self.n_boot,
            "n_subjects": self.n_subjects,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SubjectSummary:
        """Read :meth:`to_json` back (``ci``, ``level`` and ``n_boot`` may be missing)."""
        per = {str(s): SubjectScore.from_json(r) for s, r in data["per_subject"].items()}
        return cls(
            per_subject=per,
            pooled={o: float(v) for o, v in data["pooled"].items()},
            ci={o: (float(lo), float(hi)) for o, (lo, hi) in data.get("ci", {}).items()},
            level=float(data.get("level", 0.95)),
            n_boot=int(data.get("n_boot", 0)),
            n_subjects=int(data.get("n_subjects", len(per))),
        )


def subject_scores(
    frame: pd.DataFrame,
    pred: pd.DataFrame,
    mask: np.ndarray | None = None,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> SubjectSummary:
    """Per-subject and pooled RMSE over the ``mask`` rows, with the bootstrap interval."""
    frame = frame.reset_index(drop=True)
    pred = pred.reset_index(drop=True)
    mask = np.ones(len(frame), bool) if mask is None else np.asarray(mask, bool)
    sse = _sse(frame, pred, mask)
    outs = [o for o in OUTPUTS if o in pred.columns and sse[o].notna().all()]
    per = {
        str(s): SubjectScore(
            int(r["n"]), {o: float(np.sqrt(r[o] / r["n"])) for o in outs if r["n"]}
        )
        for s, r in sse.iterrows()
    }
    n = sse["n"].to_numpy(float)
    pooled = {o: float(np.sqrt(sse[o].sum() / n.sum())) for o in outs}
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, len(sse), size=(n_boot, len(sse)))
    ci: dict[str, tuple[float, float]] = {}
    q = [(1 - level) / 2 * 100, (1 + level) / 2 * 100]
    for o in outs:
        e = sse[o].to_numpy(float)
        boot = np.sqrt(e[draws].sum(1) / np.maximum(n[draws].sum(1), 1))
        lo, hi = np.percentile(boot, q)
        ci[o] = (float(lo), float(hi))
    return SubjectSummary(per, pooled, ci, level, n_boot, len(sse))

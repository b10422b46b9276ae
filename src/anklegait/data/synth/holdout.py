"""How close is a synthetic cohort to a person it never saw, compared with real recordings?

Leave-one-real-subject-out: for each subject ``S`` of a real dataset, the template is
re-fitted on the other subjects (:func:`~anklegait.data.synth.fit.fit_template_to`) and a
speed-matched cohort is synthesised from it (as in :mod:`anklegait.data.synth.validate`).
Per speed bin and validated column the RMS over phase (deg) is measured between ``S``'s mean
stride curve and

- ``refit_others``: the mean curve of that cohort (what a model trained on the synthetic
  cohort sees of a new person);
- ``real_others``: the group mean curve of the other real subjects in the same bin (what
  training on the recordings alone would see);
- any extra template given by name (e.g. the shipped one; it may have seen ``S``).

Only (subject, bin) cells where the other real subjects have strides of that bin are
compared, so every source is scored on the same cells. The synthetic cohort should be at
least as close as ``real_others``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from anklegait.data.dataset import Dataset
from anklegait.data.strides import stride_curves
from anklegait.data.synth import validate as val
from anklegait.data.synth.fit import fit_template_to
from anklegait.data.synth.template import GaitTemplate


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


def holdout_rows(
    real: Dataset,
    templates: Mapping[str, GaitTemplate] | None = None,
    n_subjects: int = 10,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """One row per held-out subject, speed bin, column and source with its ``rms_deg``."""
    rows: list[dict[str, Any]] = []
    subject = real.frame["subject"].astype(str).to_numpy()
    for s in sorted(set(subject.tolist())):
        held, others = real.select(subject == s), real.select(subject != s)
        st_held = val.bin_stats(stride_curves(held.frame, val.VALIDATED))
        st_oth = val.bin_stats(stride_curves(others.frame, val.VALIDATED))
        cells = [lab for lab in st_held if lab in st_oth]
        if not cells:
            continue
        refit, _ = fit_template_to(others, seed=seed)
        sources: dict[str, Any] = {"refit_others": refit, **dict(templates or {})}
        for name, tmpl in sources.items():
            curves = val.synthesize_matched(st_held, tmpl, n_subjects, seed)
            st_syn = val.matched_stats(curves, st_held)
            for lab in cells:
                if lab in st_syn:
                    for c in val.VALIDATED:
                        rms = _rms(st_syn[lab].mean[c], st_held[lab].mean[c])
                        rows.append(dict(subject=s, bin=lab, column=c, source=name, rms_deg=rms))
        for lab in cells:
            for c in val.VALIDATED:
                rms = _rms(st_oth[lab].mean[c], st_held[lab].mean[c])
                rows.append(dict(subject=s, bin=lab, column=c, source="real_others", rms_deg=rms))
    return rows


def summarize_holdout(rows: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """RMS over cells (deg) per source: ``{source: {"all": x, column: y, "walk": ..}}``."""
    out: dict[str, dict[str, float]] = {}
    for src in sorted({r["source"] for r in rows}):
        mine = [r for r in rows if r["source"] == src]
        groups: dict[str, list[float]] = {"all": [r["rms_deg"] for r in mine]}
        for r in mine:
            groups.setdefault(r["column"], []).append(r["rms_deg"])
            groups.setdefault(r["bin"].split()[0], []).append(r["rms_deg"])
        out[src] = {k: float(np.sqrt(np.mean(np.square(v)))) for k, v in groups.items()}
    return out

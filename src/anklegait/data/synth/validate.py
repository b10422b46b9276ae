"""Synthetic versus real gait, per speed bin: mean curves and spreads of shank sagittal angle
and ankle angle against phase.

Per bin (walking 0-0.6, 0.6-1.25, 1.25-1.75, >1.75 m/s; running <2.5, 2.5-3.5, 3.5-4.5,
>4.5 m/s) and column:

- ``rms_mean_deg``: RMS over phase of (synthetic - real) group-mean curve, the group mean
  being the mean over subjects of each subject's mean stride;
- ``between_sd_deg``: RMS over phase of the sd (ddof 1) of the subject-mean curves
  (bins with >= 2 subjects);
- ``within_sd_deg``: RMS over phase of the pooled sd of strides within subject (both legs
  pooled; groups with >= 2 strides).

The synthetic side is *speed-matched*: synthetic subject ``j`` of a bin is taken at the
speed of the bin's real subject ``j mod n`` and contributes as many strides as that real
subject, so both sides' estimates have the same sampling statistics.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset
from anklegait.data.strides import StrideCurves, stride_curves
from anklegait.data.synth.template import GaitTemplate
from anklegait.errors import ParameterError

Array = NDArray[np.float64]

VALIDATED: tuple[str, ...] = ("shank_angle_sagittal_deg", "ankle_angle_deg")
BIN_EDGES_MPS: dict[str, tuple[float, ...]] = {
    "walk": (0.6, 1.25, 1.75),
    "run": (2.5, 3.5, 4.5),
}
#: A synthetic stride matches a real subject's speed within this (m/s).
SPEED_TOLERANCE_MPS = 0.05
#: Acceptance: mean curves within this RMS (deg), spreads within this factor.
RMS_LIMIT_DEG = 3.0
SPREAD_FACTOR = 1.5


def bin_labels(task: NDArray[np.str_], speed_mps: Array) -> NDArray[np.str_]:
    """A bin label like ``walk 0.60-1.25`` per stride."""
    out = []
    for t, v in zip(task, speed_mps, strict=True):
        edges = (0.0, *BIN_EDGES_MPS.get(str(t), ()), np.inf)
        i = int(np.searchsorted(edges, v, side="right")) - 1
        hi = "" if not np.isfinite(edges[i + 1]) else f"{edges[i + 1]:.2f}"
        out.append(f"{t} {edges[i]:.2f}-{hi}" if hi else f"{t} >{edges[i]:.2f}")
    return np.asarray(out, dtype=str)


@dataclass(frozen=True)
class BinStats:
    """Statistics of one speed bin (see the module docstring)."""

    label: str
    speed_mps: float
    n_subjects: int
    n_strides: int
    subject_speed_mps: dict[str, float]
    subject_strides: dict[str, int]
    mean: dict[str, Array]
    sd: dict[str, Array]
    between_sd_deg: dict[str, float]
    within_sd_deg: dict[str, float]


def _stats(label: str, curves: StrideCurves, columns: tuple[str, ...]) -> BinStats:
    subjects = sorted(set(curves.subject.tolist()))
    masks = {s: curves.subject == s for s in subjects}
    mean, sd, between, within = {}, {}, {}, {}
    for c in columns:
        x = curves.values[c]
        subj_means = np.stack([x[m].mean(axis=0) for m in masks.values()])
        mean[c] = subj_means.mean(axis=0)
        sd[c] = x.std(axis=0, ddof=1) if len(x) > 1 else np.zeros(x.shape[1])
        between[c] = (
            float(np.sqrt(np.mean(subj_means.var(axis=0, ddof=1))))
            if len(subjects) > 1
            else float("nan")
        )
        ss, dof = 0.0, 0
        for m in masks.values():
            if m.sum() > 1:
                ss += float(np.sum((x[m] - x[m].mean(axis=0)) ** 2)) / x.shape[1]
                dof += int(m.sum()) - 1
        within[c] = float(np.sqrt(ss / dof)) if dof else float("nan")
    return BinStats(
        label,
        float(curves.speed_mps.mean()),
        len(subjects),
        curves.n_strides,
        {s: float(curves.speed_mps[m].mean()) for s, m in masks.items()},
        {s: int(m.sum()) for s, m in masks.items()},
        mean, sd, between, within,
    )  # fmt: skip


def bin_stats(curves: StrideCurves, columns: tuple[str, ...] = VALIDATED) -> dict[str, BinStats]:
    """Statistics of steady strides (speed span <= 0.05 m/s) per speed bin."""
    steady = curves.select(curves.speed_span_mps <= 0.05)
    labels = bin_labels(steady.task, steady.speed_mps)
    return {
        lab: _stats(lab, steady.select(labels == lab), columns)
        for lab in sorted(set(labels.tolist()), key=lambda s: (s.split()[0] != "walk", s))
    }


def matched_speeds(real: dict[str, BinStats]) -> tuple[float, ...]:
    """Every real subject's mean speed per bin (rounded to 0.01 m/s), sorted."""
    return tuple(
        sorted({round(v, 2) for st in real.values() for v in st.subject_speed_mps.values()})
    )


def matched_stats(
    synth: StrideCurves, real: dict[str, BinStats], columns: tuple[str, ...] = VALIDATED
) -> dict[str, BinStats]:
    """Speed-matched synthetic statistics for each real bin (see the module docstring)."""
    subjects = sorted(set(synth.subject.tolist()))
    out = {}
    for label, st in real.items():
        real_subj = sorted(st.subject_speed_mps)
        keep = np.zeros(synth.n_strides, dtype=bool)
        same_task = synth.task == label.split()[0]
        for j, s in enumerate(subjects):
            ref = real_subj[j % len(real_subj)]
            target, count = st.subject_speed_mps[ref], st.subject_strides[ref]
            mine = np.flatnonzero((synth.subject == s) & same_task)
            if mine.size == 0:
                continue
            nearest = np.abs(synth.speed_mps[mine] - target)
            pick = mine[nearest <= min(nearest.min() + 0.02, SPEED_TOLERANCE_MPS)]
            pick = pick[: max(count, 2)]
            keep[pick] = True
        if keep.any():
            sub = synth.select(keep)
            out[label] = _stats(label, sub, columns)
    return out


def synthesize_matched(
    real: dict[str, BinStats], template: GaitTemplate | None, n_subjects: int, seed: int
) -> StrideCurves:
    """Strides of a synthetic cohort at the real subjects' speeds."""
    from anklegait.data.synth.cohort import synthesize_cohort

    ds = synthesize_cohort(
        n_subjects=n_subjects, speeds_mps=matched_speeds(real), ramps=False, seed=seed,
        template=template,
    )  # fmt: skip
    return stride_curves(ds.frame, VALIDATED)


def compare(real: dict[str, BinStats], synth: dict[str, BinStats]) -> list[dict[str, Any]]:
    """One row per bin and validated column: RMS of the mean difference and spread ratios."""
    rows = []
    for label, r in real.items():
        s = synth.get(label)
        if s is None:
            continue
        for c in r.mean:
            rb, sb = r.between_sd_deg[c], s.between_sd_deg[c]
            rw, sw = r.within_sd_deg[c], s.within_sd_deg[c]
            rows.append(
                {
                    "bin": label,
                    "column": c,
                    "real_speed_mps": r.speed_mps,
                    "real_subjects": r.n_subjects,
                    "real_strides": r.n_strides,
                    "rms_mean_deg": float(np.sqrt(np.mean((s.mean[c] - r.mean[c]) ** 2))),
                    "between_real_deg": rb,
                    "between_synth_deg": sb,
                    "between_ratio": sb / rb if np.isfinite(rb) and rb > 0 else float("nan"),
                    "within_real_deg": rw,
                    "within_synth_deg": sw,
                    "within_ratio": sw / rw if np.isfinite(rw) and rw > 0 else float("nan"),
                }
            )
    return rows


def sd_ratio_interval(dof: int, level: float = 0.95) -> tuple[float, float]:
    """Where ``sigma / s`` lies with probability ``level`` when ``s`` is a normal sample sd
    with ``dof`` degrees of freedom (chi-square): the sampling range of a spread ratio."""
    from scipy.stats import chi2

    lo, hi = chi2.ppf([(1 - level) / 2, (1 + level) / 2], dof)
    return float(np.sqrt(dof / hi)), float(np.sqrt(dof / lo))


def _spread_ok(ratio: float, dof: int) -> bool:
    """Within the factor :data:`SPREAD_FACTOR`, or within the 95 % sampling range of the real
    spread's estimate (a bin with 2 subjects and 4 strides cannot pin a spread to 1.5x)."""
    if 1.0 / SPREAD_FACTOR <= ratio <= SPREAD_FACTOR:
        return True
    lo, hi = sd_ratio_interval(max(dof, 1))
    return lo <= ratio <= hi


def passes(row: dict[str, Any]) -> bool:
    """The acceptance test of one row (NaN ratios, where the real spread cannot be
    measured, are not judged). A spread ratio passes within a factor 1.5 or, where the real
    spread rests on few degrees of freedom, within its 95 % chi-square sampling range."""
    ok = row["rms_mean_deg"] <= RMS_LIMIT_DEG
    dofs = {
        "between_ratio": row["real_subjects"] - 1,
        "within_ratio": row["real_strides"] - row["real_subjects"],
    }
    for key, dof in dofs.items():
        r = row[key]
        if np.isfinite(r):
            ok = ok and _spread_ok(float(r), int(dof))
    return bool(ok)


def validate_against(
    real: Dataset, template: GaitTemplate | None = None, n_subjects: int = 10, seed: int = 0
) -> tuple[list[dict[str, Any]], dict[str, BinStats], dict[str, BinStats]]:
    """Compare a speed-matched synthetic cohort with ``real``: (rows, real stats, synth
    stats)."""
    real_stats = bin_stats(stride_curves(real.frame, VALIDATED))
    if not real_stats:
        raise ParameterError("the real dataset has no complete steady strides")
    synth_curves = synthesize_matched(real_stats, template, n_subjects, seed)
    synth_stats = matched_stats(synth_curves, real_stats)
    return compare(real_stats, synth_stats), real_stats, synth_stats


@dataclass(frozen=True)
class CohortValidation:
    """Result of :func:`validate_cohort`: one row per (bin, column), the per-bin statistics of
    both sides, the pass count and the real bins without synthetic strides."""

    rows: list[dict[str, Any]]
    real: dict[str, BinStats]
    synth: dict[str, BinStats]

    @property
    def n_pass(self) -> int:
        """Rows that meet the acceptance test (:func:`passes`)."""
        return sum(passes(r) for r in self.rows)

    @property
    def not_compared(self) -> list[str]:
        """Real bins with no synthetic strides (e.g. walking above the walk-run transition)."""
        return [b for b in self.real if b not in self.synth]

    def summary(self) -> dict[str, Any]:
        """The JSON-ready summary: rows, their count, the pass count, the bins not compared."""
        return {
            "rows": self.rows,
            "n_rows": len(self.rows),
            "n_pass": self.n_pass,
            "not_compared": self.not_compared,
        }


def validate_cohort(real: Dataset, synth: Dataset) -> CohortValidation:
    """Compare ``real`` with a speed-matched cohort drawn like ``synth``.

    The synthetic side is a cohort drawn from the same template and seed as ``synth`` (its
    provenance) at the real subjects' speeds, with as many subjects as ``synth`` has (at
    least 3).
    """
    from anklegait.data.synth.template import load_template

    prov = synth.provenance
    template = load_template(prov["template_path"]) if prov.get("template_path") else None
    n_subjects = max(int(synth.frame["subject"].nunique()), 3) if len(synth.frame) else 10
    rows, real_stats, synth_stats = validate_against(
        real, template, n_subjects=n_subjects, seed=int(prov.get("seed", 0))
    )
    return CohortValidation(rows, real_stats, synth_stats)

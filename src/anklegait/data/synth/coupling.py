"""Synthetic walkers whose ankle offset follows their shank offset (opt-in, issue 11).

In the cohort every subject's channel offsets are independent draws, so the synthetic
subjects teach a network that a person's shank inclination says nothing about the person's
ankle angle. Over the real overground walkers it does: a subject whose shank leans further
forward than the others' (a more negative sagittal angle) has a larger ankle angle
(per-subject residuals against the other subjects' mean curves: r = -0.77, slope -1.1 deg
per deg; over the runners r = 0.32, no such relation; ``experiments/subject_offsets.py``).
:func:`couple_ankle_to_shank` adds ``k`` times each synthetic subject's shank offset to its
ankle angle while walking (weighted by ``1 - run weight``), so the cohort carries the
relation. The IMU columns are untouched (the shank does not depend on the ankle), and a
constant shift leaves the ankle velocity as it is.

Measured on the strict 5-fold protocol (``docs/research/ankle-limits.md``): K = -2 took the held-out
walkers' population ankle from 7.52 to 6.55 deg on one fold split and from 7.41 to 8.26 deg
on another, so it stays off by default.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from anklegait.data.synth.template import GaitTemplate
from anklegait.errors import ParameterError

SHANK = "shank_angle_sagittal_deg"


def shank_offsets_deg(frame: pd.DataFrame) -> pd.Series:
    """Per row: its subject's mean sagittal shank angle (deg) minus the cohort's mean of the
    same trial (the trials of a cohort share names across subjects: one per speed profile)."""
    shank = frame[SHANK].astype(float)
    trial_mean = shank.groupby(frame["trial"], observed=True).transform("mean")
    return (shank - trial_mean).groupby(frame["subject"], observed=True).transform("mean")


def couple_ankle_to_shank(
    frame: pd.DataFrame, k_deg_per_deg: float, template: GaitTemplate
) -> pd.DataFrame:
    """A copy of a synthetic cohort's ``frame`` with ``ankle_angle_deg`` shifted by
    ``k_deg_per_deg`` x the subject's shank offset x the walking weight of the row's speed."""
    if not np.isfinite(k_deg_per_deg):
        raise ParameterError(f"ankle_shank_coupling must be finite, got {k_deg_per_deg}")
    run, _ = template.run_weight(frame["speed_mps"].to_numpy(dtype=float))
    out = frame.copy()
    shift = k_deg_per_deg * shank_offsets_deg(frame).to_numpy() * (1.0 - run)
    out["ankle_angle_deg"] = frame["ankle_angle_deg"].to_numpy(dtype=float) + shift
    return out

"""Validation of the synthetic cohort: the metrics, the report section and, on the real
recordings, the acceptance criteria."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.strides import stride_curves
from anklegait.data.synth import synthesize_cohort
from anklegait.data.synth.validate import (
    RMS_LIMIT_DEG,
    SPREAD_FACTOR,
    VALIDATED,
    bin_labels,
    bin_stats,
    compare,
    passes,
    sd_ratio_interval,
    validate_against,
    validate_cohort,
)


def test_bin_labels():
    labels = bin_labels(np.array(["walk", "walk", "run", "run"]), np.array([0.3, 1.3, 2.0, 5.0]))
    assert labels.tolist() == ["walk 0.00-0.60", "walk 1.25-1.75", "run 0.00-2.50", "run >4.50"]


def test_a_cohort_compared_with_itself(small_cohort: Dataset):
    stats = bin_stats(stride_curves(small_cohort.frame, VALIDATED))
    rows = compare(stats, stats)
    assert rows and all(r["rms_mean_deg"] == 0.0 for r in rows)
    assert all(r["between_ratio"] == 1.0 and r["within_ratio"] == 1.0 for r in rows)
    assert all(passes(r) for r in rows)
    well_measured = dict(rows[0], real_subjects=10, real_strides=200)
    assert not passes(dict(well_measured, within_ratio=SPREAD_FACTOR * 1.1))
    assert not passes(dict(well_measured, between_ratio=1 / (SPREAD_FACTOR * 1.1)))
    # 2 subjects x 2 strides: a spread ratio of 1.65 is within the sampling range (chi-square)
    few = dict(rows[0], real_subjects=2, real_strides=4)
    assert passes(dict(few, within_ratio=SPREAD_FACTOR * 1.1))
    assert not passes(dict(few, within_ratio=8.0))
    assert not passes(dict(well_measured, rms_mean_deg=RMS_LIMIT_DEG + 0.1))


def test_sd_ratio_interval_is_the_chi_square_range():
    lo, hi = sd_ratio_interval(10)
    assert lo == pytest.approx(0.6987, abs=1e-3) and hi == pytest.approx(1.7549, abs=1e-3)
    lo200, hi200 = sd_ratio_interval(200)
    assert lo < lo200 < 1 < hi200 < hi


def test_synthetic_stand_in_for_real_data(small_cohort: Dataset):
    """Another seed's cohort plays the real data: the machinery must find it close."""
    stand_in = synthesize_cohort(n_subjects=4, speeds_mps=(1.0, 1.4, 3.0), ramps=False, seed=11)
    rows, real, _synth = validate_against(stand_in, n_subjects=6, seed=5)
    assert set(real) == {"walk 0.60-1.25", "walk 1.25-1.75", "run 2.50-3.50"}
    assert max(r["rms_mean_deg"] for r in rows) < RMS_LIMIT_DEG
    val = validate_cohort(stand_in, small_cohort)
    assert len(val.rows) == 6 and val.n_pass == sum(passes(r) for r in val.rows)
    assert val.summary()["n_rows"] == 6 and val.not_compared == []


def test_validation_on_the_real_recordings(real_dataset: Dataset):
    """Per speed bin where real data exists: synthetic mean curves within 3 deg RMS, the
    between-subject and stride-to-stride spreads within a factor 1.5 (seed 1, not the seed
    the spreads were calibrated with)."""
    rows, _real, _synth = validate_against(real_dataset, seed=1)
    table = pd.DataFrame(rows)
    assert len(table) >= 12, table
    failing = table[[not passes(r) for r in rows]]
    assert failing.empty, "\n" + failing.round(2).to_string()

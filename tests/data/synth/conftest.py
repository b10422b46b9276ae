"""Fixtures for the synthetic-cohort tests: a small cohort (real data: tests/conftest.py)."""

from __future__ import annotations

import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.synth import synthesize_cohort


@pytest.fixture(scope="module")
def small_cohort() -> Dataset:
    """Three subjects, three speeds and the default ramps, seed 7."""
    return synthesize_cohort(n_subjects=3, speeds_mps=(0.8, 1.5, 3.0), seed=7)

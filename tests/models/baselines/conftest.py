"""Fixtures of the baseline tests (the data come from :mod:`gaitdata`)."""

from __future__ import annotations

import pytest

from anklegait.data.dataset import Dataset
from tests.models.baselines.gaitdata import SPEEDS, gait_cohort


@pytest.fixture(scope="session")
def gait_train() -> Dataset:
    """Training subjects."""
    return gait_cohort(["a", "b", "c"], SPEEDS, seed=1)


@pytest.fixture(scope="session")
def gait_test() -> Dataset:
    """Held-out subjects."""
    return gait_cohort(["x", "y"], SPEEDS, seed=2)

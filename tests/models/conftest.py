"""Fixtures of the network tests."""

from __future__ import annotations

import pytest

from anklegait.data.dataset import Dataset
from tests.models.models_toydata import toy_cohort


@pytest.fixture
def cohort() -> Dataset:
    """Four toy subjects at 1 and 3 m/s."""
    return toy_cohort()
